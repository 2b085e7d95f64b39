#include "vtkSAMRHierarchyCache.h"

#include "vtkSAMRArraySelection.h"

#include "vtkOverlappingAMR.h"

#include <stdexcept>

//------------------------------------------------------------------------------
const samrcxx::SamrHierarchy& vtkSAMRHierarchyCache::Hierarchy(
  vtkObject* reporter, vtkOverlappingAMR* amr, vtkInformation* arrayInfo)
{
  const std::string array = vtkSAMRArraySelection::RequestedArray(arrayInfo);
  if (!this->Converted || this->BuiltFrom != amr || this->BuiltTime < amr->GetMTime() ||
    this->BuiltArray != array)
  {
    this->Converted.reset();
    this->ResampledHierarchy.reset();
    this->Converted = vtkSAMRHierarchyConverter::Convert(
      reporter, amr, vtkSAMRArraySelection::ArrayToConvert(arrayInfo, amr));
    this->BuiltFrom = amr;
    this->BuiltTime = amr->GetMTime();
    this->BuiltArray = array;
  }
  return **this->Converted;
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
