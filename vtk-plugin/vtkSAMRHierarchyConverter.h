/**
 * @class   vtkSAMRHierarchyConverter
 * @brief   translates a vtkOverlappingAMR into the Rust `samr` hierarchy (private helper)
 *
 * Not wrapped and not installed: it includes the cxx-generated bridge header, which must
 * stay out of the module's public headers (the VTK wrapper tools parse those before
 * cargo has generated it).
 *
 * The conversion copies only what VTK stores: the global origin, per-level spacing and
 * refinement ratio, per-block AMR boxes, the box each block's vtkUniformGrid actually
 * spans (ghost layers included, so that Rust strips them) and the scalar (1-component)
 * cell and point arrays: every one, or only the one an algorithm asks for. It calls no
 * vtkAMRUtilities function (some abort the process on odd hierarchies); validation is left
 * to Rust, whose errors name level, patch and rule.
 *
 * Errors are thrown: std::runtime_error for what the converter detects itself,
 * rust::Error (also a std::exception) for what the Rust builder rejects.
 */

#ifndef vtkSAMRHierarchyConverter_h
#define vtkSAMRHierarchyConverter_h

// Keep the bridge's inline code (rust::*, samrcxx::*) out of the module's exports.
#if defined(__GNUC__)
#pragma GCC visibility push(hidden)
#endif
#include "samr-cxx/src/lib.rs.h" // rust::Box, samrcxx::SamrHierarchy
#if defined(__GNUC__)
#pragma GCC visibility pop
#endif

#include <cstdint>
#include <string>
#include <vector>

class vtkInformation;
class vtkObject;
class vtkOverlappingAMR;
class vtkPolyData;

class vtkSAMRHierarchyConverter
{
public:
  /**
   * Builds and validates the Rust hierarchy for `amr`. Throws std::exception on failure.
   * When given, `warnings` receives the arrays skipped because they are missing on some
   * blocks or fail validation, and `notes` the arrays skipped because they are not scalar.
   *
   * With a non-empty `only` that names a scalar array on every block, only the arrays of
   * that name become fields: an algorithm that uses one array neither copies nor validates
   * the others (nor warns about them). Any other `only` converts every array, so that
   * SelectField can list what is available.
   */
  static rust::Box<samrcxx::SamrHierarchy> Convert(vtkOverlappingAMR* amr,
    std::vector<std::string>* warnings = nullptr, std::vector<std::string>* notes = nullptr,
    const std::string& only = std::string());

  /**
   * Convert(), with the warnings reported as VTK warnings of `reporter`.
   */
  static rust::Box<samrcxx::SamrHierarchy> Convert(
    vtkObject* reporter, vtkOverlappingAMR* amr, const std::string& only = std::string());

  /**
   * The array name an algorithm's input array 0 asks for (`arrayInfo` as
   * vtkAlgorithm::GetInputArrayInformation(0) returns it), or "" if it names none.
   */
  static std::string RequestedArray(vtkInformation* arrayInfo);

  /**
   * The array to convert (Convert's `only`) for an algorithm's input array 0: the requested
   * one; without a name the default, which SelectField then picks: the first scalar cell
   * array on every block, by name; else (unless `cellOnly`, and not for 2-D data) the first
   * scalar point array on every block; "" if there is none.
   */
  static std::string ArrayToConvert(
    vtkInformation* arrayInfo, vtkOverlappingAMR* amr, bool cellOnly = false);

  /**
   * The field to use for an algorithm's input array 0: `arrayInfo` is what
   * vtkAlgorithm::GetInputArrayInformation(0) returns. A named array must be a field of
   * `hierarchy` with the matching centring (cell data: cell-centred, point data:
   * vertex-centred), else std::runtime_error. Without a name: the first field (the first
   * cell-centred one with `cellOnly`); std::runtime_error if there is none because the
   * default array failed validation, else "". `vertex` receives whether the chosen field is
   * vertex-centred.
   */
  static std::string SelectField(vtkInformation* arrayInfo,
    const samrcxx::SamrHierarchy& hierarchy, bool cellOnly = false, bool* vertex = nullptr);

  /**
   * Sets the points (x, y, z each) and polygons of `out` from the core's flat arrays:
   * polygon i is connectivity[offsets[i] .. offsets[i+1]). Throws std::runtime_error if an id
   * is out of range or the offsets do not end at the connectivity's length.
   */
  static void SetPolygons(vtkPolyData* out, const rust::Vec<double>& points,
    const rust::Vec<std::int64_t>& connectivity, const rust::Vec<std::int64_t>& offsets);

  /**
   * Sets the points (x, y, z each) and triangles (three ids each) of `out`, in a vtkCellArray
   * with 32-bit storage where the ids fit. Throws std::runtime_error if an id is out of range
   * or the arrays do not hold whole points and triangles.
   */
  static void SetTriangles(
    vtkPolyData* out, const rust::Vec<double>& points, const rust::Vec<std::uint32_t>& triangles);

  vtkSAMRHierarchyConverter() = delete;
};

#endif
