/**
 * @class   vtkSAMRHierarchyConverter
 * @brief   translates a vtkOverlappingAMR into the Rust `samr` hierarchy (private helper)
 *
 * Input conversion only: which array to convert is vtkSAMRArraySelection's job, turning the
 * core's results back into VTK data is vtkSAMROutputBuilder's.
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
 * Each call converts one vtkOverlappingAMR into its own, independent hierarchy: an
 * algorithm with several AMR inputs (time steps, say) calls Convert once per input.
 *
 * Under a global vtkMultiProcessController of more than one process (vtkSAMRParallel), the
 * conversion is collective: the blocks of the other processes may be null, the processes
 * exchange the samples of their halos (samr::distribute), and the result is this process'
 * part, whose algorithms output only what its own blocks make.
 *
 * Errors are thrown: std::runtime_error for what the converter detects itself,
 * rust::Error (also a std::exception) for what the Rust builder rejects.
 */

#ifndef vtkSAMRHierarchyConverter_h
#define vtkSAMRHierarchyConverter_h

#include "vtkSAMRBridge.h" // rust::Box, samrcxx::SamrHierarchy

#include "vtkSAMRArraySelection.h" // Census

#include <array>
#include <functional>
#include <string>
#include <vector>

class vtkObject;
class vtkOverlappingAMR;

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
   * vtkSAMRArraySelection::SelectField can list what is available. Algorithms pass
   * vtkSAMRArraySelection::ArrayToConvert(...) here.
   *
   * With `inPlace`, float and double arrays without ghost layers are not copied: the
   * hierarchy reads them where they are and holds a reference to each (issue 18: one copy
   * of a 10⁸-cell array, VTK's). It is then valid while no such array is resized, freed or
   * written; a caller that keeps it across executions checks that with
   * vtkSAMRHierarchyCache's fingerprint of the arrays.
   */
  static rust::Box<samrcxx::SamrHierarchy> Convert(vtkOverlappingAMR* amr,
    std::vector<std::string>* warnings = nullptr, std::vector<std::string>* notes = nullptr,
    const std::string& only = std::string(), bool inPlace = false);

  /**
   * Convert(), with the warnings reported as VTK warnings of `reporter`.
   */
  static rust::Box<samrcxx::SamrHierarchy> Convert(vtkObject* reporter, vtkOverlappingAMR* amr,
    const std::string& only = std::string(), bool inPlace = false);

  /**
   * The degenerate axes of 2-D data: VTK stores hi = lo - 1 there in level 0 block 0's box;
   * the converter makes each a single cell layer for Rust. `amr` must have that block.
   */
  static std::array<bool, 3> FlatAxes(vtkOverlappingAMR* amr);

  /**
   * The bounds (xmin, xmax, …) of `amr`'s level-0 boxes, from the AMR meta data alone: the
   * same on every process of a distributed hierarchy (vtkOverlappingAMR::GetBounds counts the
   * blocks a process has). A flat (2-D) axis has zero thickness, as in VTK's bounds.
   */
  static void DomainBounds(vtkOverlappingAMR* amr, double bounds[6]);

  vtkSAMRHierarchyConverter() = delete;

private:
  // The builder of `amr`'s levels, patches and the samples of its non-null blocks, from the
  // census of every process; `held`, when given (distributed), receives per block (level
  // order) whether this process holds it, and null blocks are no error then.
  static rust::Box<samrcxx::Builder> Build(vtkOverlappingAMR* amr,
    const vtkSAMRArraySelection::Census& census, std::vector<bool>* held,
    const std::function<void(const std::string&)>& warn,
    const std::function<void(const std::string&)>& note, const std::string& only, bool inPlace);
  static rust::Box<samrcxx::SamrHierarchy> Finish(rust::Box<samrcxx::SamrHierarchy> hierarchy,
    const std::function<void(const std::string&)>& warn);
};

#endif
