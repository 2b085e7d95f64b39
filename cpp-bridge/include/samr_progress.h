// Progress/abort handle that VTK classes pass to long samr calls, so that long work reports
// progress (vtkAlgorithm::UpdateProgress) and honours abort (GetAbortExecute).
// The Rust side calls it only from the thread that made the call, so an implementation may
// talk to VTK (UpdateProgress, GetAbortExecute) directly.
#pragma once

namespace samrcxx
{
class ProgressHandle
{
public:
  virtual ~ProgressHandle() = default;
  // Reports the fraction of the work done, in [0, 1]; returns false to stop the work.
  virtual bool report(double fraction) = 0;
};
}
