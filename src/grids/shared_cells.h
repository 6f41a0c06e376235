#pragma once
// The cell loop of grids/second_order_cells.h over the ranks of a distributed run (parallel/ranks.h). Rank 0
// holds the store: it tells every rank which cells an earlier run recorded (so a run may resume with any number
// of ranks). The pending cells go in rounds of a few per thread and rank (parallel/rounds.h): every rank receives
// every estimate of a round and rank 0 records them. A stop request is agreed at the end of a round, so that every
// rank stops after the same one (Interrupted); a failure of rank 0's store ends every rank.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "grids/interrupt.h"
#include "grids/second_order.h"
#include "parallel/ranks.h"
#include "parallel/rounds.h"

namespace rb {

namespace shared_cells {

// One estimate as exchanged: its position in the list, whether it was made, and the cell.
struct Record {
  std::int64_t position = 0, made = 0, paths = 0, at_budget = 0;
  double value = 0, std_error = 0;
};

inline void append(std::string& bytes, long position, bool made, const SecondOrderCell& c) {
  const Record r{position, made ? 1 : 0, c.paths, c.at_budget ? 1 : 0, c.value, c.std_error};
  bytes.append(reinterpret_cast<const char*>(&r), sizeof r);
}

template <class Visit>
void for_each(const std::string& bytes, const Visit& visit) {
  if (bytes.size() % sizeof(Record) != 0) throw std::runtime_error("shared cells: a message of the wrong size");
  for (std::size_t at = 0; at < bytes.size(); at += sizeof(Record)) {
    Record r;
    std::memcpy(&r, bytes.data() + at, sizeof r);
    visit(static_cast<long>(r.position), r.made != 0, SecondOrderCell{r.value, r.std_error, r.paths, r.at_budget != 0});
  }
}

// The size of a round, in cells per thread and rank, follows its duration (the slowest rank's, the same on every
// rank): doubled while a round takes under kShortRound, halved over kLongRound. Long rounds even out the cells'
// costs between the ranks (each waits for the slowest at the end of a round); short ones lose little to a stop
// request or a killed rank. Which rank estimates a cell never changes the cell.
inline constexpr double kShortRound = 0.25, kLongRound = 2.0;
inline constexpr long kFirstRound = 4, kLargestRound = 1 << 14;

inline long next_round(long per_thread, double slowest_seconds) {
  if (slowest_seconds < kShortRound) return std::min(2 * per_thread, kLargestRound);
  if (slowest_seconds > kLongRound) return std::max(per_thread / 2, 1L);
  return per_thread;
}

}  // namespace shared_cells

template <class Estimate>
std::vector<SecondOrderCell> estimate_shared_cells(const std::vector<long>& ids, int nthreads,
                                                   const SecondOrderCheckpoint& checkpoint, const char* what,
                                                   const Estimate& estimate) {
  const RankGroup& ranks = *checkpoint.ranks;
  std::vector<SecondOrderCell> cells(ids.size());
  std::vector<char> known(ids.size(), 0);
  std::string recorded;  // rank 0: the cells the store knows
  if (ranks.is_root() && checkpoint.store)
    for (long k = 0; k < static_cast<long>(ids.size()); ++k)
      if (const auto cell = checkpoint.store->known(checkpoint.table, ids[k])) shared_cells::append(recorded, k, true, *cell);
  shared_cells::for_each(ranks.broadcast(recorded), [&](long k, bool, const SecondOrderCell& c) {
    cells[k] = c;
    known[k] = 1;
  });
  std::vector<long> pending;
  for (long k = 0; k < static_cast<long>(ids.size()); ++k)
    if (!known[k]) pending.push_back(k);
  const long per_rank_round = static_cast<long>(nthreads) * ranks.size();  // items of one cell per thread and rank
  long per_thread = shared_cells::kFirstRound;
  RoundSteps steps;
  steps.first_round = static_cast<std::size_t>(per_thread * per_rank_round);
  steps.next_round = [&](std::size_t, double slowest) {
    per_thread = shared_cells::next_round(per_thread, slowest);
    return static_cast<std::size_t>(per_thread * per_rank_round);
  };
  steps.compute = [&](std::size_t begin, std::size_t end) {
    std::vector<long> mine;
    for (std::size_t q = begin; q < end; ++q)
      if (ranks.owns(q)) mine.push_back(pending[q]);
    std::vector<char> made(mine.size(), 0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
    for (long j = 0; j < static_cast<long>(mine.size()); ++j) {
      if (stop_requested(checkpoint.stop)) continue;
      cells[mine[j]] = estimate(ids[mine[j]]);
      made[j] = 1;
    }
    RoundShare share;
    for (std::size_t j = 0; j < mine.size(); ++j) shared_cells::append(share.bytes, mine[j], made[j] != 0, cells[mine[j]]);
    return share;
  };
  steps.take = [&](const std::vector<std::string>& shares) {
    RoundTaken taken;
    for (const std::string& from : shares)
      shared_cells::for_each(from, [&](long k, bool was_made, const SecondOrderCell& c) {
        if (!was_made) {
          taken.incomplete = true;
          return;
        }
        cells[k] = c;
        if (ranks.is_root() && checkpoint.store && taken.error.empty()) {
          try {
            checkpoint.store->record(checkpoint.table, ids[k], c);
          } catch (const std::exception& e) {
            taken.error = e.what();
          }
        }
      });
    return taken;
  };
  const RoundsOutcome outcome = run_rounds(ranks, pending.size(), steps, checkpoint.stop);
  if (outcome.end == RoundsEnd::failed)
    throw std::runtime_error(outcome.error.empty() ? "rank 0 could not record the second-order estimates" : outcome.error);
  if (outcome.end == RoundsEnd::stopped) throw Interrupted(what);
  return cells;
}

}  // namespace rb
