#include "nn/distributed/communicator.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <stdexcept>

#include <fmt/format.h>

#ifdef MWAE_HAVE_MPI
#include <mpi.h>
#endif

// Every operation of one process is the identity (or a copy), in a build with MPI or without: only
// the MPI_COMM_WORLD communicator, which world() makes under a launcher, reaches the #ifdef'd calls.

namespace nn {

namespace {

// The size a launcher gives its processes in their environment: OpenMPI's mpirun, the PMI of
// MPICH's launchers, and Slurm's srun (its step's tasks: SLURM_NTASKS is also set in a batch
// script, where a program started without srun runs alone); 1 when started alone.
long launched_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"}) {
    if (const char* value = std::getenv(name)) return std::strtol(value, nullptr, 10);
  }
  return 1;
}

// Adds the time of the operation in its scope to `seconds`.
class Timed {
 public:
  explicit Timed(double& seconds) : seconds_(seconds), start_(std::chrono::steady_clock::now()) {}
  ~Timed() { seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  double& seconds_;
  std::chrono::steady_clock::time_point start_;
};

#ifdef MWAE_HAVE_MPI
void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(fmt::format("MPI: {} failed: {}", what, std::string(text, std::size_t(length))));
}

int as_int(std::size_t count) {
  if (count > std::size_t(1) << 30)
    throw std::invalid_argument(fmt::format("MPI: {} values exceed one message", count));
  return int(count);
}
#endif

}  // namespace

bool launched_as_one_of_many() { return launched_size() > 1; }

Communicator* Communicator::several_ = nullptr;

Communicator* Communicator::several() { return several_; }

Communicator& Communicator::single() {
  static Communicator one(0, 1, false);
  return one;
}

Communicator& Communicator::world() {
#ifdef MWAE_HAVE_MPI
  static Communicator& chosen = []() -> Communicator& {
    if (!launched_as_one_of_many()) return single();
    // FUNNELED: OpenMP's threads run the products; only the main thread calls MPI.
    int provided = 0;
    check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    // Errors return codes, which check() turns into exceptions naming the call.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    static Communicator mpi(rank, size, true);
    if (size > 1) several_ = &mpi;
    return mpi;
  }();
  return chosen;
#else
  if (launched_as_one_of_many())
    throw std::runtime_error(
        "this motion-wae was built without MPI (MWAE_MPI off, or OpenMPI not found), and started as one of several "
        "processes: each would train alone; rebuild it with libopenmpi-dev installed");
  return single();
#endif
}

Communicator::~Communicator() {
#ifdef MWAE_HAVE_MPI
  int finalized = 1;
  if (mpi_ && MPI_Finalized(&finalized) == MPI_SUCCESS && !finalized) MPI_Finalize();
#endif
}

std::string Communicator::name() const { return size_ > 1 ? fmt::format("rank {} of {}", rank_, size_) : ""; }

void Communicator::sum([[maybe_unused]] float* data, [[maybe_unused]] std::size_t count) {
  if (!mpi_) return;
#ifdef MWAE_HAVE_MPI
  Timed timed(seconds_);
  check(MPI_Allreduce(MPI_IN_PLACE, data, as_int(count), MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD), "MPI_Allreduce");
#endif
}

void Communicator::sum([[maybe_unused]] double* data, [[maybe_unused]] std::size_t count) {
  if (!mpi_) return;
#ifdef MWAE_HAVE_MPI
  Timed timed(seconds_);
  check(MPI_Allreduce(MPI_IN_PLACE, data, as_int(count), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD), "MPI_Allreduce");
#endif
}

void Communicator::gather(const float* mine, float* all, const std::vector<int>& counts) {
  if (int(counts.size()) != size_)
    throw std::invalid_argument(fmt::format("gather: {} counts for {} ranks", counts.size(), size_));
  if (!mpi_) {
    std::copy(mine, mine + counts[0], all);
    return;
  }
#ifdef MWAE_HAVE_MPI
  Timed timed(seconds_);
  std::vector<int> offsets(counts.size(), 0);
  for (std::size_t r = 1; r < counts.size(); ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
  check(MPI_Allgatherv(mine, counts[std::size_t(rank_)], MPI_FLOAT, all, counts.data(), offsets.data(), MPI_FLOAT,
                       MPI_COMM_WORLD),
        "MPI_Allgatherv");
#endif
}

void Communicator::broadcast([[maybe_unused]] double* data, [[maybe_unused]] std::size_t count) {
  if (!mpi_) return;
#ifdef MWAE_HAVE_MPI
  Timed timed(seconds_);
  check(MPI_Bcast(data, as_int(count), MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Bcast");
#endif
}

bool Communicator::any(bool flag) {
  int value = flag ? 1 : 0;
  if (mpi_) {
#ifdef MWAE_HAVE_MPI
    Timed timed(seconds_);
    check(MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD), "MPI_Allreduce");
#endif
  }
  return value != 0;
}

std::vector<int> Communicator::differing_from_root(std::uint64_t value) {
  std::vector<std::uint64_t> all(std::size_t(size_), value);
  if (mpi_) {
#ifdef MWAE_HAVE_MPI
    Timed timed(seconds_);
    check(MPI_Allgather(&value, 1, MPI_UINT64_T, all.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD), "MPI_Allgather");
#endif
  }
  std::vector<int> differing;
  for (int r = 1; r < size_; ++r)
    if (all[std::size_t(r)] != all[0]) differing.push_back(r);
  return differing;
}

void Communicator::abort(int code) {
#ifdef MWAE_HAVE_MPI
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

double Communicator::take_seconds() {
  const double s = seconds_;
  seconds_ = 0;
  return s;
}

}  // namespace nn
