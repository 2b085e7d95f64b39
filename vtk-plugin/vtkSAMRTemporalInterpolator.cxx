#include "vtkSAMRTemporalInterpolator.h"

#include "vtkSAMRHierarchyConverter.h" // includes the cxx bridge header
#include "vtkSAMROutputBuilder.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

vtkStandardNewMacro(vtkSAMRTemporalInterpolator);

/// The merged and projected key frames of the last update, and what they were made from.
struct vtkSAMRTemporalInterpolator::Cache
{
  std::vector<double> Times;
  std::string Options;
  vtkMTimeType Upstream = 0;
  rust::Box<samrcxx::SamrKeyFrames> KeyFrames;
};

//------------------------------------------------------------------------------
vtkSAMRTemporalInterpolator::vtkSAMRTemporalInterpolator()
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(1);
  // Keep the key frames upstream produced: another time between them then re-reads nothing.
  this->CacheData = true;
  this->NumberOfCacheEntries = 4;
}

//------------------------------------------------------------------------------
vtkSAMRTemporalInterpolator::~vtkSAMRTemporalInterpolator()
{
  this->SetDensityArray(nullptr);
}

//------------------------------------------------------------------------------
void vtkSAMRTemporalInterpolator::SetVelocityArrays(const char* vx, const char* vy, const char* vz)
{
  const char* v[3] = { vx, vy, vz };
  bool changed = false;
  for (int a = 0; a < 3; ++a)
  {
    const std::string s = v[a] ? v[a] : "";
    changed = changed || s != this->VelocityArrays[a];
    this->VelocityArrays[a] = s;
  }
  if (changed)
  {
    this->Modified();
  }
}

//------------------------------------------------------------------------------
const char* vtkSAMRTemporalInterpolator::GetVelocityArray(int component) const
{
  return component >= 0 && component < 3 ? this->VelocityArrays[component].c_str() : nullptr;
}

