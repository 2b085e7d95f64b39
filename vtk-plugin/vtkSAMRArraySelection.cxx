#include "vtkSAMRArraySelection.h"

#include "vtkSAMRParallel.h"

#include "vtkSAMRHierarchyConverter.h" // FlatAxes

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkInformation.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkUniformGrid.h"

#include <array>
#include <sstream>
#include <stdexcept>

//------------------------------------------------------------------------------
bool vtkSAMRArraySelection::Census::OnEveryBlock(
  const std::map<std::string, std::size_t>& count, const std::string& name) const
{
  const auto it = count.find(name);
  return it != count.end() && it->second == this->NumBlocks;
}

//------------------------------------------------------------------------------
std::string vtkSAMRArraySelection::Census::FirstOnEveryBlock(
  const std::map<std::string, std::size_t>& count) const
{
  for (const auto& c : count)
  {
    if (c.second == this->NumBlocks)
    {
      return c.first;
    }
  }
  return std::string();
}

//------------------------------------------------------------------------------
bool vtkSAMRArraySelection::IsScalarField(vtkDataArray* a)
{
  return a && a->GetName() && a->GetName()[0] != '\0' &&
    std::string(a->GetName()) != vtkDataSetAttributes::GhostArrayName() &&
    a->GetNumberOfComponents() == 1;
}

//------------------------------------------------------------------------------
vtkSAMRArraySelection::Census vtkSAMRArraySelection::TakeCensus(vtkOverlappingAMR* amr)
{
  Census c;
  for (unsigned int l = 0; l < amr->GetNumberOfLevels(); ++l)
  {
    for (unsigned int i = 0; i < amr->GetNumberOfDataSets(l); ++i)
    {
      vtkUniformGrid* g = amr->GetDataSet(l, i);
      if (!g)
      {
        continue;
      }
      ++c.NumBlocks;
      for (int pass = 0; pass < 2; ++pass)
      {
        vtkDataSetAttributes* attrs = pass == 0
          ? static_cast<vtkDataSetAttributes*>(g->GetCellData())
          : static_cast<vtkDataSetAttributes*>(g->GetPointData());
        auto& count = pass == 0 ? c.Cell : c.Point;
        for (int k = 0; k < attrs->GetNumberOfArrays(); ++k)
        {
          vtkDataArray* a = attrs->GetArray(k);
          if (IsScalarField(a))
          {
            ++count[a->GetName()];
          }
          else if (a && a->GetName() &&
            std::string(a->GetName()) != vtkDataSetAttributes::GhostArrayName())
          {
            c.NotScalar[a->GetName()] = a->GetNumberOfComponents();
          }
        }
      }
    }
  }
  if (vtkMultiProcessController* mp = vtkSAMRParallel::Controller())
  {
    // Distributed: every process' blocks, so that all of them pick and convert the same
    // arrays (a process without blocks has none of its own).
    std::ostringstream mine;
    mine << "B\t" << c.NumBlocks << "\n";
    for (const auto& e : c.Cell)
    {
      mine << "C\t" << e.second << "\t" << e.first << "\n";
    }
    for (const auto& e : c.Point)
    {
      mine << "P\t" << e.second << "\t" << e.first << "\n";
    }
    for (const auto& e : c.NotScalar)
    {
      mine << "N\t" << e.second << "\t" << e.first << "\n";
    }
    Census all;
    for (const std::string& theirs : vtkSAMRParallel::AllGather(mp, mine.str()))
    {
      std::istringstream in(theirs);
      std::string line;
      while (std::getline(in, line))
      {
        const std::size_t t1 = line.find('\t');
        const std::size_t t2 = line.find('\t', t1 + 1);
        if (line.size() < 3 || t1 != 1)
        {
          continue;
        }
        const std::size_t n = std::stoul(line.substr(2, t2 - 2));
        const std::string name = t2 == std::string::npos ? std::string() : line.substr(t2 + 1);
        switch (line[0])
        {
          case 'B':
            all.NumBlocks += n;
            break;
          case 'C':
            all.Cell[name] += n;
            break;
          case 'P':
            all.Point[name] += n;
            break;
          case 'N':
            all.NotScalar[name] = static_cast<int>(n);
            break;
          default:
            break;
        }
      }
    }
    return all;
  }
  return c;
}

