// Reciprocity q(w_i, w_o) = q(w_o, w_i) of every term of eq. (1), to 1e-12 relative, over random directions.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "integrate/rho_surf.h"
#include "model/embrechts.h"
#include "test_support.h"

using namespace rb;

TEST_CASE("Rough term and volume term are reciprocal over random directions and surfaces") {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto combination : {ShadowingCombination::embrechts_eq4, ShadowingCombination::smith_uncorrelated,
                           ShadowingCombination::smith_height_correlated}) {
    for (int surface = 0; surface < 20; ++surface) {
      SurfaceParams p;
      p.ior = {1.0 + 2.0 * u(rng), surface % 4 == 0 ? 5.0 * u(rng) : 0.0};
      p.s = std::exp(std::log(0.05) + u(rng) * std::log(100.0 / 0.05));
      p.alpha_v = u(rng);
      p.shadowing = combination;
      const EmbrechtsModel m(p);
      for (int k = 0; k < 5000; ++k) {
        const Vec3 a = rbtest::random_upper_direction(rng), b = rbtest::random_upper_direction(rng);
        const double ab = m.rough(a, b), ba = m.rough(b, a);
        const bool ok = std::abs(ab - ba) <= 1e-12 * std::max(ab, ba);
        if (!ok) {
          CHECK(ab == doctest::Approx(ba).epsilon(1e-12));
          break;
        }
      }
      const Vec3 a = rbtest::random_upper_direction(rng), b = rbtest::random_upper_direction(rng);
      CHECK(m.volume(a, b, 0.2, 0.7) == doctest::Approx(m.volume(b, a, 0.7, 0.2)).epsilon(1e-15));
    }
  }
}

TEST_CASE("The volume term with the rough-diffuse lobe (and a share of single scattering, any asymmetry) is reciprocal") {
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int surface = 0; surface < 20; ++surface) {
    SurfaceParams p;
    p.ior = {1.0 + 2.0 * u(rng), 0.0};
    p.s = 0.1 + 5.0 * u(rng);
    p.alpha_v = u(rng);
    p.volume = {VolumeLobeType::rough_diffuse, u(rng), surface % 2 == 0 ? u(rng) : 0.0,
                surface % 4 == 0 ? 0.95 * (2.0 * u(rng) - 1.0) : 0.0};
    const EmbrechtsModel m(p);
    for (int k = 0; k < 2000; ++k) {
      const Vec3 a = rbtest::random_upper_direction(rng), b = rbtest::random_upper_direction(rng);
      const double ra = u(rng), rb = u(rng);
      const double ab = m.volume(a, b, ra, rb), ba = m.volume(b, a, rb, ra);
      if (!(std::abs(ab - ba) <= 1e-15 * std::max(ab, ba))) {
        CHECK(ab == doctest::Approx(ba).epsilon(1e-15));
        break;
      }
    }
  }
}
