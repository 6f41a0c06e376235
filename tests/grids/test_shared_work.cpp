// The loops that share work over the ranks of a run (parallel/shared_map.h, grids/shared_cells.h, the rho_surf
// table and the second-order albedo curve): with 1, 2 and 3 ranks simulated by threads (tests/thread_ranks.h)
// every rank ends with what one process computes alone, bit for bit; rank 0 alone reads and feeds the store, a
// resume on another number of ranks estimates only the cells not recorded, and a stop requested on one rank stops
// every rank after the same round.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "grids/brdf_grid.h"
#include "grids/interrupt.h"
#include "grids/second_order.h"
#include "grids/second_order_cells.h"
#include "integrate/rho_surf.h"
#include "model/anisotropic_gaussian_slopes.h"
#include "model/gaussian_slopes.h"
#include "model/geometry.h"
#include "parallel/rounds.h"
#include "parallel/shared_map.h"
#include "thread_ranks.h"

using namespace rb;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A cell's estimate as a function of its id alone, with costs that differ by cell.
SecondOrderCell cell_of(long id) {
  double v = 0;
  for (long k = 0; k < 200 * (1 + id % 7); ++k) v += std::sin(0.001 * static_cast<double>(id * k + 1));
  return SecondOrderCell{v, std::abs(v) * 1e-3, 100 + id, id % 5 == 0};
}

class MemoryCells : public SecondOrderCellStore {
 public:
  std::map<long, SecondOrderCell> cells;
  mutable std::mutex mutex;
  std::optional<SecondOrderCell> known(int, long cell) const override {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = cells.find(cell);
    if (it == cells.end()) return std::nullopt;
    return it->second;
  }
  void record(int, long cell, const SecondOrderCell& e) override {
    std::lock_guard<std::mutex> lock(mutex);
    cells[cell] = e;
  }
};

bool same_cells(const std::vector<SecondOrderCell>& a, const std::vector<SecondOrderCell>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!same_bits(a[k].value, b[k].value) || !same_bits(a[k].std_error, b[k].std_error) || a[k].paths != b[k].paths ||
        a[k].at_budget != b[k].at_budget)
      return false;
  return true;
}

}  // namespace

TEST_CASE("shared_map gives every rank every value, for any number of ranks and threads") {
  const long n = 101;
  std::vector<double> alone(2 * n);
  shared_map(nullptr, n, 2, 2, alone.data(), [](long k, double* out) {
    out[0] = std::exp(-0.01 * static_cast<double>(k));
    out[1] = static_cast<double>(k * k);
  });
  for (int ranks : {1, 2, 3}) {
    std::vector<std::vector<double>> got(ranks, std::vector<double>(2 * n, -1.0));
    run_on_thread_ranks(ranks, [&](const RankGroup& g) {
      shared_map(&g, n, 2, 1, got[g.rank()].data(), [](long k, double* out) {
        out[0] = std::exp(-0.01 * static_cast<double>(k));
        out[1] = static_cast<double>(k * k);
      });
    });
    for (int r = 0; r < ranks; ++r) CHECK(std::memcmp(got[r].data(), alone.data(), alone.size() * sizeof(double)) == 0);
  }
}

// The round driver alone: each rank's share is the positions it owns of the round, as 8-byte integers.
RoundSteps counting_rounds(const RankGroup& g, std::vector<int>& seen, std::vector<std::size_t>& round_ends) {
  RoundSteps steps;
  steps.first_round = 1;
  steps.next_round = [](std::size_t last, double) { return last + 1; };  // rounds of 1, 2, 3, ... items
  steps.compute = [&g](std::size_t begin, std::size_t end) {
    RoundShare share;
    for (std::size_t q = begin; q < end; ++q)
      if (g.owns(q)) share.bytes.append(reinterpret_cast<const char*>(&q), sizeof q);
    return share;
  };
  steps.take = [&seen](const std::vector<std::string>& shares) {
    for (const std::string& from : shares)
      for (std::size_t at = 0; at + sizeof(std::size_t) <= from.size(); at += sizeof(std::size_t)) {
        std::size_t q = 0;
        std::memcpy(&q, from.data() + at, sizeof q);
        ++seen.at(q);
      }
    return RoundTaken{};
  };
  steps.after_round = [&round_ends](std::size_t done) { round_ends.push_back(done); };
  return steps;
}

