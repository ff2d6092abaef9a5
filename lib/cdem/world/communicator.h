#pragma once
// What the world needs from the processes that share a run: their count, its own place
// among them, and two collective exchanges. One process needs none (World's default); the
// MPI one is in cdem/parallel, which only the app links.
#include <string>
#include <vector>

namespace cdem {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Every rank's bytes, in rank order, on every rank. Collective.
  virtual std::vector<std::string> allGather(const std::string& mine) = 0;
  /// Whether any rank says true. Collective.
  virtual bool anyTrue(bool mine) = 0;
};

}  // namespace cdem
