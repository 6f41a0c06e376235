#pragma once
// The per-cell loop of second order shared by the r-tables, the grids and the coarse field (grids/-internal):
// estimates of a list of cells, those a checkpoint knows taken from it, the others made in parallel, one cell at a
// time (cells differ in cost by orders of magnitude, grazing and backscatter) and recorded. On a stop request no
// new cell starts and, after the running ones are recorded, Interrupted(what) is thrown; a failure of the store
// stops the same way and is rethrown.
//
// With several ranks (SecondOrderCheckpoint::ranks) the cells are shared out in rounds (grids/shared_cells.h):
// the same estimates, bit for bit, since a cell's random numbers depend on its id alone.
#include <atomic>
#include <exception>
#include <vector>

#include "grids/interrupt.h"
#include "grids/second_order.h"
#include "grids/shared_cells.h"

namespace rb {

template <class Estimate>
std::vector<SecondOrderCell> estimate_cell_list(const std::vector<long>& ids, int nthreads,
                                                const SecondOrderCheckpoint& checkpoint, const char* what,
                                                const Estimate& estimate) {
  if (checkpoint.ranks && checkpoint.ranks->distributed())
    return estimate_shared_cells(ids, nthreads, checkpoint, what, estimate);
  std::vector<SecondOrderCell> cells(ids.size());
  std::vector<long> pending;  // positions in ids
  for (long k = 0; k < static_cast<long>(ids.size()); ++k) {
    if (checkpoint.store) {
      if (const auto known = checkpoint.store->known(checkpoint.table, ids[k])) {
        cells[k] = *known;
        continue;
      }
    }
    pending.push_back(k);
  }
  std::exception_ptr failure;
  std::atomic<bool> failed{false};
  long skipped = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads) reduction(+ : skipped)
  for (long q = 0; q < static_cast<long>(pending.size()); ++q) {
    if (stop_requested(checkpoint.stop) || failed.load(std::memory_order_relaxed)) {
      ++skipped;
      continue;
    }
    const long k = pending[q];
    cells[k] = estimate(ids[k]);
    if (checkpoint.store) {
#pragma omp critical(rb_second_order_checkpoint)
      {
        if (!failure) {
          try {
            checkpoint.store->record(checkpoint.table, ids[k], cells[k]);
          } catch (...) {
            failure = std::current_exception();
            failed = true;
          }
        }
      }
    }
  }
  if (failure) std::rethrow_exception(failure);
  if (skipped > 0) throw Interrupted(what);
  return cells;
}

// Cells 0 .. n - 1.
template <class Estimate>
std::vector<SecondOrderCell> estimate_cells(long n, int nthreads, const SecondOrderCheckpoint& checkpoint,
                                            const char* what, const Estimate& estimate) {
  std::vector<long> ids(static_cast<std::size_t>(n));
  for (long c = 0; c < n; ++c) ids[static_cast<std::size_t>(c)] = c;
  return estimate_cell_list(ids, nthreads, checkpoint, what, estimate);
}

}  // namespace rb