TEST_CASE("rounds over ranks: every item taken once, rounds of the sizes asked, the same on every rank") {
  const std::size_t n = 50;
  for (int ranks : {1, 2, 3})
    for (bool to_every_rank : {true, false}) {
      std::vector<std::vector<int>> seen(ranks, std::vector<int>(n, 0));
      std::vector<std::vector<std::size_t>> ends(ranks);
      std::vector<RoundsOutcome> out(ranks);
      run_on_thread_ranks(ranks, [&](const RankGroup& g) {
        RoundSteps steps = counting_rounds(g, seen[g.rank()], ends[g.rank()]);
        steps.to_every_rank = to_every_rank;
        out[g.rank()] = run_rounds(g, n, steps, nullptr);
      });
      for (int r = 0; r < ranks; ++r) {
        CHECK(out[r].end == RoundsEnd::complete);
        CHECK(out[r].done == n);
        const int expected = to_every_rank || r == 0 ? 1 : 0;  // gathered to rank 0: the others take nothing
        CHECK(std::all_of(seen[r].begin(), seen[r].end(), [&](int c) { return c == expected; }));
        // 1, 2, 3, ... items: the rounds end at the triangular numbers, then at n.
        const std::vector<std::size_t> want{1, 3, 6, 10, 15, 21, 28, 36, 45, 50};
        CHECK(ends[r] == want);
      }
    }
}

TEST_CASE("rounds over ranks: a failure or a stop on one rank ends every rank after the same round") {
  const std::size_t n = 50;
  for (int ranks : {2, 3}) {
    // Failure: the last rank fails in the round that holds position 12 (positions 10-14); its message stays its own.
    std::vector<RoundsOutcome> out(ranks);
    run_on_thread_ranks(ranks, [&](const RankGroup& g) {
      std::vector<int> seen(n, 0);
      std::vector<std::size_t> ends;
      RoundSteps steps = counting_rounds(g, seen, ends);
      const auto compute = steps.compute;
      steps.compute = [&, compute](std::size_t begin, std::size_t end) {
        RoundShare share = compute(begin, end);
        if (g.rank() == g.size() - 1 && begin <= 12 && 12 < end) share.error = "item 12 failed";
        return share;
      };
      out[g.rank()] = run_rounds(g, n, steps, nullptr);
    });
    for (int r = 0; r < ranks; ++r) {
      CHECK(out[r].end == RoundsEnd::failed);
      CHECK(out[r].done == 10);
      CHECK(out[r].error == (r == ranks - 1 ? "item 12 failed" : ""));
    }
    // Stop: rank 1 alone is asked to stop during the round of positions 6-9; every rank ends after it.
    std::vector<std::atomic<bool>> stop(ranks);
    std::vector<std::vector<std::size_t>> ends(ranks);
    run_on_thread_ranks(ranks, [&](const RankGroup& g) {
      std::vector<int> seen(n, 0);
      RoundSteps steps = counting_rounds(g, seen, ends[g.rank()]);
      const auto compute = steps.compute;
      steps.compute = [&, compute](std::size_t begin, std::size_t end) {
        if (g.rank() == 1 && begin == 6) stop[1] = true;
        return compute(begin, end);
      };
      out[g.rank()] = run_rounds(g, n, steps, &stop[g.rank()]);
    });
    for (int r = 0; r < ranks; ++r) {
      CHECK(out[r].end == RoundsEnd::stopped);
      CHECK(ends[r].back() == 10);  // the round in which the stop came was taken
      CHECK(out[r].done == 10);
    }
  }
}

TEST_CASE("second-order cells shared over ranks: the serial estimates on every rank, the store fed by rank 0 alone") {
  const long n = 97;
  const std::vector<SecondOrderCell> alone = estimate_cells(n, 2, {}, "test", cell_of);
  for (int ranks : {1, 2, 3}) {
    MemoryCells store;
    std::vector<std::vector<SecondOrderCell>> got(ranks);
    run_on_thread_ranks(ranks, [&](const RankGroup& g) {
      const SecondOrderCheckpoint ck{g.is_root() ? &store : nullptr, 0, nullptr, &g};
      got[g.rank()] = estimate_cells(n, 1, ck, "test", cell_of);
    });
    for (int r = 0; r < ranks; ++r) CHECK(same_cells(got[r], alone));
    CHECK(store.cells.size() == static_cast<std::size_t>(n));
  }
}

