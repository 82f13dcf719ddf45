#include "rl/distributed.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>

#ifdef UMV_HAVE_MPI
#include <mpi.h>
#endif

namespace rl {
namespace {
Communicator& MutableWorld() {
  static Communicator world;
  return world;
}
bool g_initialized = false;

// adds the wall time of a collective to the communicator's account
struct CommTimer {
  double& seconds;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~CommTimer() { seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};
}  // namespace

const Communicator& Communicator::World() { return MutableWorld(); }

bool MpiBuiltIn() {
#ifdef UMV_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void InitDistributed(int& argc, char**& argv) {
#ifdef UMV_HAVE_MPI
  // only under mpirun: a plain `umv` never touches MPI
  if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr && std::getenv("PMI_SIZE") == nullptr) return;
  MPI_Init(&argc, &argv);
  g_initialized = true;
  Communicator& w = MutableWorld();
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size_);
#else
  (void)argc;
  (void)argv;
#endif
}

void FinalizeDistributed() {
#ifdef UMV_HAVE_MPI
  if (g_initialized) MPI_Finalize();
  g_initialized = false;
#endif
}

void Communicator::Sum(std::span<double> v) const {
  if (!distributed()) return;
  const CommTimer timer{comm_seconds_};
  comm_bytes_ += static_cast<double>(v.size_bytes());
#ifdef UMV_HAVE_MPI
  MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
#endif
}

void Communicator::Sum(std::span<float> v) const {
  if (!distributed()) return;
  const CommTimer timer{comm_seconds_};
  comm_bytes_ += static_cast<double>(v.size_bytes());
#ifdef UMV_HAVE_MPI
  MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD);
#endif
}

void Communicator::Broadcast(std::span<float> v, int root) const {
  if (!distributed()) return;
  const CommTimer timer{comm_seconds_};
  comm_bytes_ += static_cast<double>(v.size_bytes());
#ifdef UMV_HAVE_MPI
  MPI_Bcast(v.data(), static_cast<int>(v.size()), MPI_FLOAT, root, MPI_COMM_WORLD);
#else
  (void)root;
#endif
}

void Communicator::Abort(const std::string& message) const {
  std::fprintf(stderr, "error: rank %d of %d: %s\n", rank_, size_, message.c_str());
#ifdef UMV_HAVE_MPI
  if (distributed()) MPI_Abort(MPI_COMM_WORLD, 1);
#endif
  std::exit(1);
}

}  // namespace rl