//------------------------------------------------------------------------------
std::string vtkSAMRArraySelection::RequestedArray(vtkInformation* arrayInfo)
{
  const char* name = arrayInfo && arrayInfo->Has(vtkDataObject::FIELD_NAME())
    ? arrayInfo->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  return name ? std::string(name) : std::string();
}

//------------------------------------------------------------------------------
std::string vtkSAMRArraySelection::DefaultArray(vtkOverlappingAMR* amr, bool cellOnly)
{
  // Nothing to choose from on input the converter rejects (it says why).
  if (!amr || !amr->GetAMRInfo() || amr->GetNumberOfLevels() == 0 ||
    amr->GetNumberOfDataSets(0) == 0)
  {
    return std::string();
  }
  // What SelectField picks without a name from a full conversion.
  const Census census = TakeCensus(amr);
  const std::string cell = census.FirstOnEveryBlock(census.Cell);
  const std::array<bool, 3> flat = vtkSAMRHierarchyConverter::FlatAxes(amr);
  if (!cell.empty() || cellOnly || flat[0] || flat[1] || flat[2])
  {
    return cell;
  }
  return census.FirstOnEveryBlock(census.Point);
}

//------------------------------------------------------------------------------
std::string vtkSAMRArraySelection::ArrayToConvert(
  vtkInformation* arrayInfo, vtkOverlappingAMR* amr, bool cellOnly)
{
  const std::string requested = RequestedArray(arrayInfo);
  return requested.empty() ? DefaultArray(amr, cellOnly) : requested;
}

//------------------------------------------------------------------------------
std::string vtkSAMRArraySelection::SelectField(vtkInformation* arrayInfo,
  const samrcxx::SamrHierarchy& hierarchy, bool cellOnly, bool* vertex)
{
  const rust::Vec<rust::String> names = hierarchy.field_names();
  auto has = [&names](const std::string& n) {
    for (const rust::String& f : names)
    {
      if (std::string(f) == n)
      {
        return true;
      }
    }
    return false;
  };
  const std::string name = RequestedArray(arrayInfo);
  if (!name.empty())
  {
    const int assoc = arrayInfo->Has(vtkDataObject::FIELD_ASSOCIATION())
      ? arrayInfo->Get(vtkDataObject::FIELD_ASSOCIATION())
      : vtkDataObject::FIELD_ASSOCIATION_POINTS_THEN_CELLS;
    for (const samrcxx::RejectedField& r : hierarchy.rejected_fields())
    {
      if (std::string(r.name) == name)
      {
        throw std::runtime_error("array '" + name + "' cannot be used: " + std::string(r.reason));
      }
    }
    if (!has(name))
    {
      std::string all;
      for (const rust::String& f : names)
      {
        all += (all.empty() ? "" : ", ") + std::string(f);
      }
      throw std::runtime_error("unknown array '" + name +
        "': it is not a scalar array on every block of the input (available: " +
        (all.empty() ? std::string("none") : all) + ")");
    }
    const bool isVertex = hierarchy.field_is_vertex(rust::Str(name.data(), name.size()));
    if ((assoc == vtkDataObject::FIELD_ASSOCIATION_CELLS && isVertex) ||
      (assoc == vtkDataObject::FIELD_ASSOCIATION_POINTS && !isVertex))
    {
      throw std::runtime_error("array '" + name + "' is " + (isVertex ? "point" : "cell") +
        " data, not " + (isVertex ? "cell" : "point") + " data");
    }
    if (cellOnly && isVertex)
    {
      throw std::runtime_error("array '" + name + "' is point data; a cell array is needed");
    }
    if (vertex)
    {
      *vertex = isVertex;
    }
    return name;
  }
  for (const rust::String& f : names)
  {
    const bool isVertex = hierarchy.field_is_vertex(rust::Str(f.data(), f.size()));
    if (cellOnly && isVertex)
    {
      continue;
    }
    if (vertex)
    {
      *vertex = isVertex;
    }
    return std::string(f);
  }
  // The default array (ArrayToConvert) was the one converted and failed validation.
  const rust::Vec<samrcxx::RejectedField> rejected = hierarchy.rejected_fields();
  if (!rejected.empty())
  {
    throw std::runtime_error("array '" + std::string(rejected[0].name) +
      "' (the default) cannot be used: " + std::string(rejected[0].reason) +
      "; choose another with SetInputArrayToProcess");
  }
  if (vertex)
  {
    *vertex = false;
  }
  return std::string();
}