//------------------------------------------------------------------------------
int vtkSAMRTemporalInterpolator::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkOverlappingAMR");
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRTemporalInterpolator::FillOutputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkOverlappingAMR");
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRTemporalInterpolator::RequestDataObject(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  if (!vtkOverlappingAMR::SafeDownCast(outInfo->Get(vtkDataObject::DATA_OBJECT())))
  {
    vtkNew<vtkOverlappingAMR> output;
    outInfo->Set(vtkDataObject::DATA_OBJECT(), output);
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRTemporalInterpolator::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int n = inInfo->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  if (n < 1)
  {
    vtkErrorMacro(<< "the input reports no TIME_STEPS: connect a time series of AMR key frames");
    return 0;
  }
  const double* t = inInfo->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  this->InputTimes.assign(t, t + n);
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  const double range[2] = { this->InputTimes.front(), this->InputTimes.back() };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRTemporalInterpolator::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const std::vector<double>& times = this->InputTimes;
  if (times.empty())
  {
    return 0;
  }
  double t = times.front();
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    t = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  this->RequestedTime = t;
  const double span = times.back() - times.front();
  const double eps = 1e-12 * (span > 0 ? span : 1.0);
  this->TimeOutside = !(t >= times.front() - eps && t <= times.back() + eps);
  this->RequestedTimes.clear();
  const auto exact =
    std::find_if(times.begin(), times.end(), [&](double k) { return std::abs(k - t) <= eps; });
  if (this->TimeOutside || exact != times.end() || times.size() == 1)
  {
    // Outside: one key frame so the pipeline can run and Execute report the error; at a key
    // frame: that frame alone, passed on unchanged.
    this->RequestedTimes.push_back(exact != times.end() ? *exact : times.front());
  }
  else
  {
    const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
    std::size_t first = i, last = i + 1;
    if (this->InterpolationMethod == HERMITE)
    {
      first = i > 0 ? i - 1 : 0;
      last = std::min(i + 2, times.size() - 1);
    }
    this->RequestedTimes.assign(times.begin() + first, times.begin() + last + 1);
  }
  inInfo->Set(vtkMultiTimeStepAlgorithm::UPDATE_TIME_STEPS(), this->RequestedTimes.data(),
    static_cast<int>(this->RequestedTimes.size()));
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRTemporalInterpolator::Execute(vtkInformation*,
  const std::vector<vtkSmartPointer<vtkDataObject>>& inputs, vtkInformationVector* outputVector)
{
  vtkOverlappingAMR* output = vtkOverlappingAMR::GetData(outputVector, 0);
  if (!output)
  {
    vtkErrorMacro(<< "expected a vtkOverlappingAMR output");
    return 0;
  }
  this->Summary.clear();
  const double t = this->RequestedTime;
  if (this->TimeOutside)
  {
    vtkErrorMacro(<< "time " << t << " lies outside the key frames' times ["
                  << this->InputTimes.front() << ", " << this->InputTimes.back() << "]");
    output->Initialize();
    return 0;
  }
  if (inputs.size() != this->RequestedTimes.size())
  {
    vtkErrorMacro(<< "expected " << this->RequestedTimes.size() << " key frames, got "
                  << inputs.size());
    return 0;
  }
  std::vector<vtkOverlappingAMR*> frames;
  for (std::size_t k = 0; k < inputs.size(); ++k)
  {
    vtkOverlappingAMR* amr = vtkOverlappingAMR::SafeDownCast(inputs[k]);
    if (!amr || amr->GetNumberOfLevels() == 0)
    {
      vtkErrorMacro(<< "key frame at time " << this->RequestedTimes[k]
                    << " is not a non-empty vtkOverlappingAMR");
      output->Initialize();
      return 0;
    }
    frames.push_back(amr);
  }
  output->Initialize();
  if (frames.size() == 1)
  {
    output->ShallowCopy(frames[0]);
    output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), t);
    return 1;
  }
  static const char* const methods[3] = { "linear", "hermite", "flux" };
  try
  {
    std::ostringstream key;
    key << methods[this->InterpolationMethod] << '|'
        << (this->DensityArray ? this->DensityArray : "") << '|' << this->VelocityArrays[0]
        << '|' << this->VelocityArrays[1] << '|' << this->VelocityArrays[2] << '|'
        << this->ClusterEfficiency << '|' << this->MinimumBoxExtent;
    vtkAlgorithm* upstream = this->GetInputAlgorithm(0, 0);
    const vtkMTimeType upstreamTime = upstream ? upstream->GetMTime() : 0;
    const bool flux = this->InterpolationMethod == FLUX;
    if (!this->KeyFrames || this->KeyFrames->Times != this->RequestedTimes ||
      this->KeyFrames->Options != key.str() || this->KeyFrames->Upstream != upstreamTime)
    {
      this->KeyFrames.reset();
      rust::Box<samrcxx::KeyFrameList> list = samrcxx::new_key_frame_list();
      std::vector<rust::Box<samrcxx::SamrHierarchy>> converted;
      for (std::size_t k = 0; k < frames.size(); ++k)
      {
        converted.push_back(vtkSAMRHierarchyConverter::Convert(this, frames[k]));
        list->add(this->RequestedTimes[k], *converted.back());
        this->UpdateProgress(0.5 * (k + 1) / frames.size());
        if (this->GetAbortExecute())
        {
          return 1;
        }
      }
      samrcxx::KeyFrameOptions options;
      options.efficiency = this->ClusterEfficiency;
      options.min_extent = this->MinimumBoxExtent;
      if (flux)
      {
        if (!this->DensityArray || !*this->DensityArray || this->VelocityArrays[0].empty() ||
          this->VelocityArrays[1].empty() || this->VelocityArrays[2].empty())
        {
          throw std::runtime_error(
            "FLUX interpolation needs SetDensityArray and SetVelocityArrays (three cell arrays)");
        }
        options.density = this->DensityArray;
        for (const std::string& v : this->VelocityArrays)
        {
          options.velocity.push_back(rust::String(v));
        }
      }
      this->KeyFrames.reset(new Cache{ this->RequestedTimes, key.str(), upstreamTime,
        list->project(options) });
    }
    this->UpdateProgress(0.8);
    rust::Box<samrcxx::SamrHierarchy> result =
      this->KeyFrames->KeyFrames->interpolate(t, methods[this->InterpolationMethod]);
    std::vector<std::string> fields;
    for (const rust::String& n : result->field_names())
    {
      fields.emplace_back(n);
    }
    vtkSAMROutputBuilder::BuildAMR(output, nullptr, *result, fields);
    output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), t);

    const rust::Vec<std::uint64_t> counts = this->KeyFrames->KeyFrames->merge_counts();
    std::ostringstream s;
    for (std::size_t l = 0; 5 * l + 4 < counts.size(); ++l)
    {
      s << "level " << l << ": " << counts[5 * l] << " cells in " << counts[5 * l + 3]
        << " boxes (union of the key frames " << counts[5 * l + 1] << " cells; largest key frame "
        << counts[5 * l + 2] << " cells in up to " << counts[5 * l + 4] << " boxes)\n";
    }
    this->Summary = s.str();
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkSAMRTemporalInterpolator::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "InterpolationMethod: " << this->InterpolationMethod << "\n";
  os << indent << "DensityArray: " << (this->DensityArray ? this->DensityArray : "(none)") << "\n";
  os << indent << "VelocityArrays: " << this->VelocityArrays[0] << " " << this->VelocityArrays[1]
     << " " << this->VelocityArrays[2] << "\n";
  os << indent << "ClusterEfficiency: " << this->ClusterEfficiency << "\n";
  os << indent << "MinimumBoxExtent: " << this->MinimumBoxExtent << "\n";
}
