// The single-scattering volume lobe (model/volume_single_scattering.h) and its share in the volume lobe
// (model/volume_lobe.h) against independent truth: the Lommel-Seeliger law written from its definition,
// reciprocity and positivity, the directional albedo by brute-force quadrature over the hemisphere against the
// closed form and its limits (1 at grazing, 1 - ln 2 at normal incidence), the bound <= 1, the mixture's limits
// (share 0 is the base lobe bit for bit, share 1 the single-scattering lobe), finite values where both directions
// are grazing, and the range check of the share. With a Henyey-Greenstein phase function (asymmetry g): the lobe
// written from its definition, reciprocal, its albedo against brute force and <= 1 on a grid of incidences and g,
// g = 0 the isotropic lobe bit for bit, and the range check of g.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "model/embrechts.h"
#include "model/geometry.h"
#include "model/phase_henyey_greenstein.h"
#include "model/volume_lobe.h"
#include "model/volume_rough_diffuse.h"
#include "model/volume_single_scattering.h"
#include "test_support.h"

using namespace rb;

namespace {

// (1/pi) int f(w_o) cos(theta_o) dw_o by the midpoint rule in (cos theta_o, phi_o).
template <class F>
double brute_albedo(const F& lobe, int n) {
  double sum = 0.0;
  for (int a = 0; a < n; ++a) {
    const double mu = (a + 0.5) / n, st = std::sqrt(1.0 - mu * mu);
    for (int b = 0; b < 2 * n; ++b) {
      const double phi = (b + 0.5) * kPi / n;
      sum += lobe(Vec3{st * std::cos(phi), st * std::sin(phi), mu}) * mu;
    }
  }
  return sum * (1.0 / n) * (kPi / n) / kPi;
}

// The same by the midpoint rule in (theta_o, phi_o), which resolves the peaks of a strongly asymmetric phase
// function at the zenith (backward, normal incidence) and at the horizon (forward, grazing) alike.
template <class F>
double brute_albedo_theta(const F& lobe, int n) {
  double sum = 0.0;
  for (int a = 0; a < n; ++a) {
    const double th = (a + 0.5) * 0.5 * kPi / n, mu = std::cos(th), st = std::sin(th);
    for (int b = 0; b < 2 * n; ++b) {
      const double phi = (b + 0.5) * kPi / n;
      sum += lobe(Vec3{st * std::cos(phi), st * std::sin(phi), mu}) * mu * st;
    }
  }
  return sum * (0.5 * kPi / n) * (kPi / n) / kPi;
}

}  // namespace

TEST_CASE("single-scattering lobe: the Lommel-Seeliger law, reciprocal and > 0") {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 20000; ++k) {
    const Vec3 a = rbtest::random_upper_direction(rng), b = rbtest::random_upper_direction(rng);
    const double ab = single_scattering_lobe(a, b), ba = single_scattering_lobe(b, a);
    // pi f / albedo of a half-space of isotropic single scatterers: 1 / (2 (cos1 + cos2)).
    const double expected = 1.0 / (2.0 * (a.z + b.z));
    if (ab != ba || !(ab > 0.0) || !(std::abs(ab - expected) <= 1e-15 * expected)) {
      CHECK(ab == ba);
      CHECK(ab > 0.0);
      CHECK(ab == doctest::Approx(expected).epsilon(1e-15));
      break;
    }
  }
  // It depends on the two polar angles only: no azimuthal structure (the opposition effect is not in it).
  const Vec3 w = direction_from_angles(deg_to_rad(60.0), 0.0);
  CHECK(single_scattering_lobe(w, w) == single_scattering_lobe(w, direction_from_angles(deg_to_rad(60.0), kPi)));
}

TEST_CASE("single-scattering albedo: closed form against brute force, its limits, and <= 1") {
  for (double theta_deg : {0.0, 20.0, 45.0, 70.0, 85.0, 89.0}) {
    const Vec3 w_i = direction_from_angles(deg_to_rad(theta_deg), 0.0);
    const double brute = brute_albedo([&](Vec3 w_o) { return single_scattering_lobe(w_i, w_o); }, 1000);
    INFO("theta = " << theta_deg);
    CHECK(single_scattering_albedo(std::cos(deg_to_rad(theta_deg))) == doctest::Approx(brute).epsilon(2e-4));
  }
  CHECK(single_scattering_albedo(1.0) == doctest::Approx(1.0 - std::log(2.0)).epsilon(1e-15));
  CHECK(single_scattering_albedo(0.0) == 1.0);
  CHECK(single_scattering_albedo(1e-300) == doctest::Approx(1.0).epsilon(1e-15));
  double last = 1.0;
  for (int k = 0; k <= 9000; ++k) {  // from grazing to normal incidence: decreasing, within (0, 1]
    const double e = single_scattering_albedo(std::cos(deg_to_rad(90.0 - 0.01 * k)));
    if (!(e <= last + 1e-15 && e > 0.0)) {
      CHECK(e <= last + 1e-15);
      CHECK(e > 0.0);
      break;
    }
    last = e;
  }
}

