#pragma once
// A pending list worked through by the ranks of a run in rounds (parallel/ranks.h, docs/scaling.md). In each
// round, positions [begin, end) of the list are dealt over the ranks (owns: cyclic, so that neighbouring items,
// which cost alike, go to different ranks); every rank computes its share, the shares are exchanged (to every rank,
// or to rank 0 alone), and the receivers take them. After each round the ranks agree, with the same answer on every
// rank, whether to go on:
// - a failure on any rank (computing or taking) ends every rank after that round;
// - so does a stop request on any rank, or an item a stop request made a rank leave undone; every rank then stops
//   after the same round, and what the receivers took of it is kept.
// The size of the next round may follow the duration of the last (its slowest rank's, the same on every rank). The
// result of an item must depend on the item alone, never on the rank or the round that computed it. Collective:
// every rank calls run_rounds with the same count and steps.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "parallel/ranks.h"
#include "parallel/stopwatch.h"

namespace rb {

// A rank's share of a round: its bytes, why an item failed ("" when none did), and whether a stop request made it
// leave items undone.
struct RoundShare {
  std::string bytes;
  std::string error;
  bool incomplete = false;
};

// What the receivers made of a round's shares: why they could not take them, and whether a share was incomplete.
struct RoundTaken {
  std::string error;
  bool incomplete = false;
};

struct RoundSteps {
  std::function<RoundShare(std::size_t begin, std::size_t end)> compute;  // this rank's share of [begin, end)
  // Every rank's share, in rank order: on every rank with to_every_rank, else on rank 0 alone.
  std::function<RoundTaken(const std::vector<std::string>& shares)> take;
  bool to_every_rank = true;
  std::size_t first_round = 1;  // items
  // The next round's items from the last round's and the slowest rank's seconds in it; empty: the first size.
  std::function<std::size_t(std::size_t last, double slowest_seconds)> next_round;
  std::function<void(std::size_t done)> after_round;  // optional, on every rank after a round that was taken
};

enum class RoundsEnd { complete, stopped, failed };

struct RoundsOutcome {
  RoundsEnd end = RoundsEnd::complete;
  std::string error;     // failed: this rank's message, "" when the failure was another rank's alone
  std::size_t done = 0;  // positions of the list in rounds that were taken
};

inline RoundsOutcome run_rounds(const RankGroup& ranks, std::size_t count, const RoundSteps& steps,
                                const std::atomic<bool>* stop) {
  RoundsOutcome out;
  std::size_t size = std::max<std::size_t>(steps.first_round, 1);
  std::vector<std::string> shares;
  for (std::size_t begin = 0; begin < count;) {
    const std::size_t end = std::min(count, begin + size);
    const auto t0 = std::chrono::steady_clock::now();
    const RoundShare mine = steps.compute(begin, end);
    const double slowest = ranks.max(seconds_since(t0));
    if (steps.next_round) size = std::max<std::size_t>(steps.next_round(size, slowest), 1);
    if (steps.to_every_rank)
      shares = ranks.all_gather(mine.bytes);
    else
      ranks.gather_to_root(mine.bytes, shares);
    RoundTaken taken;
    if (steps.to_every_rank || ranks.is_root()) taken = steps.take(shares);
    const std::string& error = !taken.error.empty() ? taken.error : mine.error;
    if (ranks.any(!error.empty())) {
      out.end = RoundsEnd::failed;
      out.error = error;
      return out;
    }
    out.done = end;
    if (steps.after_round) steps.after_round(end);
    const bool more = end < count;
    const bool stop_now = more && stop != nullptr && stop->load(std::memory_order_relaxed);
    if (ranks.any(mine.incomplete || taken.incomplete || stop_now)) {
      out.end = RoundsEnd::stopped;
      return out;
    }
    begin = end;
  }
  return out;
}

}  // namespace rb
