/**
 * @class   vtkSAMRExecution
 * @brief   the RequestData skeleton every samrvis filter shares (not wrapped, not installed)
 *
 * RequestData() fetches the input (a vtkOverlappingAMR unless named) and the typed
 * output, reports progress 0 and 1 around `body`, and turns what `body` throws into an empty output, a
 * vtkErrorMacro-style error of the algorithm and a return value of 0. When the algorithm
 * was asked to stop (GetAbortExecute) the output stays empty and no error is reported.
 *
 * `body(input, output)` does the work; it returns true when done, false when it stopped on
 * request (no progress 1 then). It reports failures by throwing std::exception (rust::Error
 * from the bridge is one); inconsistent results of the core are best checked with
 * vtkSAMROutputBuilder::CheckSize, which throws.
 *
 * @code
 * int vtkSAMRSlice::RequestData(vtkInformation*, vtkInformationVector** in,
 *   vtkInformationVector* out)
 * {
 *   return vtkSAMRExecution::RequestData<vtkPolyData>(this, in, out,
 *     [&](vtkOverlappingAMR* input, vtkPolyData* output) { ...; return true; });
 * }
 * @endcode
 */
#ifndef vtkSAMRExecution_h
#define vtkSAMRExecution_h

#include "vtkAlgorithm.h"
#include "vtkDataObject.h"
#include "vtkInformationVector.h"
#include "vtkOverlappingAMR.h"
#include "vtkSetGet.h"
#include "vtkSmartPointer.h"

#include <exception>
#include <utility>

class vtkSAMRExecution
{
public:
  template <class Output, class Input = vtkOverlappingAMR, class Body>
  static int RequestData(vtkAlgorithm* self, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector, Body&& body)
  {
    Input* input = Input::GetData(inputVector[0], 0);
    Output* output = Output::GetData(outputVector, 0);
    if (!input || !output)
    {
      vtkErrorWithObjectMacro(self, << "expected a " << vtkSmartPointer<Input>::New()->GetClassName()
                                    << " input and a "
                                    << (output ? output->GetClassName() : "matching")
                                    << " output");
      return 0;
    }
    self->UpdateProgress(0.0);
    try
    {
      if (!std::forward<Body>(body)(input, output))
      {
        return 1; // stopped on request
      }
    }
    catch (const std::exception& e)
    {
      output->Initialize();
      if (self->GetAbortExecute())
      {
        return 1; // stopped on request: no output, no error
      }
      vtkErrorWithObjectMacro(self, << e.what());
      return 0;
    }
    self->UpdateProgress(1.0);
    return 1;
  }

  vtkSAMRExecution() = delete;
};

#endif
// VTK-HeaderTest-Exclude: vtkSAMRExecution.h
