// The Smith random walk against independent truths, for every slope distribution (Gaussian, anisotropic Gaussian,
// GGX and another Student-t, mixtures, tabulated):
//  (a) white furnace: with rho = 1 the directional albedo summed over all orders is 1 (0..89 deg; here within its
//      standard error of <= 1.2e-3, docs/second-order-validation.md shows it within 1e-3 with more paths);
//  (b) order 1 equals the closed-form microfacet BRDF rho_s D G2 / (4 cos1 cos2), G2 = 1/(1 + Lambda1 + Lambda2),
//      written here from the model layer (Fresnel, the distribution's D and Lambda);
//  (c) order 2 is reciprocal;
//  (c') anisotropic Gaussian slopes with s_x = s_y give the isotropic walk's estimates (to rounding);
// and, for the Gaussian:
//  (d) the albedo of order 1 (sampled reflections + escape probability) equals the hemispherical integral of
//      the closed-form order 1 (quadrature) -- a check of the visible-slope sampler inside the walk;
//  (d') the albedo of order 2 equals the hemispherical integral of the order-2 next-event estimate;
//  (e) estimates are bit-identical whatever the thread count or the order of the cells;
//  (f) the adaptive driver reaches its target and equals the fixed-count estimate of the same paths.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "model/anisotropic_gaussian_slopes.h"
#include "model/fresnel.h"
#include "model/gaussian_slopes.h"
#include "model/geometry.h"
#include "model/mixture_slopes.h"
#include "model/shadowing.h"
#include "model/student_t_slopes.h"
#include "model/tabulated_slopes.h"
#include "scatter/random_walk.h"
#include "test_support.h"
#include "gauss_legendre_reference.h"

using namespace rb;

