#include "vtkSAMRSeriesReader.h"

#include "vtkAMRBaseReader.h"
#include "vtkAMREnzoReader.h"
#include "vtkAMReXGridReader.h"
#include "vtkDataArraySelection.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkXMLUniformGridAMRReader.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkSAMRSeriesReader);

struct vtkSAMRSeriesReader::Internals
{
  struct File
  {
    std::string Name;
    bool HasTime = false;
    double Time = 0.0;
    vtkSmartPointer<vtkAlgorithm> Reader;
  };
  std::vector<File> Files;
  std::vector<double> Times;
};

namespace
{
bool EndsWith(const std::string& s, const std::string& tail)
{
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// The time an AMR file stores: an AMReX Header (version, number of variables, their names,
/// the dimension, then the time), an Enzo parameter file's InitialTime. Throws where there is
/// none.
double FileTime(const std::string& name)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(name, ec))
  {
    std::ifstream header(fs::path(name) / "Header");
    std::string version, line;
    int nvars = -1;
    std::getline(header, version);
    if (header >> nvars && nvars >= 0 && nvars < 100000)
    {
      std::getline(header, line);
      for (int i = 0; i < nvars && std::getline(header, line); ++i)
      {
      }
      int dim = 0;
      double time = 0.0;
      if (header >> dim >> time)
      {
        return time;
      }
    }
    throw std::runtime_error(name + ": no time in its AMReX Header");
  }
  if (EndsWith(name, ".hierarchy"))
  {
    const std::string parameters = name.substr(0, name.size() - std::string(".hierarchy").size());
    std::ifstream in(parameters);
    std::string line;
    while (std::getline(in, line))
    {
      const std::size_t eq = line.find('=');
      if (eq == std::string::npos)
      {
        continue;
      }
      std::istringstream key(line.substr(0, eq));
      std::string k;
      key >> k;
      if (k == "InitialTime")
      {
        std::istringstream value(line.substr(eq + 1));
        double t = 0.0;
        if (value >> t)
        {
          return t;
        }
      }
    }
    throw std::runtime_error(name + ": no InitialTime in its parameter file " + parameters);
  }
  throw std::runtime_error(name + ": the file stores no time; give it with AddFileName(name, time)");
}

/// A VTK reader for `name`, set to read every level and every array.
vtkSmartPointer<vtkAlgorithm> NewReader(const std::string& name)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(name, ec))
  {
    if (!fs::is_regular_file(fs::path(name) / "Header", ec))
    {
      throw std::runtime_error(name + ": a folder, but not an AMReX plotfile (no Header file)");
    }
    auto reader = vtkSmartPointer<vtkAMReXGridReader>::New();
    reader->SetFileName(name.c_str());
    return reader;
  }
  if (!fs::is_regular_file(name, ec))
  {
    throw std::runtime_error(name + ": no such file or folder");
  }
  if (EndsWith(name, ".hierarchy"))
  {
    auto reader = vtkSmartPointer<vtkAMREnzoReader>::New();
    reader->SetFileName(name.c_str());
    return reader;
  }
  if (EndsWith(name, ".vthb") || EndsWith(name, ".vth"))
  {
    auto reader = vtkSmartPointer<vtkXMLUniformGridAMRReader>::New();
    reader->SetFileName(name.c_str());
    reader->SetMaximumLevelsToReadByDefault(0);
    return reader;
  }
  throw std::runtime_error(
    name + ": unknown format (expected an AMReX plotfile folder, an Enzo .hierarchy or a .vthb)");
}
}

//------------------------------------------------------------------------------
vtkSAMRSeriesReader::vtkSAMRSeriesReader()
  : Files(new Internals)
{
  this->SetNumberOfInputPorts(0);
}

//------------------------------------------------------------------------------
vtkSAMRSeriesReader::~vtkSAMRSeriesReader() = default;

//------------------------------------------------------------------------------
void vtkSAMRSeriesReader::AddFileName(const char* name)
{
  this->Files->Files.push_back({ name ? name : "", false, 0.0, nullptr });
  this->Modified();
}

//------------------------------------------------------------------------------
void vtkSAMRSeriesReader::AddFileName(const char* name, double time)
{
  this->Files->Files.push_back({ name ? name : "", true, time, nullptr });
  this->Modified();
}

//------------------------------------------------------------------------------
void vtkSAMRSeriesReader::RemoveAllFileNames()
{
  this->Files->Files.clear();
  this->Modified();
}

//------------------------------------------------------------------------------
int vtkSAMRSeriesReader::GetNumberOfFileNames() const
{
  return static_cast<int>(this->Files->Files.size());
}

//------------------------------------------------------------------------------
const char* vtkSAMRSeriesReader::GetFileName(int index) const
{
  return index >= 0 && index < this->GetNumberOfFileNames()
    ? this->Files->Files[index].Name.c_str()
    : nullptr;
}

//------------------------------------------------------------------------------
int vtkSAMRSeriesReader::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  std::vector<double>& times = this->Files->Times;
  times.clear();
  try
  {
    if (this->Files->Files.empty())
    {
      throw std::runtime_error("no files: add the key frames with AddFileName");
    }
    for (const Internals::File& f : this->Files->Files)
    {
      times.push_back(f.HasTime ? f.Time : FileTime(f.Name));
      if (times.size() > 1 && !(times.back() > times[times.size() - 2]))
      {
        std::ostringstream s;
        s << f.Name << ": its time " << times.back() << " does not follow the previous file's "
          << times[times.size() - 2] << " (times must increase)";
        throw std::runtime_error(s.str());
      }
    }
  }
  catch (const std::exception& e)
  {
    times.clear();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(),
    static_cast<int>(times.size()));
  const double range[2] = { times.front(), times.back() };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRSeriesReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkOverlappingAMR* output = vtkOverlappingAMR::GetData(outInfo);
  const std::vector<double>& times = this->Files->Times;
  if (!output || times.empty() || times.size() != this->Files->Files.size())
  {
    vtkErrorMacro(<< "no key frames to read");
    return 0;
  }
  double t = times.front();
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    t = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  const std::size_t k =
    std::max<std::ptrdiff_t>(0, std::upper_bound(times.begin(), times.end(), t) - times.begin() - 1);
  Internals::File& file = this->Files->Files[k];
  try
  {
    if (!file.Reader)
    {
      vtkSmartPointer<vtkAlgorithm> reader = NewReader(file.Name);
      reader->UpdateInformation();
      if (vtkAMRBaseReader* amr = vtkAMRBaseReader::SafeDownCast(reader))
      {
        amr->SetMaxLevel(1 << 20);
        amr->GetCellDataArraySelection()->EnableAllArrays();
        amr->GetPointDataArraySelection()->EnableAllArrays();
      }
      file.Reader = reader;
    }
    file.Reader->Update();
    vtkOverlappingAMR* read = vtkOverlappingAMR::SafeDownCast(file.Reader->GetOutputDataObject(0));
    if (!read || read->GetNumberOfLevels() == 0)
    {
      file.Reader = nullptr;
      throw std::runtime_error(file.Name + ": the VTK reader could not read an AMR hierarchy from it");
    }
    output->ShallowCopy(read);
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), times[k]);
  return 1;
}

//------------------------------------------------------------------------------
void vtkSAMRSeriesReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  for (const Internals::File& f : this->Files->Files)
  {
    os << indent << "File: " << f.Name;
    if (f.HasTime)
    {
      os << " (time " << f.Time << ")";
    }
    os << "\n";
  }
}
