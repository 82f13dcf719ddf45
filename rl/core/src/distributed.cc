#include "rl/distributed.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <type_traits>

#ifdef UMV_HAVE_MPI
#include <mpi.h>
#endif

namespace rl {
namespace {
Communicator& MutableWorld() {
  static Communicator world;
  return world;
}
#ifdef UMV_HAVE_MPI
bool g_initialized = false;
#endif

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

namespace {
// MPI_Allreduce(MPI_SUM) in place, with the time and bytes accounted
template <class T>
void SumInPlace(std::span<T> v, double& seconds, double& bytes) {
  const CommTimer timer{seconds};
  bytes += static_cast<double>(v.size_bytes());
#ifdef UMV_HAVE_MPI
  MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()),
                std::is_same_v<T, double> ? MPI_DOUBLE : MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD);
#endif
}
}  // namespace

void Communicator::Sum(std::span<double> v) const {
  if (distributed()) SumInPlace(v, comm_seconds_, comm_bytes_);
}

void Communicator::Sum(std::span<float> v) const {
  if (distributed()) SumInPlace(v, comm_seconds_, comm_bytes_);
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

std::vector<std::string> Communicator::GatherToRoot(const std::string& bytes) const {
  if (!distributed()) return {bytes};
  const CommTimer timer{comm_seconds_};
  comm_bytes_ += static_cast<double>(bytes.size());
#ifdef UMV_HAVE_MPI
  const int n = static_cast<int>(bytes.size());
  std::vector<int> sizes(rank_ == 0 ? static_cast<std::size_t>(size_) : 0), offsets;
  MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (rank_ == 0) {
    int total = 0;
    for (int s : sizes) {
      offsets.push_back(total);
      total += s;
    }
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(bytes.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  for (std::size_t r = 0; r < sizes.size(); ++r)
    out.push_back(all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(sizes[r])));
  return out;
#else
  return {bytes};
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