TEST_CASE("the share of single scattering: 0 is the base lobe exactly, 1 the single-scattering lobe") {
  std::mt19937_64 rng(5);
  const VolumeLobe rough{VolumeLobeType::rough_diffuse, 0.4, 0.0}, lambert{};
  const VolumeLobe all_single{VolumeLobeType::lambertian, 0.0, 1.0};
  const VolumeLobe mixed{VolumeLobeType::rough_diffuse, 0.4, 0.3};
  CHECK(lambert.is_lambertian());
  CHECK_FALSE(all_single.is_lambertian());
  for (int k = 0; k < 2000; ++k) {
    const Vec3 a = rbtest::random_upper_direction(rng), b = rbtest::random_upper_direction(rng);
    CHECK(rough.factor(a, b) == rough_diffuse_lobe(a, b, 0.4));
    CHECK(lambert.factor(a, b) == 1.0);
    CHECK(all_single.factor(a, b) == doctest::Approx(single_scattering_lobe(a, b)).epsilon(1e-15));
    CHECK(mixed.factor(a, b) ==
          doctest::Approx(0.7 * rough_diffuse_lobe(a, b, 0.4) + 0.3 / (2.0 * (a.z + b.z))).epsilon(1e-14));
  }
  // The mixture's albedo is the mixture of the albedos, <= 1.
  for (double theta_deg : {0.0, 40.0, 80.0, 89.5}) {
    const Vec3 w_i = direction_from_angles(deg_to_rad(theta_deg), 0.0);
    const double brute = brute_albedo([&](Vec3 w_o) { return mixed.factor(w_i, w_o); }, 800);
    const double closed = mixed.albedo(w_i.z);
    INFO("theta = " << theta_deg);
    CHECK(closed == doctest::Approx(brute).epsilon(3e-4));
    CHECK(closed <= 1.0 + 1e-15);
  }
}

TEST_CASE("the single-scattering lobe is finite where both directions are grazing, and its share is checked") {
  const Vec3 g{1.0, 0.0, 0.0};
  const double v = single_scattering_lobe(g, g);
  CHECK(std::isfinite(v));
  CHECK(v == 0.5 / kSingleScatteringMinCos);
  for (double bad : {-0.1, 1.5, std::nan("")}) {
    SurfaceParams p;
    p.volume = {VolumeLobeType::lambertian, 0.0, bad};
    const std::string msg = validate_surface(p, 0.25);
    INFO(msg);
    CHECK(msg.find("surface.volume.single_scattering") != std::string::npos);
    CHECK(msg.find("0 <= single_scattering <= 1") != std::string::npos);
  }
  SurfaceParams ok;
  ok.volume = {VolumeLobeType::lambertian, 0.0, 1.0};
  CHECK(validate_surface(ok, 0.25).empty());
}