namespace {

// rho_s D G2 / (4 cos1 cos2), from the model layer only.
double first_order_closed_form(const WalkSurface& surface, Vec3 w_i, Vec3 w_o) {
  const Vec3 h = w_i + w_o;
  const double cos_delta = 0.5 * length(h);
  const double rho = surface.perfect_reflector ? 1.0 : fresnel(cos_delta, surface.ior);
  const double d = surface.slopes->normal_pdf_from_half(h);
  const Masking m1 = surface.slopes->masking(w_i), m2 = surface.slopes->masking(w_o);
  return rho * d * shadowing_over_cos_pair(m1, m2, 0.0, ShadowingCombination::smith_height_correlated) / 4.0;
}

using rbtest::gauss_legendre;

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

namespace {

using DistPtr = std::shared_ptr<const SlopeDistribution>;

struct Named {
  std::string label;
  DistPtr d;
  bool smooth = false;  // order 2 rare-path dominated for some pairs (see the reciprocity test)
};

std::shared_ptr<const TabulatedSlopes> make_tabulated() {
  // A measured-like profile: 21 samples up to 3, ending at 0.
  std::vector<double> r, w;
  for (int j = 0; j <= 20; ++j) {
    const double x = 0.15 * j;
    r.push_back(x);
    w.push_back(j == 20 ? 0.0 : std::exp(-1.2 * x * x) * (1.0 + 0.3 * x * x));
  }
  return std::make_shared<TabulatedSlopes>(r, w);
}

std::vector<Named> walk_distributions() {
  return {
      {"gaussian s=0.5", std::make_shared<GaussianSlopes>(0.5)},
      {"gaussian s=1", std::make_shared<GaussianSlopes>(1.0)},
      {"gaussian s=3", std::make_shared<GaussianSlopes>(3.0), true},
      {"anisotropic 0.7/1.5 @30deg", std::make_shared<AnisotropicGaussianSlopes>(0.7, 1.5, deg_to_rad(30.0))},
      {"anisotropic 3/0.6 @0deg", std::make_shared<AnisotropicGaussianSlopes>(3.0, 0.6, 0.0), true},
      {"GGX s=1", std::make_shared<StudentTSlopes>(1.0, 2.0)},
      {"GGX s=2.5", std::make_shared<StudentTSlopes>(2.5, 2.0), true},
      {"student_t shape 3", std::make_shared<StudentTSlopes>(1.2, 3.0)},
      {"mixture gaussian+GGX", std::make_shared<MixtureSlopes>(
                                   std::vector<double>{0.6, 0.4},
                                   std::vector<DistPtr>{std::make_shared<GaussianSlopes>(2.0),
                                                        std::make_shared<StudentTSlopes>(0.7, 2.0)})},
      {"mixture anisotropic+tabulated", std::make_shared<MixtureSlopes>(
                                            std::vector<double>{1.0, 1.0},
                                            std::vector<DistPtr>{std::make_shared<AnisotropicGaussianSlopes>(1.0, 2.5, 0.4),
                                                                 make_tabulated()})},
      {"tabulated", make_tabulated()},
  };
}

WalkSurface surface_of(const DistPtr& d, bool perfect = false, RefractiveIndex ior = {1.5, 0.0}) {
  WalkSurface w;
  w.slopes = d;
  w.perfect_reflector = perfect;
  w.ior = ior;
  return w;
}

}  // namespace

TEST_CASE("white furnace: the albedo summed over all orders is 1 for every incidence and distribution") {
  const long paths = rbtest::sanitizer_build() ? 20000 : 200000;
  std::uint64_t stream = 100;
  for (const Named& n : walk_distributions()) {
    const WalkSurface surface = surface_of(n.d, true);
    for (double theta_deg : {0.0, 30.0, 60.0, 80.0, 89.0}) {
      const Vec3 w_i = direction_from_angles(deg_to_rad(theta_deg), 0.3);
      const Vec3 w_o = direction_from_angles(deg_to_rad(40.0), 2.0);
      const OrderEstimate e = estimate_orders(surface, w_i, w_o, 100, CounterRng(2024, stream++), paths);
      CAPTURE(n.label);
      CAPTURE(theta_deg);
      CAPTURE(e.albedo_total);
      CAPTURE(e.albedo_total_std_error);
      // 55 checks: 3.5 sigma keeps the chance of a false alarm below 3 %.
      CHECK(std::fabs(e.albedo_total - 1.0) <= 3.5 * e.albedo_total_std_error + 1e-12);
      if (!rbtest::sanitizer_build()) CHECK(e.albedo_total_std_error < 1.2e-3);  // power: a 0.5 % energy error would show
      CHECK(e.albedo.back() < 1e-6);  // the truncation at order 100 loses nothing measurable
    }
  }
}

TEST_CASE("order 1 equals the closed-form microfacet BRDF with height-correlated Smith G2, every distribution") {
  std::vector<RefractiveIndex> materials = {{1.5, 0.0}, {0.2, 3.0}};
  std::uint64_t cell = 0;  // every check its own stream: independent checks
  for (const Named& n : walk_distributions()) {
    for (const RefractiveIndex& ior : materials) {
      const WalkSurface surface = surface_of(n.d, false, ior);
      for (double t1 : {0.0, 60.0, 80.0}) {
        for (double t2 : {10.0, 45.0, 88.0}) {
          for (double phi_deg : {0.0, 110.0, 180.0}) {
            const DirectionPair d = directions_from_model_angles(deg_to_rad(t1), deg_to_rad(t2), deg_to_rad(phi_deg));
            const double expected = first_order_closed_form(surface, d.w_i, d.w_o);
            // (Below ~1e-150 the squares of the per-path values underflow, and with them the standard error.)
            if (expected < 1e-150) continue;
            const OrderEstimate e = estimate_orders(surface, d.w_i, d.w_o, 1, CounterRng(7, cell++), 20000, WalkOptions{false});
            CAPTURE(n.label);
            CAPTURE(t1);
            CAPTURE(t2);
            CAPTURE(phi_deg);
            CAPTURE(expected);
            CAPTURE(e.mean[0]);
            CAPTURE(e.std_error[0]);
            // About 1200 checks: 4 sigma (a false alarm in 1 of 20 runs); the relative 1e-9 covers the sums of
            // 20000 equal values (Lambda(w_o) = 0: no variance) and their rounding.
            CHECK(std::fabs(e.mean[0] - expected) <= 4.0 * e.std_error[0] + 1e-9 * expected);
            CHECK(e.std_error[0] <= 0.03 * expected + 1e-300);  // power
          }
        }
      }
    }
  }
}

TEST_CASE("order 2 is reciprocal within its standard errors, every distribution") {
  struct Pair {
    double t1, t2, phi;
  };
  // For smooth surfaces the next-event estimator of one of the two directions can be dominated by rare paths (a
  // steep first facet), so there only pairs where order 2 matters are tested.
  const std::vector<Pair> rough_pairs = {{30, 60, 0}, {10, 75, 90}, {60, 45, 180}, {80, 20, 120}, {50, 85, 30}};
  const std::vector<Pair> smooth_pairs = {{30, 60, 0}, {60, 80, 0}, {75, 60, 20}};
  int cell = 0;
  for (const Named& n : walk_distributions()) {
    const long paths = n.smooth ? 300000 : 150000;
    const WalkSurface surface = surface_of(n.d);
    for (const Pair& p : n.smooth ? smooth_pairs : rough_pairs) {
      const DirectionPair d = directions_from_model_angles(deg_to_rad(p.t1), deg_to_rad(p.t2), deg_to_rad(p.phi));
      const OrderEstimate forward = estimate_orders(surface, d.w_i, d.w_o, 2, CounterRng(99, cell), paths, WalkOptions{false});
      const OrderEstimate backward =
          estimate_orders(surface, d.w_o, d.w_i, 2, CounterRng(99, cell + 5000), paths, WalkOptions{false});
      ++cell;
      const double se = std::hypot(forward.std_error[1], backward.std_error[1]);
      CAPTURE(n.label);
      CAPTURE(p.t1);
      CAPTURE(p.t2);
      CAPTURE(p.phi);
      CAPTURE(forward.mean[1]);
      CAPTURE(backward.mean[1]);
      CAPTURE(se);
      CHECK(forward.mean[1] > 0.0);
      CHECK(std::fabs(forward.mean[1] - backward.mean[1]) <= 3.5 * se);  // 51 checks
      CHECK(se <= 0.05 * forward.mean[1]);  // power: a 15% asymmetry would show
    }
  }
}

TEST_CASE("anisotropic Gaussian slopes with s_x = s_y give the isotropic walk's estimates") {
  for (double s : {0.5, 2.0})
    for (double orientation_deg : {0.0, 37.0}) {
      const WalkSurface iso = surface_of(std::make_shared<GaussianSlopes>(s));
      const WalkSurface aniso = surface_of(std::make_shared<AnisotropicGaussianSlopes>(s, s, deg_to_rad(orientation_deg)));
      int cell = 0;
      for (double t1 : {0.0, 45.0, 85.0})
        for (double phi_deg : {0.0, 130.0}) {
          const DirectionPair d = directions_from_model_angles(deg_to_rad(t1), deg_to_rad(60.0), deg_to_rad(phi_deg));
          const CounterRng stream(17, static_cast<std::uint64_t>(cell++));
          const OrderEstimate a = estimate_orders(iso, d.w_i, d.w_o, 4, stream, 20000);
          const OrderEstimate b = estimate_orders(aniso, d.w_i, d.w_o, 4, stream, 20000);
          CAPTURE(s);
          CAPTURE(orientation_deg);
          CAPTURE(t1);
          CAPTURE(phi_deg);
          for (int k = 0; k < 4; ++k) {
            CHECK(b.mean[k] == doctest::Approx(a.mean[k]).epsilon(1e-11));
            CHECK(b.albedo[k] == doctest::Approx(a.albedo[k]).epsilon(1e-11));
          }
        }
    }
}

TEST_CASE("albedo of order 1 equals the hemispherical integral of the closed-form order 1") {
  std::vector<double> gx, gw;
  gauss_legendre(96, gx, gw);
  for (double s : {0.5, 1.0, 3.0}) {
    WalkSurface surface;
    surface.slopes = std::make_shared<GaussianSlopes>(s);
    surface.ior = {1.5, 0.0};
    for (double t1 : {0.0, 50.0, 80.0}) {
      const Vec3 w_i = direction_from_angles(deg_to_rad(t1), kPi);
      // int q1 cos2 dOmega2: Gauss-Legendre in cos2 (96) x azimuth (192, two panels of 96).
      double integral = 0;
      for (int i = 0; i < 96; ++i) {
        const double mu = 0.5 * (1 + gx[i]);
        for (int panel = 0; panel < 2; ++panel) {
          for (int j = 0; j < 96; ++j) {
            const double phi = kPi * (panel + 0.5 * (1 + gx[j]));
            const Vec3 w_o = direction_from_angles(std::acos(mu), phi);
            integral += 0.5 * gw[i] * 0.5 * kPi * gw[j] * first_order_closed_form(surface, w_i, w_o) * mu;
          }
        }
      }
      const OrderEstimate e = estimate_orders(surface, w_i, {0, 0, 1}, 1, CounterRng(5, static_cast<std::uint64_t>(10 * t1 + s)), 100000);
      CAPTURE(s);
      CAPTURE(t1);
      CAPTURE(integral);
      CAPTURE(e.albedo[0]);
      CAPTURE(e.albedo_std_error[0]);
      CHECK(std::fabs(e.albedo[0] - integral) <= 3.0 * e.albedo_std_error[0] + 2e-4 * integral);
    }
  }
}

TEST_CASE("albedo of order 2 equals the hemispherical integral of the next-event estimate of order 2") {
  // The albedo of order 2 samples the second reflection (visible slopes from the reversed, possibly down-going
  // ray) and takes its escape probability; q_2 evaluates the second reflection towards w_o (phase function with
  // the projected area of the reversed ray). Their agreement, pi E[q_2(w_i, w_o)] over cosine-distributed w_o,
  // checks the phase function of the second vertex against its sampler.
  for (double s : {0.5, 1.0}) {
    WalkSurface surface;
    surface.slopes = std::make_shared<GaussianSlopes>(s);
    surface.perfect_reflector = true;
    for (double t1 : {30.0, 70.0}) {
      const Vec3 w_i = direction_from_angles(deg_to_rad(t1), 0.0);
      const int n_dirs = 1000;
      const long paths_per_dir = 400;
      const CounterRng dirs(11, static_cast<std::uint64_t>(t1 + 100 * s));
      double sum = 0, sum2 = 0;
      for (int j = 0; j < n_dirs; ++j) {
        PathRng r = dirs.path(j);
        const double u1 = r.uniform(), u2 = r.uniform();
        const double sin_t = std::sqrt(u1);  // cosine-weighted hemisphere
        const Vec3 w_o{sin_t * std::cos(2 * kPi * u2), sin_t * std::sin(2 * kPi * u2), std::sqrt(1 - u1)};
        const OrderEstimate e =
            estimate_orders(surface, w_i, w_o, 2, CounterRng(12, 1000 * j + static_cast<std::uint64_t>(t1 + 100 * s)),
                            paths_per_dir, WalkOptions{false});
        sum += kPi * e.mean[1];
        sum2 += kPi * e.mean[1] * kPi * e.mean[1];
      }
      const double integral = sum / n_dirs;
      const double integral_se = std::sqrt(std::max(0.0, sum2 / n_dirs - integral * integral) / (n_dirs - 1));
      const OrderEstimate a = estimate_orders(surface, w_i, {0, 0, 1}, 2, CounterRng(13, static_cast<std::uint64_t>(t1)), 100000);
      const double se = std::hypot(integral_se, a.albedo_std_error[1]);
      CAPTURE(s);
      CAPTURE(t1);
      CAPTURE(integral);
      CAPTURE(a.albedo[1]);
      CAPTURE(se);
      CHECK(std::fabs(a.albedo[1] - integral) <= 3.0 * se);
      CHECK(se <= 0.03 * a.albedo[1]);  // power: a 10% error would show
    }
  }
}

TEST_CASE("estimates are bit-identical for any thread count and cell order") {
  WalkSurface surface;
  surface.slopes = std::make_shared<GaussianSlopes>(0.8);
  surface.ior = {1.5, 0.0};
  const int n_cells = 8;
  auto cell_estimate = [&](int cell) {
    const DirectionPair d = directions_from_model_angles(deg_to_rad(10.0 * cell), deg_to_rad(70.0), deg_to_rad(20.0 * cell));
    return estimate_orders(surface, d.w_i, d.w_o, 4, CounterRng(31337, cell), 3000);
  };
  std::vector<OrderEstimate> serial(n_cells), reversed(n_cells), threaded(n_cells), threaded4(n_cells);
  for (int c = 0; c < n_cells; ++c) serial[c] = cell_estimate(c);
  for (int c = n_cells - 1; c >= 0; --c) reversed[c] = cell_estimate(c);
  auto run_threads = [&](int n_threads, std::vector<OrderEstimate>& out) {
    std::vector<std::thread> pool;
    for (int t = 0; t < n_threads; ++t)
      pool.emplace_back([&, t] {
        for (int c = t; c < n_cells; c += n_threads) out[c] = cell_estimate(c);
      });
    for (auto& th : pool) th.join();
  };
  run_threads(2, threaded);
  run_threads(4, threaded4);
  for (int c = 0; c < n_cells; ++c) {
    for (const auto* other : {&reversed[c], &threaded[c], &threaded4[c]}) {
      CHECK(same_bits(serial[c].mean, other->mean));
      CHECK(same_bits(serial[c].std_error, other->std_error));
      CHECK(same_bits(serial[c].albedo, other->albedo));
      CHECK(other->paths == serial[c].paths);
    }
  }
  // One cell spread over threads in fixed chunks, merged in chunk order: identical for 1, 2 and 3 threads.
  {
    const DirectionPair d = directions_from_model_angles(deg_to_rad(40.0), deg_to_rad(70.0), deg_to_rad(30.0));
    const RandomWalk walk(surface, d.w_i, d.w_o, 3);
    const CounterRng stream(31337, 99);
    const int n_chunks = 6;
    const long chunk = 2000;
    auto chunked = [&](int n_threads) {
      std::vector<OrderTally> parts(n_chunks, OrderTally(3, true));
      std::vector<std::thread> pool;
      for (int t = 0; t < n_threads; ++t)
        pool.emplace_back([&, t] {
          for (int c = t; c < n_chunks; c += n_threads) walk.run(stream, c * chunk, chunk, parts[c]);
        });
      for (auto& th : pool) th.join();
      OrderTally total(3, true);
      for (const OrderTally& p : parts) total.merge(p);
      return total.estimate();
    };
    const OrderEstimate one = chunked(1), two = chunked(2), three = chunked(3);
    CHECK(same_bits(one.mean, two.mean));
    CHECK(same_bits(one.mean, three.mean));
    CHECK(same_bits(one.albedo_std_error, three.albedo_std_error));
    CHECK(one.paths == n_chunks * chunk);
  }
  // Different cells (streams) do differ.
  CHECK_FALSE(same_bits(serial[1].mean, serial[2].mean));
}

TEST_CASE("adaptive driver reaches its target and equals the fixed-count estimate of the same paths") {
  WalkSurface surface;
  surface.slopes = std::make_shared<GaussianSlopes>(1.0);
  surface.ior = {1.5, 0.0};
  const DirectionPair d = directions_from_model_angles(deg_to_rad(60.0), deg_to_rad(80.0), deg_to_rad(10.0));
  const CounterRng stream(4242, 17);
  RandomWalk walk(surface, d.w_i, d.w_o, 1);
  AdaptiveTarget target;
  target.order = 2;
  target.relative = 0.01;
  target.reference = walk.first_order_closed_form();
  target.max_paths = 1 << 22;
  const AdaptiveEstimate a = estimate_order_adaptive(surface, d.w_i, d.w_o, stream, target);
  CHECK(a.converged);
  CHECK(a.std_error <= 0.01 * target.reference);
  CHECK(a.paths >= target.min_paths);
  const OrderEstimate fixed = estimate_orders(surface, d.w_i, d.w_o, 2, stream, a.paths, WalkOptions{false});
  CHECK(same_bits(fixed.mean, a.orders.mean));
  CHECK(std::memcmp(&fixed.std_error[1], &a.std_error, sizeof(double)) == 0);

  // A budget too small: stops at the budget, not converged.
  target.relative = 1e-6;
  target.max_paths = 5000;
  const AdaptiveEstimate b = estimate_order_adaptive(surface, d.w_i, d.w_o, stream, target);
  CHECK_FALSE(b.converged);
  CHECK(b.paths == 5000);
}
