#pragma once
// Ranks simulated by threads (tests only): a RankGroup whose collectives meet at a barrier, so that the code that
// shares work over the ranks of an MPI job (parallel/ranks.h) is tested in one process, serial build included.
#include <algorithm>
#include <barrier>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "parallel/ranks.h"

namespace rb {

// Ranks as threads: every collective deposits its bytes, waits for all, reads, waits again.
struct SharedExchange {
  explicit SharedExchange(int n) : size(n), barrier(n), slots(n) {}
  int size;
  std::barrier<> barrier;
  std::vector<std::string> slots;
};

class ThreadRank : public RankGroup {
 public:
  ThreadRank(int rank, SharedExchange& shared) : rank_(rank), shared_(shared) {}
  int rank() const override { return rank_; }
  int size() const override { return shared_.size; }
  std::vector<std::string> all_gather(const std::string& mine) const override {
    shared_.slots[rank_] = mine;
    shared_.barrier.arrive_and_wait();
    std::vector<std::string> out = shared_.slots;
    shared_.barrier.arrive_and_wait();
    return out;
  }
  void gather_to_root(const std::string& mine, std::vector<std::string>& all) const override {
    all = all_gather(mine);
    if (rank_ != 0) all.clear();
  }
  std::string broadcast(const std::string& from_root) const override {
    return all_gather(rank_ == 0 ? from_root : std::string()).front();
  }
  bool any(bool mine) const override {
    for (const std::string& s : all_gather(mine ? "1" : "0"))
      if (s == "1") return true;
    return false;
  }
  double max(double mine) const override {
    std::string bytes(sizeof mine, '\0');
    std::memcpy(bytes.data(), &mine, sizeof mine);
    double out = mine;
    for (const std::string& s : all_gather(bytes)) {
      double x = 0;
      std::memcpy(&x, s.data(), sizeof x);
      out = std::max(out, x);
    }
    return out;
  }

 private:
  int rank_;
  SharedExchange& shared_;
};

// Runs body(group) on `ranks` threads, one simulated rank each.
template <class Body>
void run_on_thread_ranks(int ranks, const Body& body) {
  SharedExchange shared(ranks);
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r)
    threads.emplace_back([&, r] {
      ThreadRank group(r, shared);
      body(group);
    });
  for (std::thread& t : threads) t.join();
}

}  // namespace rb
