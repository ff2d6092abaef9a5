#include "cdem/parallel/mpi_communicator.h"

#include <mpi.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace cdem::parallel {

namespace {

// A launcher tells its processes who they are in the environment; without one, cdem is one
// process and must not need MPI's runtime.
bool startedByLauncher() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name)) return true;
  return false;
}

void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(std::string("MPI ") + what + " failed: " + std::string(text, static_cast<std::size_t>(length)));
}

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<std::string> allGather(const std::string& mine) override {
    const auto n = static_cast<std::size_t>(size_);
    if (mine.size() > static_cast<std::size_t>(INT32_MAX))
      throw std::runtime_error("MPI allgather: a rank's share is over 2 GB");
    int length = static_cast<int>(mine.size());
    lengths_.resize(n);
    check(MPI_Allgather(&length, 1, MPI_INT, lengths_.data(), 1, MPI_INT, MPI_COMM_WORLD), "allgather");
    offsets_.resize(n);
    std::size_t total = 0;
    for (std::size_t r = 0; r < n; ++r) {
      offsets_[r] = static_cast<int>(total);
      total += static_cast<std::size_t>(lengths_[r]);
    }
    if (total > static_cast<std::size_t>(INT32_MAX))
      throw std::runtime_error("MPI allgather: the ranks' shares are over 2 GB together");
    all_.resize(total);
    check(MPI_Allgatherv(mine.data(), length, MPI_BYTE, all_.data(), lengths_.data(), offsets_.data(), MPI_BYTE,
                         MPI_COMM_WORLD),
          "allgatherv");
    std::vector<std::string> out(n);
    for (std::size_t r = 0; r < n; ++r)
      out[r].assign(all_.data() + offsets_[r], static_cast<std::size_t>(lengths_[r]));
    return out;
  }

  bool anyTrue(bool mine) override {
    int in = mine ? 1 : 0, out = 0;
    check(MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD), "allreduce");
    return out != 0;
  }

 private:
  int rank_ = 0, size_ = 1;
  std::vector<int> lengths_, offsets_;
  std::vector<char> all_;
};

void finalise() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

}  // namespace

std::shared_ptr<Communicator> launchedProcesses() {
  static std::shared_ptr<Communicator> processes = []() -> std::shared_ptr<Communicator> {
    if (!startedByLauncher()) return nullptr;
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) {
      check(MPI_Init(nullptr, nullptr), "init");
      std::atexit(finalise);
    }
    auto world = std::make_shared<MpiCommunicator>();
    if (world->size() == 1) return nullptr;
    return world;
  }();
  return processes;
}

void abortAll(int code) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

}  // namespace cdem::parallel
