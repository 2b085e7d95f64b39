/**
 * @class   vtkSAMROutputBuilder
 * @brief   turns the samr core's results (flat rust::Vec arrays, hierarchies) into VTK data
 *          (private helper)
 *
 * Output building only: polydata points and cells, named data arrays copied from the core's
 * flat vectors, and a vtkOverlappingAMR whose blocks carry a field of a Rust hierarchy (as
 * vtkSAMRCellToPoint produces). Everything the core hands back is checked for consistent
 * sizes; inconsistencies throw std::runtime_error ("... from the samr core").
 *
 * Not wrapped and not installed: it includes the cxx-generated bridge header.
 */

#ifndef vtkSAMROutputBuilder_h
#define vtkSAMROutputBuilder_h

#include "vtkSAMRBridge.h" // rust::Vec, samrcxx::SamrHierarchy

#include "vtkSmartPointer.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

class vtkOverlappingAMR;
class vtkPolyData;

class vtkSAMROutputBuilder
{
public:
  /**
   * Throws std::runtime_error("inconsistent <what> from the samr core") unless `size` is
   * `expected`.
   */
  static void CheckSize(std::size_t size, std::size_t expected, const char* what)
  {
    if (size != expected)
    {
      throw std::runtime_error(std::string("inconsistent ") + what + " from the samr core");
    }
  }

  /**
   * A new `ArrayT` (vtkDoubleArray, vtkIntArray, ...) named `name` (null: unnamed) holding
   * `values` as tuples of `components`. Throws std::runtime_error if the values do not make
   * whole tuples.
   */
  template <class ArrayT, class T>
  static vtkSmartPointer<ArrayT> NewArray(
    const char* name, const rust::Vec<T>& values, int components = 1)
  {
    if (components < 1 || values.size() % static_cast<std::size_t>(components) != 0)
    {
      throw std::runtime_error(
        std::string("array '") + (name ? name : "") + "' from the samr core is not whole tuples");
    }
    auto a = vtkSmartPointer<ArrayT>::New();
    a->SetName(name);
    a->SetNumberOfComponents(components);
    a->SetNumberOfTuples(static_cast<vtkIdType>(values.size() / components));
    using Value = typename ArrayT::ValueType;
    std::transform(values.begin(), values.end(), a->GetPointer(0),
      [](const T& v) { return static_cast<Value>(v); });
    return a;
  }

  /**
   * NewArray with every value repeated `repeat` times in a row (a value per block for each
   * of its `repeat` cells, say).
   */
  template <class ArrayT, class T>
  static vtkSmartPointer<ArrayT> NewRepeatedArray(
    const char* name, const rust::Vec<T>& values, int repeat)
  {
    auto a = vtkSmartPointer<ArrayT>::New();
    a->SetName(name);
    a->SetNumberOfValues(static_cast<vtkIdType>(values.size()) * repeat);
    using Value = typename ArrayT::ValueType;
    Value* out = a->GetPointer(0);
    for (const T& v : values)
    {
      out = std::fill_n(out, repeat, static_cast<Value>(v));
    }
    return a;
  }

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

  /**
   * Fills `output` with the levels and AMR boxes of `structure` (the vtkOverlappingAMR the
   * hierarchy was converted from, or one with the same levels and patches; nullptr: those of
   * `hierarchy` itself, blanked by its finer levels, for a hierarchy made by the core) and, on each
   * block, a vtkUniformGrid over the box alone (no ghost layers) carrying `fields` of
   * `hierarchy` (vtkSAMROutputBuilder reads them with patch_values) under their own names:
   * vertex-centred fields as point data, cell-centred ones as cell data; the first of each
   * kind becomes the active scalars.
   *
   * With `passCellArrays`, a block of `structure` without ghost layers also passes its cell
   * arrays on, except those named in `fields` (vtkSAMRCellToPoint keeps the input's cell
   * data so). Throws std::runtime_error if the hierarchy's samples do not fit the boxes.
   */
  static void BuildAMR(vtkOverlappingAMR* output, vtkOverlappingAMR* structure,
    const samrcxx::SamrHierarchy& hierarchy, const std::vector<std::string>& fields,
    bool passCellArrays = false);

  vtkSAMROutputBuilder() = delete;
};

#endif
