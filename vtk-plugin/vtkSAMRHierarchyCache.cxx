#include "vtkSAMRHierarchyCache.h"

#include "vtkSAMRArraySelection.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkUniformGrid.h"

#include <stdexcept>

//------------------------------------------------------------------------------
const samrcxx::SamrHierarchy& vtkSAMRHierarchyCache::Hierarchy(
  vtkObject* reporter, vtkOverlappingAMR* amr, vtkInformation* arrayInfo)
{
  const std::string array = vtkSAMRArraySelection::RequestedArray(arrayInfo);
  Fingerprint arrays = Take(amr);
  if (!this->Converted || this->BuiltFrom != amr || this->BuiltTime < amr->GetMTime() ||
    this->BuiltArray != array || this->Arrays != arrays)
  {
    this->Converted.reset();
    this->ResampledHierarchy.reset();
    this->Converted = vtkSAMRHierarchyConverter::Convert(reporter, amr,
      vtkSAMRArraySelection::ArrayToConvert(arrayInfo, amr), /*inPlace=*/true);
    this->Arrays = std::move(arrays);
    this->BuiltFrom = amr;
    this->BuiltTime = amr->GetMTime();
    this->BuiltArray = array;
  }
  return **this->Converted;
}

//------------------------------------------------------------------------------
vtkSAMRHierarchyCache::Fingerprint vtkSAMRHierarchyCache::Take(vtkOverlappingAMR* amr)
{
  Fingerprint f;
  if (!amr)
  {
    return f;
  }
  for (unsigned int l = 0; l < amr->GetNumberOfLevels(); ++l)
  {
    for (unsigned int i = 0; i < amr->GetNumberOfDataSets(l); ++i)
    {
      vtkUniformGrid* g = amr->GetDataSet(l, i);
      if (!g)
      {
        continue;
      }
      for (vtkDataSetAttributes* attrs :
        { static_cast<vtkDataSetAttributes*>(g->GetCellData()),
          static_cast<vtkDataSetAttributes*>(g->GetPointData()) })
      {
        for (int k = 0; k < attrs->GetNumberOfArrays(); ++k)
        {
          if (vtkDataArray* a = attrs->GetArray(k))
          {
            // GetVoidPointer of another layout would make a copy: such arrays are copied by
            // the conversion too, and only their identity and MTime matter.
            const void* buffer = a->HasStandardMemoryLayout() ? a->GetVoidPointer(0) : nullptr;
            f.emplace_back(
              a, buffer, static_cast<long long>(a->GetNumberOfValues()), a->GetMTime());
          }
        }
      }
    }
  }
  return f;
}

//------------------------------------------------------------------------------
const samrcxx::SamrHierarchy& vtkSAMRHierarchyCache::Resampled(const std::string& field)
{
  if (!this->Converted)
  {
    throw std::logic_error("vtkSAMRHierarchyCache::Resampled before Hierarchy");
  }
  if (!this->ResampledHierarchy || this->ResampledField != field)
  {
    this->ResampledHierarchy.reset();
    this->ResampledHierarchy =
      (*this->Converted)->cell_to_vertex(rust::Str(field.data(), field.size()));
    this->ResampledField = field;
  }
  return **this->ResampledHierarchy;
}
