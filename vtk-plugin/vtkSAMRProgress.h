/**
 * @class   vtkSAMRProgress
 * @brief   progress/abort handle given to long samr calls (not wrapped, not installed)
 *
 * Forwards the core's progress reports to vtkAlgorithm::UpdateProgress, mapped into
 * [Begin, End], and answers whether to go on from vtkAlgorithm::GetAbortExecute. The Rust
 * core calls it only from the thread that made the call, so talking to VTK here is safe.
 */
#ifndef vtkSAMRProgress_h
#define vtkSAMRProgress_h

#include "vtkAlgorithm.h"

// Like the bridge header (vtkSAMRHierarchyConverter.h), kept out of the module's exports.
#pragma GCC visibility push(hidden)
#include "samr-cxx/include/samr_progress.h"

class vtkSAMRProgress final : public samrcxx::ProgressHandle
{
public:
  vtkSAMRProgress(vtkAlgorithm* algorithm, double begin, double end)
    : Algorithm(algorithm)
    , Begin(begin)
    , End(end)
  {
  }

  bool report(double fraction) override
  {
    this->Algorithm->UpdateProgress(this->Begin + fraction * (this->End - this->Begin));
    return !this->Algorithm->GetAbortExecute();
  }

private:
  vtkAlgorithm* Algorithm;
  double Begin;
  double End;
};
#pragma GCC visibility pop

#endif
// VTK-HeaderTest-Exclude: vtkSAMRProgress.h
