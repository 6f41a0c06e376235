#pragma once
// The processes of one run: a single process, or the ranks of an MPI job (the MPI build, `make mpi`,
// docs/scaling.md). This is the whole of what the code knows of MPI: a rank and a size to share work by
// (owns), and a few collective exchanges of bytes. Rank 0 alone reads checkpoints, writes files and prints; the
// other ranks compute their share and send it there.
//
// Contract of the collective calls: every rank of the group makes the same calls in the same order, from the
// thread that started the run (OpenMP threads inside a rank never call them). They return only when every rank
// has made the call.
#include <cstddef>
#include <string>
#include <vector>

namespace rb {

class RankGroup {
 public:
  virtual ~RankGroup() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool is_root() const { return rank() == 0; }
  bool distributed() const { return size() > 1; }
  // Item k of a list (a position, not an id) is computed by rank k mod size: neighbouring items cost alike
  // (cells near grazing incidence, planes near 90 deg), so the cyclic deal spreads the costly ones evenly.
  bool owns(std::size_t k) const { return static_cast<int>(k % static_cast<std::size_t>(size())) == rank(); }

  // Every rank's bytes, in rank order, on every rank.
  virtual std::vector<std::string> all_gather(const std::string& mine) const = 0;
  // Every rank's bytes, in rank order, on rank 0; the other ranks get an empty vector.
  std::vector<std::string> gather_to_root(const std::string& mine) const {
    std::vector<std::string> all;
    gather_to_root(mine, all);
    return all;
  }
  // The same into `all`, whose strings keep their capacity between calls (large messages in a loop then cost
  // no fresh pages).
  virtual void gather_to_root(const std::string& mine, std::vector<std::string>& all) const = 0;
  // Rank 0's bytes on every rank (the others' argument is ignored).
  virtual std::string broadcast(const std::string& from_root) const = 0;
  // True on every rank when any rank passes true.
  virtual bool any(bool mine) const = 0;
  // The largest of the ranks' values, on every rank.
  virtual double max(double mine) const = 0;
};

// The process of a run without MPI: rank 0 of 1; every exchange returns what it is given.
const RankGroup& single_process();

// The group of this executable's run, started by the entry point before anything else and ended after it
// (MPI_Init_thread / MPI_Finalize in the MPI build; nothing in the serial one, whose group is single_process()).
class RankSession {
 public:
  RankSession(int& argc, char**& argv);
  ~RankSession();
  RankSession(const RankSession&) = delete;
  RankSession& operator=(const RankSession&) = delete;
  const RankGroup& group() const;
  // Ends MPI now (before a quick exit that skips the destructor); the destructor then does nothing.
  void end();
  // Ends the whole job with `status` at once (a rank that failed alone while the others wait in an exchange).
  [[noreturn]] static void abort_job(int status);
  // "serial" or the MPI library's name and version, for the provenance.
  static std::string library();
};

}  // namespace rb
