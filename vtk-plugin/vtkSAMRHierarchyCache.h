/**
 * @class   vtkSAMRHierarchyCache
 * @brief   keeps an algorithm's converted input, and its cell → vertex resampling, across
 *          executions (private helper)
 *
 * Converting a vtkOverlappingAMR (vtkSAMRHierarchyConverter) and resampling a cell field to
 * the vertices (thesis 5.3.0.2) depend on the input and the array asked for alone, not on
 * an algorithm's other settings: a mapper rendering frame after frame, or a contour filter
 * whose isovalues change, reuses them while the input stays the same object and unmodified
 * and the array stays the same. Only the array asked for is converted (the default one,
 * vtkSAMRArraySelection::ArrayToConvert, when none is named), and read in place, not
 * copied (vtkSAMRHierarchyConverter::Convert's `inPlace`): every use first checks that no
 * block's array was replaced, resized or modified since (the fingerprint: each array's
 * address, buffer, size and modification time), and converts again if one was. Not wrapped,
 * not installed
 * (it includes the cxx bridge header through vtkSAMRHierarchyConverter.h).
 */

#ifndef vtkSAMRHierarchyCache_h
#define vtkSAMRHierarchyCache_h

#include "vtkSAMRHierarchyConverter.h" // includes the cxx bridge header
#include "vtkType.h"                   // vtkMTimeType

#include <optional>
#include <string>
#include <tuple>
#include <vector>

class vtkInformation;
class vtkObject;
class vtkOverlappingAMR;

// Hidden like the bridge types it holds (it is never exported from the module).
#if defined(__GNUC__)
#define VTKSAMR_HIDDEN __attribute__((visibility("hidden")))
#else
#define VTKSAMR_HIDDEN
#endif

class VTKSAMR_HIDDEN vtkSAMRHierarchyCache
{
public:
  /**
   * The conversion of `amr` for the input array `arrayInfo` asks for (as
   * vtkAlgorithm::GetInputArrayInformation(0) returns it; none named: the default), made again
   * (warnings reported on `reporter`) when `amr` is another object than last time, was
   * modified since, or another array is asked for. Throws std::exception on failure.
   */
  const samrcxx::SamrHierarchy& Hierarchy(
    vtkObject* reporter, vtkOverlappingAMR* amr, vtkInformation* arrayInfo);

  /**
   * Cell field `field` of the last Hierarchy() resampled to the vertices, kept for the last
   * field asked. Throws std::exception on failure (also when Hierarchy() was not called).
   */
  const samrcxx::SamrHierarchy& Resampled(const std::string& field);

private:
  // Per array of every block, in block order: the array, its buffer, values, MTime.
  using Fingerprint = std::vector<std::tuple<const void*, const void*, long long, vtkMTimeType>>;
  static Fingerprint Take(vtkOverlappingAMR* amr);

  std::optional<rust::Box<samrcxx::SamrHierarchy>> Converted;
  Fingerprint Arrays;
  vtkOverlappingAMR* BuiltFrom = nullptr;
  vtkMTimeType BuiltTime = 0;
  std::string BuiltArray;
  std::optional<rust::Box<samrcxx::SamrHierarchy>> ResampledHierarchy;
  std::string ResampledField;
};

#endif
