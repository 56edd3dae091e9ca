#pragma once
// The processes of a data-parallel run (docs/distributed.md): one rank each, all holding the whole
// model. Over MPI when the program was built with it (MWAE_MPI) and started by a launcher (mpirun,
// srun); otherwise one process, for which every operation below is the identity.
//
//   nn::Communicator& world = nn::Communicator::world();   // initializes MPI under mpirun
//   world.sum(gradients.data(), gradients.size());        // every rank gets the sum of all
//   if (world.any(interrupted)) ...                        // every rank gets the same answer
//
// Every operation is collective: each rank must call the same ones in the same order, or the run
// hangs. So a decision that stops or branches a run (an error, Ctrl-C, early stopping) is taken on
// values every rank shares, and an error on one rank alone ends the whole run (abort), never that
// rank only.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace nn {

class Communicator {
 public:
  // This program's processes. Under a launcher (mpirun, srun) in a build with MPI, MPI is
  // initialized on the first call and finalized at exit. A build without MPI started as one of
  // several processes throws: each would train alone.
  static Communicator& world();
  // One process, whatever the launcher: for the tests and the commands that never share work.
  static Communicator& single();
  // world() when it was made of several ranks; else nullptr (for an error handler: it never throws).
  static Communicator* several();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }
  // "rank 1 of 2", or "" for one process: to prefix what one rank alone reports.
  std::string name() const;

  // In place: data[k] ← Σ over the ranks of their data[k]; the same sum, to the bit, on every rank.
  void sum(float* data, std::size_t count);
  void sum(double* data, std::size_t count);
  // `all` ← every rank's `mine` in rank order; counts[r] is rank r's number of values.
  void gather(const float* mine, float* all, const std::vector<int>& counts);
  // Root's values, on every rank.
  void broadcast(double* data, std::size_t count);
  // True on every rank when `flag` is true on any.
  bool any(bool flag);
  // The ranks whose `value` differs from root's (none: an empty list); the same list on every rank.
  std::vector<int> differing_from_root(std::uint64_t value);
  // Ends every rank of the run now, with this exit code (a lone rank's error).
  [[noreturn]] void abort(int code);

  // Seconds spent in the operations above since the last call: communication and waiting.
  double take_seconds();

  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;
  ~Communicator();

 private:
  Communicator(int rank, int size, bool mpi) : rank_(rank), size_(size), mpi_(mpi) {}
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;  // MPI_COMM_WORLD; else one process
  double seconds_ = 0;
  static Communicator* several_;
};

// Whether a launcher started this process as one of several (its environment says so).
bool launched_as_one_of_many();

}  // namespace nn
