// Data-parallel training over MPI (Open MPI): the ranks of one job, each stepping its own
// environments, summing gradients and statistics with MPI_Allreduce. Without MPI in the
// build, or in a process not started by mpirun, there is one rank and every reduction is the
// identity, so single-process runs take exactly the code path they always took.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rl {

class Communicator {
 public:
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }
  /// Element-wise sums over the ranks, in place (MPI_Allreduce).
  void Sum(std::span<double> v) const;
  void Sum(std::span<float> v) const;
  /// Every rank's `bytes`, in rank order, on rank 0 (MPI_Gatherv); empty on the others.
  std::vector<std::string> GatherToRoot(const std::string& bytes) const;
  /// Rank `root`'s values on every rank (MPI_Bcast).
  void Broadcast(std::span<float> v, int root = 0) const;
  /// Wall time spent in Sum and Broadcast so far, and the bytes they reduced [s], [B].
  double comm_seconds() const { return comm_seconds_; }
  double comm_bytes() const { return comm_bytes_; }
  /// Ends the whole job with `message` (MPI_Abort), e.g. when one rank cannot go on.
  [[noreturn]] void Abort(const std::string& message) const;

  /// The job's communicator: MPI_COMM_WORLD under mpirun, else one rank.
  static const Communicator& World();

 private:
  friend void InitDistributed(int& argc, char**& argv);
  int rank_ = 0, size_ = 1;
  mutable double comm_seconds_ = 0.0, comm_bytes_ = 0.0;
};

/// MPI_Init when MPI is built in and the process was started by mpirun (OMPI_COMM_WORLD_SIZE
/// set); otherwise nothing. Call once, first thing in main.
void InitDistributed(int& argc, char**& argv);
/// MPI_Finalize when InitDistributed initialized MPI.
void FinalizeDistributed();
/// True when this build has MPI.
bool MpiBuiltIn();

}  // namespace rl
