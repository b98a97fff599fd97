#pragma once
// MPI for the commands that shard work over ranks (`mpirun -n K mobimo reach build ...`,
// `mpirun -n K mobimo bench plan ...`). A plain run (no mpirun) never touches MPI, so the
// single-process path needs no MPI runtime and pays nothing.
#include <string>
#include <vector>

namespace mobimo::cli {

/// RAII owner of MPI_Init/MPI_Finalize for one command. Construct it in the command's callback:
/// under mpirun it joins MPI_COMM_WORLD; otherwise it is a one-rank session without MPI calls.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  /// True when started by mpirun/mpiexec (OpenMPI or PMIx environment variables present).
  static bool launchedByMpirun();

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  [[nodiscard]] bool isRoot() const { return rank_ == 0; }

  /// Every rank passes its bytes; rank 0 receives all of them in rank order (other ranks get
  /// an empty vector). With one rank this returns {bytes}.
  [[nodiscard]] std::vector<std::string> gatherToRoot(const std::string& bytes) const;

  /// Rank 0's bytes, on every rank.
  [[nodiscard]] std::string broadcastFromRoot(const std::string& bytes) const;

  /// Wait for all ranks.
  void barrier() const;

 private:
  bool initialized_ = false;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace mobimo::cli
