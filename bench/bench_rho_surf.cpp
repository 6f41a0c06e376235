// Micro-benchmarks of the rough directional albedo (integrate/rho_surf.h): the 2D rho_surf table of an anisotropic
// Gaussian (what the 4D grid job and anisotropic r-tables build first) and single integrals at a few incidences.
// Run with OMP_NUM_THREADS=1 for CPU-time comparisons. The counter ns_per_node (shown with a unit "s" by Google
// Benchmark's rate formatting) is nanoseconds per slope-space node of the radial rules.
#include <benchmark/benchmark.h>

#include <memory>

#include "integrate/rho_surf.h"
#include "model/anisotropic_gaussian_slopes.h"
#include "model/geometry.h"

using namespace rb;

namespace {

EmbrechtsModel anisotropic_model(ShadowingCombination c = ShadowingCombination::embrechts_eq4) {
  SurfaceParams p;
  p.ior = {1.5, 0.0};
  p.shadowing = c;
  return EmbrechtsModel(p, std::make_shared<AnisotropicGaussianSlopes>(0.7, 2.0, deg_to_rad(20.0)));
}

EmbrechtsModel isotropic_model(double s) {
  SurfaceParams p;
  p.ior = {1.5, 0.0};
  p.s = s;
  return EmbrechtsModel(p);
}

}  // namespace

static void BM_RhoSurfTableAnisotropic(benchmark::State& state) {
  const EmbrechtsModel model = anisotropic_model();
  int evaluations = 0;
  for (auto _ : state) {
    RhoSurfTable table(model, 1e-6);
    evaluations = table.evaluations();
    benchmark::DoNotOptimize(table.azimuth_count());
  }
  state.counters["integrals"] = evaluations;
}
BENCHMARK(BM_RhoSurfTableAnisotropic)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

static void BM_RhoSurfTableIsotropic(benchmark::State& state) {
  const EmbrechtsModel model = isotropic_model(1.0);
  for (auto _ : state) {
    RhoSurfTable table(model, 1e-6);
    benchmark::DoNotOptimize(table.panel_count());
  }
}
BENCHMARK(BM_RhoSurfTableIsotropic)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// One integral per iteration at incidence theta (deg) = range(0), azimuth phi1 (anisotropic models; isotropic
// ones take the plane xz), with the node counters.
static void run_albedo(benchmark::State& state, const EmbrechtsModel& model, double tolerance, bool force_general) {
  RoughAlbedoOptions opt;
  opt.tolerance = tolerance;
  opt.force_general = force_general;
  const double theta = deg_to_rad(static_cast<double>(state.range(0)));
  std::size_t nodes = 0;
  opt.node_count = &nodes;
  for (auto _ : state) benchmark::DoNotOptimize(rough_albedo(model, theta, 0.3, opt));
  state.counters["nodes"] = static_cast<double>(nodes) / state.iterations();
  state.counters["ns_per_node"] =
      benchmark::Counter(static_cast<double>(nodes) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Tolerance 3e-7: the 2D table's quadrature tolerance.
static void BM_RoughAlbedoAnisotropic(benchmark::State& state) { run_albedo(state, anisotropic_model(), 3e-7, false); }
// The same with the general per-node integrand (RoughAlbedoOptions::force_general): the reference path.
static void BM_RoughAlbedoAnisotropicGeneral(benchmark::State& state) {
  run_albedo(state, anisotropic_model(), 3e-7, true);
}
BENCHMARK(BM_RoughAlbedoAnisotropicGeneral)->Arg(45)->Arg(85)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

BENCHMARK(BM_RoughAlbedoAnisotropic)->Arg(0)->Arg(45)->Arg(85)->Arg(89)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

static void BM_RoughAlbedoIsotropic(benchmark::State& state) { run_albedo(state, isotropic_model(1.0), 1e-7, false); }
BENCHMARK(BM_RoughAlbedoIsotropic)->Arg(0)->Arg(45)->Arg(85)->Arg(89)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

BENCHMARK_MAIN();
