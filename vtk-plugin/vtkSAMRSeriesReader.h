/**
 * @class   vtkSAMRSeriesReader
 * @brief   a time series of AMR files (AMReX plotfiles, Enzo hierarchies, VTK .vthb) as one
 *          time-aware source
 *
 * Each file is one key frame. The reader reports TIME_STEPS — each file's own time (the
 * AMReX plotfile Header's time, the Enzo parameter file's InitialTime) or the time given with
 * AddFileName(name, time) — and produces, for an UPDATE_TIME_STEP, the vtkOverlappingAMR of
 * the file whose time is the latest at or before it (the first file before the first time),
 * with every level and every array read (VTK's AMR readers read only level 0 and no arrays
 * unless told). vtkSAMRTemporalInterpolator downstream turns it into any time in between.
 *
 * A file of unknown format, a .vthb without a given time, and times that do not increase are
 * errors naming the file. The files are handed to VTK's readers as they are: check untrusted
 * files first (the `samrvis` command does).
 */

#ifndef vtkSAMRSeriesReader_h
#define vtkSAMRSeriesReader_h

#include "vtkOverlappingAMRAlgorithm.h"
#include "vtkSAMRModule.h" // for export macro

#include <memory> // for std::unique_ptr

class VTKSAMR_EXPORT vtkSAMRSeriesReader : public vtkOverlappingAMRAlgorithm
{
public:
  static vtkSAMRSeriesReader* New();
  vtkTypeMacro(vtkSAMRSeriesReader, vtkOverlappingAMRAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Appends a key frame: an AMReX plotfile folder, an Enzo .hierarchy or a VTK .vthb; its time
   * read from the file, or `time` as given.
   */
  void AddFileName(const char* name);
  void AddFileName(const char* name, double time);
  void RemoveAllFileNames();
  int GetNumberOfFileNames() const;
  const char* GetFileName(int index) const;
  ///@}

protected:
  vtkSAMRSeriesReader();
  ~vtkSAMRSeriesReader() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkSAMRSeriesReader(const vtkSAMRSeriesReader&) = delete;
  void operator=(const vtkSAMRSeriesReader&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Files;
};

#endif
