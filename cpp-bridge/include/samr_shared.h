// Ownership handle of a sample array that the Rust core reads in place instead of copying
// (set_samples_shared_f32/f64): the VTK side implements it holding a reference to the
// vtkDataArray, and the Rust side destroys it when the last hierarchy using the samples goes.
// The destructor may run on any thread: an implementation may only release a reference
// (VTK's reference counts are atomic).
#pragma once

namespace samrcxx
{
class SharedArray
{
public:
  virtual ~SharedArray() = default;
};
}