TEST_CASE("single-scattering lobe with a Henyey-Greenstein phase function: its definition, reciprocal, g = 0 exactly") {
  std::mt19937_64 rng(11);
  for (double g : {-0.9, -0.3, 0.4, 0.95}) {
    for (int k = 0; k < 5000; ++k) {
      const Vec3 a = rbtest::random_upper_direction(rng), b = rbtest::random_upper_direction(rng);
      const double ab = single_scattering_lobe(a, b, g), ba = single_scattering_lobe(b, a, g);
      // The light travels along -a and leaves along b: cos T = -a . b.
      const double c = -(a.x * b.x + a.y * b.y + a.z * b.z);
      const double expected = (1 - g * g) / std::pow(1 + g * g - 2 * g * c, 1.5) / (2.0 * (a.z + b.z));
      if (!(std::abs(ab - ba) <= 1e-15 * ab) || !(ab > 0.0) || !(std::abs(ab - expected) <= 1e-13 * expected)) {
        INFO("g = " << g);
        CHECK(ab == doctest::Approx(ba).epsilon(1e-15));
        CHECK(ab > 0.0);
        CHECK(ab == doctest::Approx(expected).epsilon(1e-13));
        break;
      }
    }
  }
  for (int k = 0; k < 2000; ++k) {
    const Vec3 a = rbtest::random_upper_direction(rng), b = rbtest::random_upper_direction(rng);
    CHECK(single_scattering_lobe(a, b, 0.0) == single_scattering_isotropic(a, b));
  }
  // Forward scatterers brighten the forward direction (beta = 0 of the road geometry): grazing light, grazing view.
  const Vec3 light = direction_from_angles(deg_to_rad(80.0), 0.0), forward = direction_from_angles(deg_to_rad(80.0), kPi);
  CHECK(single_scattering_lobe(light, forward, 0.8) > 5.0 * single_scattering_lobe(light, forward, 0.0));
  CHECK(single_scattering_lobe(light, light, -0.8) > 10.0 * single_scattering_lobe(light, light, 0.0));
}

TEST_CASE("single-scattering albedo with a phase function: against brute force, -> 1 at grazing, <= 1 everywhere") {
  for (double g : {-0.95, -0.5, 0.3, 0.8, 0.95})
    for (double theta_deg : {0.0, 30.0, 60.0, 80.0, 88.0}) {
      const Vec3 w_i = direction_from_angles(deg_to_rad(theta_deg), 0.0);
      const double brute = brute_albedo_theta([&](Vec3 w_o) { return single_scattering_lobe(w_i, w_o, g); }, 1200);
      INFO("g = " << g << ", theta = " << theta_deg);
      CHECK(single_scattering_albedo(w_i.z, g) == doctest::Approx(brute).epsilon(1e-4));
    }
  // g = 0 is the closed form; at grazing incidence half of the scattered light goes up, whatever g: albedo 1.
  CHECK(single_scattering_albedo(0.3, 0.0) == 1.0 - 0.3 * std::log1p(1.0 / 0.3));
  for (double g : {-0.95, 0.5, 0.95}) CHECK(single_scattering_albedo(1e-7, g) == doctest::Approx(1.0).epsilon(3e-4));
  // The bound of the energy contract on a grid of incidences and asymmetries.
  double worst = 0.0;
  for (int gi = -19; gi <= 19; ++gi)
    for (int ci = 0; ci <= 100; ++ci) {
      const double c = ci == 0 ? 1e-6 : std::pow(ci / 100.0, 2.0);
      worst = std::max(worst, single_scattering_albedo(c, 0.05 * gi));
    }
  CHECK(worst <= 1.0);
  CHECK(worst > 0.99);
}

TEST_CASE("the phase function's asymmetry in the lobe: mixed by the share, and checked") {
  const VolumeLobe mixed{VolumeLobeType::rough_diffuse, 0.4, 0.3, 0.6};
  std::mt19937_64 rng(13);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 a = rbtest::random_upper_direction(rng), b = rbtest::random_upper_direction(rng);
    CHECK(mixed.factor(a, b) ==
          doctest::Approx(0.7 * rough_diffuse_lobe(a, b, 0.4) + 0.3 * single_scattering_lobe(a, b, 0.6)).epsilon(1e-14));
  }
  for (double theta_deg : {0.0, 50.0, 85.0}) {
    const Vec3 w_i = direction_from_angles(deg_to_rad(theta_deg), 0.0);
    const double brute = brute_albedo_theta([&](Vec3 w_o) { return mixed.factor(w_i, w_o); }, 800);
    CHECK(mixed.albedo(w_i.z) == doctest::Approx(brute).epsilon(2e-4));
    CHECK(mixed.albedo(w_i.z) <= 1.0);
  }
  for (double bad : {-0.96, 0.951, 1.0, std::nan("")}) {
    SurfaceParams p;
    p.volume = {VolumeLobeType::lambertian, 0.0, 0.5, bad};
    const std::string msg = validate_surface(p, 0.25);
    INFO(msg);
    CHECK(msg.find("surface.volume.phase_asymmetry") != std::string::npos);
    CHECK(msg.find("-0.95 <= phase_asymmetry <= 0.95") != std::string::npos);
  }
  SurfaceParams ok;
  ok.volume = {VolumeLobeType::lambertian, 0.0, 0.5, -0.95};
  CHECK(validate_surface(ok, 0.25).empty());
}