TEST_CASE("a stop on one rank stops every rank after the same round; a resume on another number of ranks completes it") {
  const long n = 400;
  const std::vector<SecondOrderCell> alone = estimate_cells(n, 1, {}, "test", cell_of);
  MemoryCells store;
  std::atomic<bool> stop_rank_1{false};
  std::atomic<int> interrupted{0}, calls{0};
  run_on_thread_ranks(3, [&](const RankGroup& g) {
    std::atomic<bool> never{false};
    const SecondOrderCheckpoint ck{g.is_root() ? &store : nullptr, 0, g.rank() == 1 ? &stop_rank_1 : &never, &g};
    try {
      estimate_cells(n, 1, ck, "test", [&](long id) {
        if (++calls == 60) stop_rank_1 = true;  // a signal reaching one rank in the middle of a round
        return cell_of(id);
      });
    } catch (const Interrupted&) {
      ++interrupted;
    }
  });
  CHECK(interrupted == 3);
  const std::size_t kept = store.cells.size();
  CHECK(kept > 0);
  CHECK(kept < static_cast<std::size_t>(n));
  for (const auto& [id, cell] : store.cells) CHECK(same_cells({cell}, {alone[static_cast<std::size_t>(id)]}));
  std::atomic<int> estimated{0};
  std::vector<std::vector<SecondOrderCell>> got(2);
  run_on_thread_ranks(2, [&](const RankGroup& g) {
    const SecondOrderCheckpoint ck{g.is_root() ? &store : nullptr, 0, nullptr, &g};
    got[g.rank()] = estimate_cells(n, 1, ck, "test", [&](long id) {
      ++estimated;
      return cell_of(id);
    });
  });
  CHECK(same_cells(got[0], alone));
  CHECK(same_cells(got[1], alone));
  CHECK(estimated == static_cast<int>(n - static_cast<long>(kept)));
}

TEST_CASE("the rho_surf table and the second-order albedo curve built by shared ranks equal those of one process") {
  SurfaceParams p;
  p.ior = {1.5, 0.0};
  p.alpha_v = 0.3;
  const EmbrechtsModel m(p, std::make_shared<AnisotropicGaussianSlopes>(0.3, 0.5, deg_to_rad(20.0)));
  const RhoSurfTable alone(m, 1e-5, 2);
  const SecondOrderAlbedoCurve curve_alone(m, 7, 5, 2000, 2);
  std::vector<std::optional<RhoSurfTable>> tables(3);
  std::vector<std::optional<SecondOrderAlbedoCurve>> curves(3);
  run_on_thread_ranks(3, [&](const RankGroup& g) {
    tables[g.rank()].emplace(m, 1e-5, 1, &g);
    curves[g.rank()].emplace(m, 7, 5, 2000, 1, &g);
  });
  for (int r = 0; r < 3; ++r) {
    bool same = true;
    for (double theta = 0.0; theta <= 0.5 * kPi; theta += 0.05)
      for (double phi = 0.0; phi < 2 * kPi; phi += 0.3) {
        same = same && same_bits((*tables[r])(theta, phi), alone(theta, phi));
        same = same && same_bits((*curves[r])(theta, phi), curve_alone(theta, phi));
      }
    CHECK(same);
  }
}

TEST_CASE("the 3D grid's rows shared by ranks equal the grid of one process") {
  SurfaceParams p;
  p.ior = {1.5, 0.0};
  p.s = 0.6;
  p.alpha_v = 0.2;
  const EmbrechtsModel m(p, std::make_shared<GaussianSlopes>(0.6));
  const RhoSurfTable rho(m, 1e-6, 2);
  const AngularAxes axes = uniform_isotropic_axes(5.0, 10.0);
  const BrdfGrid alone = compute_brdf_grid(m, rho, axes, 2);
  const std::size_t n = axes.cells();
  std::vector<std::vector<double>> got(3);
  run_on_thread_ranks(3, [&](const RankGroup& g) {
    const BrdfGrid mine = compute_brdf_grid(m, rho, axes, 1, {}, &g);
    got[g.rank()].assign(mine.rough.data(), mine.rough.data() + n);
  });
  for (int r = 0; r < 3; ++r) CHECK(std::memcmp(got[r].data(), alone.rough.data(), n * sizeof(double)) == 0);
}
