// Thread speed-up of the dense isotropic grid (issue 2, item 10): 1 and 2 threads measured in alternation, so
// that slow drifts of this virtual machine's clock (other tenants, boost) fall on both alike; each figure is the
// median of `rounds` rounds of `per_round` grids. Prints one JSON object for bench/run_bench.py.
//   bench_grid_scaling [rounds=7] [per_round=9]
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "grids/brdf_grid.h"
#include "integrate/rho_surf.h"
#include "io/scene.h"

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 7;
  const int per_round = argc > 2 ? std::atoi(argv[2]) : 9;
  const rb::Scene scene = rb::default_scene();
  const rb::EmbrechtsModel model(scene.surface);
  const rb::RhoSurfTable table(model, 1e-6);
  const rb::AngularAxes axes = rb::uniform_isotropic_axes(0.5, 1.0);
  std::vector<double> t1, t2, ratio;
  for (int r = 0; r < rounds; ++r) {
    double best[3] = {0, 0, 0};
    for (int threads = 1; threads <= 2; ++threads) {
      std::vector<double> ts;
      for (int k = 0; k < per_round; ++k) {
        const double t0 = omp_get_wtime();
        rb::BrdfGrid g = rb::compute_brdf_grid(model, table, axes, threads);
        ts.push_back(omp_get_wtime() - t0);
        if (g.rough.size() != axes.cells()) return 1;
      }
      best[threads] = median(ts);
    }
    t1.push_back(best[1]);
    t2.push_back(best[2]);
    ratio.push_back(best[1] / best[2]);
  }
  const double cells = static_cast<double>(axes.cells());
  std::printf("{\"cells\": %.0f, \"seconds_1\": [", cells);
  for (size_t i = 0; i < t1.size(); ++i) std::printf("%s%.6f", i ? ", " : "", t1[i]);
  std::printf("], \"seconds_2\": [");
  for (size_t i = 0; i < t2.size(); ++i) std::printf("%s%.6f", i ? ", " : "", t2[i]);
  std::printf("], \"speedup\": [");
  for (size_t i = 0; i < ratio.size(); ++i) std::printf("%s%.4f", i ? ", " : "", ratio[i]);
  std::printf("]}\n");
  return 0;
}
