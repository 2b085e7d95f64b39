/**
 * @class   vtkSAMRParallel
 * @brief   the transport of a hierarchy spread over processes (private helper)
 *
 * Under MPI (a global vtkMultiProcessController of more than one process) VTK's AMR readers
 * give every process all levels and boxes but only its own blocks; the others are null. The
 * samr core (samr::distribute) says which cells of its blocks each other process needs (its
 * halo) and packs them; this class moves what it packed through the controller, and nothing
 * else: the census of arrays, the holder of each block, errors, and the halo samples.
 *
 * Every function here is collective: all processes call it, in the same order, as all
 * processes of a VTK parallel pipeline run the same algorithms. Before the exchange the
 * processes agree on success (Agree), so that a process that failed (a bad block, say) makes
 * all of them fail with its message instead of leaving the others waiting.
 *
 * Not wrapped, not installed (it includes the cxx bridge header).
 */
#ifndef vtkSAMRParallel_h
#define vtkSAMRParallel_h

#include "vtkSAMRHierarchyConverter.h" // includes the cxx bridge header

#include <string>
#include <vector>

class vtkMultiProcessController;

class vtkSAMRParallel
{
public:
  /**
   * The global controller when it has more than one process, else nullptr (serial).
   */
  static vtkMultiProcessController* Controller();

  /**
   * Every process' `local` string, in process order.
   */
  static std::vector<std::string> AllGather(vtkMultiProcessController* c, const std::string& local);

  /**
   * Throws on every process, with the first failed process' message, unless every process
   * passes `error` empty.
   */
  static void Agree(vtkMultiProcessController* c, const std::string& error);

  /**
   * The process holding each block (level order) from whether this process holds it: the
   * highest one where several do. Throws naming a block no process holds.
   */
  static std::vector<std::uint32_t> Holders(vtkMultiProcessController* c,
    const std::vector<bool>& held, const std::vector<std::string>& blockNames);

  /**
   * Runs the halo exchange of `d` for `builder`'s samples: every process sends what
   * `d.outgoing` packs for each other one and takes in what they send. Pairs are served in a
   * fixed order (lower process sends first), which cannot deadlock. Collective also when it
   * fails: a process that cannot pack or take in its samples finishes the protocol without
   * data, and every process throws with its message (Agree).
   */
  static void Exchange(vtkMultiProcessController* c, samrcxx::SamrDistribution& d,
    const samrcxx::Builder& builder);

  vtkSAMRParallel() = delete;
};

#endif
// VTK-HeaderTest-Exclude: vtkSAMRParallel.h
