#include "vtkSAMRParallel.h"

#include "vtkCommunicator.h"
#include "vtkMultiProcessController.h"

#include <algorithm>
#include <stdexcept>

namespace
{
constexpr int SizeTag = 48021;
constexpr int DataTag = 48022;
}

//------------------------------------------------------------------------------
vtkMultiProcessController* vtkSAMRParallel::Controller()
{
  vtkMultiProcessController* c = vtkMultiProcessController::GetGlobalController();
  return c && c->GetNumberOfProcesses() > 1 ? c : nullptr;
}

//------------------------------------------------------------------------------
std::vector<std::string> vtkSAMRParallel::AllGather(
  vtkMultiProcessController* c, const std::string& local)
{
  const int n = c->GetNumberOfProcesses();
  vtkIdType length = static_cast<vtkIdType>(local.size());
  std::vector<vtkIdType> lengths(n), offsets(n);
  c->AllGather(&length, lengths.data(), 1);
  vtkIdType total = 0;
  for (int r = 0; r < n; ++r)
  {
    offsets[r] = total;
    total += lengths[r];
  }
  // One byte more than asked, so that no buffer is empty.
  std::vector<char> all(static_cast<std::size_t>(total) + 1);
  std::vector<char> mine(local.begin(), local.end());
  mine.push_back('\0');
  c->AllGatherV(mine.data(), all.data(), length, lengths.data(), offsets.data());
  std::vector<std::string> out(n);
  for (int r = 0; r < n; ++r)
  {
    out[r].assign(all.data() + offsets[r], static_cast<std::size_t>(lengths[r]));
  }
  return out;
}

//------------------------------------------------------------------------------
void vtkSAMRParallel::Agree(vtkMultiProcessController* c, const std::string& error)
{
  const std::vector<std::string> errors = AllGather(c, error);
  for (std::size_t r = 0; r < errors.size(); ++r)
  {
    if (!errors[r].empty())
    {
      throw std::runtime_error(
        (static_cast<int>(r) == c->GetLocalProcessId() ? "" : "process " + std::to_string(r) + ": ") +
        errors[r]);
    }
  }
}

//------------------------------------------------------------------------------
std::vector<std::uint32_t> vtkSAMRParallel::Holders(vtkMultiProcessController* c,
  const std::vector<bool>& held, const std::vector<std::string>& blockNames)
{
  const int rank = c->GetLocalProcessId();
  std::vector<int> mine(held.size()), all(held.size());
  for (std::size_t p = 0; p < held.size(); ++p)
  {
    mine[p] = held[p] ? rank + 1 : 0;
  }
  if (!held.empty())
  {
    c->AllReduce(mine.data(), all.data(), static_cast<vtkIdType>(held.size()), vtkCommunicator::MAX_OP);
  }
  std::vector<std::uint32_t> holder(held.size());
  for (std::size_t p = 0; p < held.size(); ++p)
  {
    if (all[p] == 0)
    {
      throw std::runtime_error(blockNames[p] +
        " has no data set on any process (did the reader load all levels? SetMaxLevel / "
        "SetMaximumLevelsToReadByDefault(0))");
    }
    holder[p] = static_cast<std::uint32_t>(all[p] - 1);
  }
  return holder;
}

//------------------------------------------------------------------------------
void vtkSAMRParallel::Exchange(
  vtkMultiProcessController* c, samrcxx::SamrDistribution& d, const samrcxx::Builder& builder)
{
  const int n = c->GetNumberOfProcesses();
  const int rank = c->GetLocalProcessId();
  // A process that cannot pack or take in its samples (a block whose array does not fit its
  // box, say) goes on with the protocol, sending the size -1 (no data) from then on, so that
  // no process waits for data that will not come; the processes then agree on the error.
  std::string error;
  auto send = [&](int to) {
    vtkIdType size = -1;
    rust::Vec<double> out;
    if (error.empty())
    {
      try
      {
        out = d.outgoing(builder, static_cast<std::uint32_t>(to));
        size = static_cast<vtkIdType>(out.size());
      }
      catch (const std::exception& e)
      {
        error = e.what();
      }
    }
    c->Send(&size, 1, to, SizeTag);
    if (size > 0)
    {
      c->Send(out.data(), size, to, DataTag);
    }
  };
  auto receive = [&](int from) {
    vtkIdType size = 0;
    c->Receive(&size, 1, from, SizeTag);
    if (size < 0)
    {
      return; // `from` failed: its own message comes with the agreement below
    }
    std::vector<double> in(static_cast<std::size_t>(size));
    if (size > 0)
    {
      c->Receive(in.data(), size, from, DataTag);
    }
    if (error.empty())
    {
      try
      {
        d.incoming(builder, static_cast<std::uint32_t>(from),
          rust::Slice<const double>(in.data(), in.size()));
      }
      catch (const std::exception& e)
      {
        error = e.what();
      }
    }
  };
  for (int i = 0; i < n; ++i)
  {
    for (int j = i + 1; j < n; ++j)
    {
      if (rank == i)
      {
        send(j);
        receive(j);
      }
      else if (rank == j)
      {
        receive(i);
        send(i);
      }
    }
  }
  Agree(c, error);
}
