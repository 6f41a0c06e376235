// Recovery of known parameters for every slope model and volume option of the fit, from tables the model itself
// made (full-accuracy model_r_on_grid on the standard grid and staircase): noise-free, and with 5 % log-normal
// noise from a fixed seed. The truth is the generating parameter set (built from the model's own classes, not
// from the fit's code path). Noise-free: the parameters within the error of the fit's coarse albedo rule.
// Noisy: within 3 reported standard deviations, none at a bound, and residuals whose variance is the noise's.
// Also: the learned density's construction (monotone, normalised exactly, its penalty) and the multi-angle fit.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "fit/fit_rtable.h"
#include "fit/learned_slopes.h"
#include "model/embrechts.h"
#include "model/gaussian_slopes.h"
#include "model/mixture_slopes.h"
#include "model/standard_grid.h"
#include "model/student_t_slopes.h"
#include "model/tabulated_slopes.h"
#include "synthetic_table.h"

using namespace rb;

namespace {


const FitParameter& param(const FitResult& f, const std::string& name) {
  for (const auto& p : f.parameters)
    if (p.name == name) return p;
  FAIL("no parameter " << name);
  return f.parameters.front();
}

struct Truth {
  std::string name;
  double value;
};

// Noise-free: relative tolerance `tol`; noisy: within 3 sigma and sigma > 0. Never at a bound.
void check_parameters(const FitResult& f, const std::vector<Truth>& truths, double noise, double tol) {
  REQUIRE(f.covariance_ok);
  for (const Truth& t : truths) {
    const FitParameter& p = param(f, t.name);
    INFO(t.name << ": fitted " << p.value << " +- " << p.sigma << ", true " << t.value);
    CHECK_FALSE(p.at_bound);
    if (noise == 0.0) {
      CHECK(std::abs(p.value - t.value) <= tol * std::abs(t.value));
    } else {
      CHECK(p.sigma > 0.0);
      CHECK(std::abs(p.value - t.value) <= 3.0 * p.sigma);
    }
  }
  if (noise > 0.0) CHECK(f.residual_variance == doctest::Approx(noise * noise).epsilon(0.15));
}

SurfaceParams surface(double n, double alpha_sc, double alpha_v, double s) {
  SurfaceParams p;
  p.ior = {n, 0.0};
  p.s = s;
  p.alpha_sc = alpha_sc;
  p.alpha_v = alpha_v;
  p.alpha_s = 0.0;
  return p;
}

FitOptions options_for(const std::string& model, VolumeLobeType volume) {
  FitOptions o;
  o.slope_model = model;
  o.volume = volume;
  o.threads = 2;
  return o;
}

// A heavy-tailed density (1 + (r/0.45)^2)^-2.5 tabulated on 60 knots of its own, unrelated to the fit's knots.
std::shared_ptr<const TabulatedSlopes> heavy_tailed_density() {
  std::vector<double> r, w;
  for (int i = 0; i < 60; ++i) {
    const double x = i == 0 ? 0.0 : 0.01 * std::pow(1.16, i);
    r.push_back(x);
    w.push_back(i == 59 ? 0.0 : std::pow(1.0 + x * x / (0.45 * 0.45), -2.5));
  }
  return std::make_shared<TabulatedSlopes>(r, w);
}

// The Jacobian of a learned density's penalty at x against central differences of its residuals.
void check_penalty_jacobian(const LearnedSlopes& m, const std::vector<double>& x) {
  const std::size_t nr = m.penalty_count(), nx = m.size();
  std::vector<double> r0(nr), jac(nr * nx);
  m.penalty(x.data(), r0.data(), jac.data());
  for (std::size_t c = 0; c < nx; ++c) {
    std::vector<double> xp = x, xm = x, rp(nr), rm(nr);
    xp[c] += 1e-6;
    xm[c] -= 1e-6;
    m.penalty(xp.data(), rp.data(), nullptr);
    m.penalty(xm.data(), rm.data(), nullptr);
    for (std::size_t k = 0; k < nr; ++k)
      CHECK(jac[k * nx + c] == doctest::Approx((rp[k] - rm[k]) / 2e-6).epsilon(1e-6).scale(1e-6));
  }
}

// The noise-free tolerance: the fit's albedo rule (<= 5e-4 of r) and Ceres' stopping rule move the parameters by
// well under 1 %.
constexpr double kNoiseFreeTol = 1e-2;

}  // namespace

TEST_CASE("recovery: Gaussian slopes with the rough-diffuse volume lobe, noise-free and 5 % noise") {
  const double s = 1.6;
  SurfaceParams p = surface(1.55, 0.7 * s * s / 4, 0.25, s);
  p.volume = {VolumeLobeType::rough_diffuse, 0.3};
  const EmbrechtsModel truth(p);
  const std::vector<Truth> truths{{"n", 1.55}, {"s", s}, {"alpha_sc", *p.alpha_sc}, {"alpha_v", 0.25},
                                  {"volume_roughness", 0.3}};
  for (double noise : {0.0, 0.05}) {
    CAPTURE(noise);
    const FitResult f = fit_rtable(rbtest::synthetic_table(truth, 1.0, noise, 7u), options_for("gaussian", VolumeLobeType::rough_diffuse));
    INFO(format_fit_report(f, true));
    check_parameters(f, truths, noise, kNoiseFreeTol);
    if (noise == 0.0) CHECK(f.rms_log_error < 2e-3);
  }
}

TEST_CASE("recovery: Gaussian slopes with a share of single scattering in the volume lobe, noise-free and 5 % noise") {
  const double s = 1.4;
  SurfaceParams p = surface(1.6, 0.7 * s * s / 4, 0.25, s);
  p.volume = {VolumeLobeType::rough_diffuse, 0.3, 0.4};
  const EmbrechtsModel truth(p);
  const std::vector<Truth> truths{{"n", 1.6},      {"s", s}, {"alpha_sc", *p.alpha_sc}, {"alpha_v", 0.25},
                                  {"volume_roughness", 0.3}, {"volume_single_scattering", 0.4}};
  for (double noise : {0.0, 0.05}) {
    CAPTURE(noise);
    FitOptions o = options_for("gaussian", VolumeLobeType::rough_diffuse);
    o.single_scattering = true;
    const FitResult f = fit_rtable(rbtest::synthetic_table(truth, 1.0, noise, 19u), o);
    INFO(format_fit_report(f, true));
    CHECK_FALSE(f.single_scattering_dropped);
    check_parameters(f, truths, noise, kNoiseFreeTol);
    if (noise == 0.0) CHECK(f.rms_log_error < 2e-3);
    // The fitted surface carries the share: a scene of it runs the same lobe.
    CHECK(f.surface.volume.single_scattering == doctest::Approx(param(f, "volume_single_scattering").value));
  }
}

TEST_CASE("a share of single scattering that goes to 0 is dropped: the fit is the one without it") {
  const double s = 1.2;
  const EmbrechtsModel truth(surface(1.5, 0.6 * s * s / 4, 0.2, s));  // Lambertian: no single scattering in it
  const MeasuredTable table = rbtest::synthetic_table(truth, 1.0, 0.0, 29u);
  FitOptions with = options_for("gaussian", VolumeLobeType::lambertian);
  with.single_scattering = true;
  const FitResult a = fit_rtable(table, with);
  const FitResult b = fit_rtable(table, options_for("gaussian", VolumeLobeType::lambertian));
  INFO(format_fit_report(a, true));
  if (a.single_scattering_dropped) {
    CHECK_FALSE(a.options.single_scattering);
    CHECK(a.surface.volume.single_scattering == 0.0);
    REQUIRE(a.parameters.size() == b.parameters.size());
    for (std::size_t k = 0; k < a.parameters.size(); ++k) CHECK(a.parameters[k].value == b.parameters[k].value);
  } else {
    // Kept only when it is off its bound, and then negligible: the table has none.
    CHECK(param(a, "volume_single_scattering").value < 1e-3);
  }
  CHECK(param(b, "n").value == doctest::Approx(1.5).epsilon(kNoiseFreeTol));
}

TEST_CASE("recovery: Gaussian slopes with forward single scatterers (Henyey-Greenstein g), noise-free and 5 % noise") {
  const double s = 1.4;
  SurfaceParams p = surface(1.6, 0.7 * s * s / 4, 0.25, s);
  p.volume = {VolumeLobeType::rough_diffuse, 0.3, 0.4, 0.5};
  const EmbrechtsModel truth(p);
  const std::vector<Truth> truths{{"n", 1.6}, {"s", s}, {"alpha_sc", *p.alpha_sc}, {"alpha_v", 0.25},
                                  {"volume_roughness", 0.3}, {"volume_single_scattering", 0.4},
                                  {"volume_phase_asymmetry", 0.5}};
  for (double noise : {0.0, 0.05}) {
    CAPTURE(noise);
    FitOptions o = options_for("gaussian", VolumeLobeType::rough_diffuse);
    o.single_scattering = true;
    o.phase_asymmetry = true;
    const FitResult f = fit_rtable(rbtest::synthetic_table(truth, 1.0, noise, 23u), o);
    INFO(format_fit_report(f, true));
    CHECK_FALSE(f.single_scattering_dropped);
    check_parameters(f, truths, noise, kNoiseFreeTol);
    if (noise == 0.0) CHECK(f.rms_log_error < 2e-3);
    CHECK(f.surface.volume.phase_asymmetry == doctest::Approx(param(f, "volume_phase_asymmetry").value));
  }
  // The asymmetry acts through the share only: asked for alone it is refused.
  FitOptions alone = options_for("gaussian", VolumeLobeType::lambertian);
  alone.phase_asymmetry = true;
  CHECK_THROWS_AS(fit_rtable(rbtest::synthetic_table(truth, 1.0, 0.0, 23u), alone), std::invalid_argument);
}

TEST_CASE("a rough-diffuse roughness that goes to 0 is dropped: the fit is the Lambertian lobe's") {
  const double s = 1.3;
  SurfaceParams p = surface(1.55, 0.6 * s * s / 4, 0.25, s);
  p.volume = {VolumeLobeType::lambertian, 0.0, 0.4};  // Lambertian base with a share: no roughness in it
  const MeasuredTable table = rbtest::synthetic_table(EmbrechtsModel(p), 1.0, 0.0, 37u);
  FitOptions rough = options_for("gaussian", VolumeLobeType::rough_diffuse);
  rough.single_scattering = true;
  FitOptions lambert = options_for("gaussian", VolumeLobeType::lambertian);
  lambert.single_scattering = true;
  const FitResult a = fit_rtable(table, rough), b = fit_rtable(table, lambert);
  INFO(format_fit_report(a, true));
  if (a.volume_roughness_dropped) {
    CHECK(a.options.volume == VolumeLobeType::lambertian);
    CHECK(a.surface.volume.type == VolumeLobeType::lambertian);
    CHECK(fit_volume_name(a).find("dropped") != std::string::npos);
    CHECK(a.parameters_at_bound().empty());
    REQUIRE(a.parameters.size() == b.parameters.size());
    for (std::size_t k = 0; k < a.parameters.size(); ++k) {
      INFO(a.parameters[k].name);
      CHECK(a.parameters[k].value == doctest::Approx(b.parameters[k].value).epsilon(1e-4));
    }
  } else {
    CHECK(param(a, "volume_roughness").value < 1e-3);
  }
  CHECK(param(b, "volume_single_scattering").value == doctest::Approx(0.4).epsilon(kNoiseFreeTol));
}

TEST_CASE("recovery: Student-t slopes, noise-free and 5 % noise") {
  const double s = 1.2, nu = 4.0;
  const auto slopes = std::make_shared<StudentTSlopes>(s, nu);
  const SurfaceParams p = surface(1.7, 0.6 * slopes->energy_consistent_alpha_sc(), 0.15, s);
  const EmbrechtsModel truth(p, slopes);
  const std::vector<Truth> truths{{"n", 1.7}, {"s", s}, {"alpha_sc", *p.alpha_sc}, {"alpha_v", 0.15}, {"nu", nu}};
  for (double noise : {0.0, 0.05}) {
    CAPTURE(noise);
    const FitResult f = fit_rtable(rbtest::synthetic_table(truth, 1.0, noise, 11u), options_for("student_t", VolumeLobeType::lambertian));
    INFO(format_fit_report(f, true));
    check_parameters(f, truths, noise, kNoiseFreeTol);
  }
}

TEST_CASE("recovery: two Gaussian textures with the rough-diffuse lobe, noise-free and 5 % noise") {
  const double s = 0.8, c = 0.6, ratio = 3.0;
  const auto slopes = std::make_shared<MixtureSlopes>(
      std::vector<double>{1.0 - c, c},
      std::vector<std::shared_ptr<const SlopeDistribution>>{std::make_shared<GaussianSlopes>(s),
                                                            std::make_shared<GaussianSlopes>(ratio * s)});
  SurfaceParams p = surface(1.5, 0.6 * slopes->energy_consistent_alpha_sc(), 0.2, s);
  p.volume = {VolumeLobeType::rough_diffuse, 0.4};
  const EmbrechtsModel truth(p, slopes);
  const std::vector<Truth> truths{{"n", 1.5},           {"s", s},
                                  {"alpha_sc", *p.alpha_sc}, {"alpha_v", 0.2},
                                  {"volume_roughness", 0.4}, {"smooth_weight", c},
                                  {"smooth_ratio", ratio}};
  for (double noise : {0.0, 0.05}) {
    CAPTURE(noise);
    const FitResult f =
        fit_rtable(rbtest::synthetic_table(truth, 1.0, noise, 13u), options_for("two_gaussians", VolumeLobeType::rough_diffuse));
    INFO(format_fit_report(f, true));
    check_parameters(f, truths, noise, kNoiseFreeTol);
  }
}

TEST_CASE("learned density: monotone, normalised exactly, a power law costs no penalty") {
  const std::vector<double> knots = learned_knots(13, 0.03, 5.0);
  REQUIRE(knots.size() == 13);
  CHECK(knots.front() == 0.0);
  for (std::size_t j = 1; j < knots.size(); ++j) CHECK(knots[j] > knots[j - 1]);
  CHECK(knots[2] == doctest::Approx(0.03).epsilon(1e-12));
  CHECK(knots[knots.size() - 2] == doctest::Approx(5.0).epsilon(1e-12));
  const LearnedSlopes m(knots, 0.1);
  std::vector<double> x(m.size());
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = std::log(0.2 + 0.1 * static_cast<double>(j));
  const std::vector<double> w = m.values(x.data());
  for (std::size_t j = 1; j < w.size(); ++j) CHECK(w[j] < w[j - 1]);
  CHECK(w.back() == 0.0);
  // Normalisation: 2 pi int p(r) r dr = 1 by a brute-force midpoint rule over the distribution's own density.
  const auto d = m.make(x.data());
  const int n = 400000;
  const double r_max = knots.back();
  double mass = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) * r_max / n;
    mass += 2.0 * kPi * d->slope_pdf(r, 0.0) * r * (r_max / n);
  }
  CHECK(mass == doctest::Approx(1.0).epsilon(1e-6));
  // alpha_sc_ref = (pi/4) w(0) without building the distribution equals the distribution's.
  CHECK(m.alpha_sc_ref(x.data()) == doctest::Approx(d->energy_consistent_alpha_sc()).epsilon(1e-12));
  // A power law W ~ r^-p on the log-spaced knots, its plateau [0, r_1] one more log step of the same slope: equal
  // log-log slopes b_j, so the penalty vanishes.
  const double delta = std::log(knots[2] / knots[1]);
  std::vector<double> wp{1.0};
  for (std::size_t j = 1; j < knots.size(); ++j) wp.push_back(std::exp(-1.5 * delta) * std::pow(knots[j] / knots[1], -1.5));
  std::vector<double> xp = m.coordinates_of(wp);
  std::vector<double> res(m.penalty_count());
  m.penalty(xp.data(), res.data(), nullptr);
  double sum = 0.0;
  for (double e : res) sum += e * e;
  CHECK(sum < 1e-20);
}

TEST_CASE("learned density: the penalty's Jacobian equals its finite differences") {
  const LearnedSlopes m(learned_knots(9, 0.05, 3.0), 0.3);
  std::vector<double> x(m.size());
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = std::sin(1.0 + static_cast<double>(j));
  check_penalty_jacobian(m, x);
}

TEST_CASE("learned density with free steps: it may rise, is normalised exactly, its penalty's Jacobian is right") {
  const std::vector<double> knots = learned_knots(13, 0.03, 5.0);
  const LearnedSlopes m(knots, 0.1, DensitySteps::free);
  CHECK(m.lower(0) == -2.0);
  CHECK(m.upper(0) == 50.0);
  // Steps a_j = x_j: negative ones make the density rise (a shoulder between knots 4 and 6).
  std::vector<double> x(m.size(), 0.6);
  x[3] = -0.4;
  x[4] = -0.3;
  const std::vector<double> w = m.values(x.data());
  CHECK(w[4] > w[3]);
  CHECK(w[5] > w[4]);
  CHECK(w[6] < w[5]);
  CHECK(w[4] == doctest::Approx(w[3] * std::exp(0.4)).epsilon(1e-14));
  CHECK(w.back() == 0.0);
  // The coordinates of these values are the steps again.
  const std::vector<double> back = m.coordinates_of(w);
  for (std::size_t j = 0; j < x.size(); ++j) CHECK(back[j] == doctest::Approx(x[j]).epsilon(1e-12).scale(1e-12));
  // Normalisation by a brute-force midpoint rule, and a density >= 0 everywhere.
  const auto d = m.make(x.data());
  const int n = 400000;
  double mass = 0.0, lowest = 1.0;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) * knots.back() / n, v = d->slope_pdf(r, 0.0);
    lowest = std::min(lowest, v);
    mass += 2.0 * kPi * v * r * (knots.back() / n);
  }
  CHECK(mass == doctest::Approx(1.0).epsilon(1e-6));
  CHECK(lowest >= 0.0);
  // The penalty of free steps against finite differences.
  check_penalty_jacobian(m, x);
  // The same density in monotone coordinates has the same values (x_j = ln a_j), and the bounds are reported as
  // steps in both.
  const LearnedSlopes mono(knots, 0.1);
  std::vector<double> xm(mono.size(), std::log(0.6));
  std::vector<double> xf(m.size(), 0.6);
  const std::vector<double> wm = mono.values(xm.data()), wf = m.values(xf.data());
  for (std::size_t j = 0; j < wm.size(); ++j) CHECK(wm[j] == doctest::Approx(wf[j]).epsilon(1e-14));
  CHECK(mono.reported_bound(0, std::log(1e-6)) == doctest::Approx(1e-6).epsilon(1e-12));
  CHECK(m.reported_bound(0, -2.0) == -2.0);
}

TEST_CASE("recovery: a density with a shoulder, fitted with free steps; the monotone fit cannot follow it") {
  // Truth: a narrow Gaussian core and a ring of inclined faces at tan(alpha) ~ 0.6 (the density rises again there),
  // tabulated on 60 knots of its own.
  std::vector<double> r, w;
  for (int i = 0; i < 60; ++i) {
    const double x = i == 0 ? 0.0 : 0.01 * std::pow(1.16, i);
    r.push_back(x);
    w.push_back(i == 59 ? 0.0 : std::exp(-x * x / (2 * 0.12 * 0.12)) + 0.3 * std::exp(-std::pow((x - 0.6) / 0.25, 2)));
  }
  const auto slopes = std::make_shared<TabulatedSlopes>(r, w);
  SurfaceParams p = surface(1.6, 0.6 * slopes->energy_consistent_alpha_sc(), 0.2, 1.0);
  p.shadowing = ShadowingCombination::smith_height_correlated;
  const EmbrechtsModel truth(p, slopes);
  const MeasuredTable table = rbtest::synthetic_table(truth, 1.0, 0.0, 47u);
  FitOptions o = options_for("tabulated", VolumeLobeType::lambertian);
  o.shadowing = ShadowingCombination::smith_height_correlated;
  o.knots = 20;
  const FitResult monotone = fit_rtable(table, o);
  o.free_density_steps = true;
  const FitResult free = fit_rtable(table, o);
  INFO(format_fit_report(free, true));
  // Started from the monotone optimum, the free fit is never worse; here it follows the shoulder, at less than half
  // the monotone fit's error (a local refinement from the monotone optimum, not a new search: not to the truth).
  CHECK(free.rms_log_error <= 0.5 * monotone.rms_log_error);
  CHECK(free.parameters_at_bound().empty());
  CHECK_FALSE(monotone.parameters_at_bound().empty());  // its density goes flat where the truth rises
  CHECK(param(free, "n").value == doctest::Approx(1.6).epsilon(0.03));
  CHECK(param(free, "alpha_v").value == doctest::Approx(0.2).epsilon(0.03));
  // The shoulder itself: the fitted density rises from tan(alpha) 0.38 to 0.5 as the truth's does.
  CHECK(slopes->slope_pdf(0.5, 0.0) > slopes->slope_pdf(0.38, 0.0));
  CHECK(free.slopes->slope_pdf(0.5, 0.0) > free.slopes->slope_pdf(0.38, 0.0));
  for (double a : {0.1, 0.3, 0.5, 0.8})
    CHECK(free.slopes->slope_pdf(a, 0.0) == doctest::Approx(slopes->slope_pdf(a, 0.0)).epsilon(0.08));
}

TEST_CASE("recovery: learned density from a table of a tabulated (non-Gaussian) density, noise-free and 5 % noise") {
  // Truth: a heavy-tailed density, unrelated to the fit's knots.
  const auto slopes = heavy_tailed_density();
  SurfaceParams p = surface(1.6, 0.6 * slopes->energy_consistent_alpha_sc(), 0.2, 1.0);
  p.shadowing = ShadowingCombination::smith_height_correlated;
  const EmbrechtsModel truth(p, slopes);
  for (double noise : {0.0, 0.05}) {
    CAPTURE(noise);
    FitOptions o = options_for("tabulated", VolumeLobeType::lambertian);
    o.shadowing = ShadowingCombination::smith_height_correlated;
    // 20 knots (log steps of 1.4 in slope): with 13 (steps of 1.9) the Hermite cubics in W miss this density's
    // fall by up to ~20 % between knots, 4.5 % rms over the table.
    o.knots = 20;
    const FitResult f = fit_rtable(rbtest::synthetic_table(truth, 1.0, noise, 17u), o);
    INFO(format_fit_report(f, true));
    REQUIRE(f.covariance_ok);
    // 20 knots follow the density to ~1 % over the slopes the table sees: the table to ~1.5 % rms.
    if (noise == 0.0) CHECK(f.rms_log_error < 0.015);
    if (noise > 0.0) CHECK(f.residual_variance == doctest::Approx(noise * noise).epsilon(0.15));
    const double tol = noise == 0.0 ? 0.03 : 0.0;
    for (const Truth& t : std::vector<Truth>{{"n", 1.6}, {"alpha_v", 0.2}}) {
      const FitParameter& q = param(f, t.name);
      INFO(t.name << ": fitted " << q.value << " +- " << q.sigma << ", true " << t.value);
      CHECK_FALSE(q.at_bound);
      if (noise == 0.0) CHECK(std::abs(q.value - t.value) <= tol * t.value);
      else CHECK(std::abs(q.value - t.value) <= 3.0 * q.sigma);
    }
    // The density itself where the table's half-vectors lie (tan alpha 0.05 .. 2): within 5 % (10 % with noise).
    for (double a : {0.05, 0.1, 0.2, 0.4, 0.8, 1.5}) {
      INFO("slope " << a << ": fitted " << f.slopes->slope_pdf(a, 0.0) << ", true " << slopes->slope_pdf(a, 0.0));
      CHECK(f.slopes->slope_pdf(a, 0.0) == doctest::Approx(slopes->slope_pdf(a, 0.0)).epsilon(noise == 0.0 ? 0.05 : 0.1));
    }
  }
}

namespace {

// The learned density with the recipe's shadowing and a rough-diffuse lobe with a share of single scattering
// (and its asymmetry when `phase`), fitted with K = 20 to a table of the heavy-tailed density with the volume lobe
// `volume`, noise-free and with 5 % noise; the volume parameters and n recovered. Noise-free: the density's
// interpolation error (~1 %) moves the volume parameters by a few percent.
void check_learned_recovery(const VolumeLobe& volume, bool phase, unsigned seed, const std::vector<Truth>& truths) {
  const auto slopes = heavy_tailed_density();
  SurfaceParams p = surface(1.6, 0.6 * slopes->energy_consistent_alpha_sc(), 0.2, 1.0);
  p.shadowing = ShadowingCombination::smith_height_correlated;
  p.volume = volume;
  const EmbrechtsModel truth(p, slopes);
  for (double noise : {0.0, 0.05}) {
    CAPTURE(noise);
    FitOptions o = options_for("tabulated", VolumeLobeType::rough_diffuse);
    o.single_scattering = true;
    o.phase_asymmetry = phase;
    o.shadowing = ShadowingCombination::smith_height_correlated;
    o.knots = 20;
    const FitResult f = fit_rtable(rbtest::synthetic_table(truth, 1.0, noise, seed), o);
    INFO(format_fit_report(f, true));
    REQUIRE(f.covariance_ok);
    CHECK_FALSE(f.single_scattering_dropped);
    if (noise == 0.0) CHECK(f.rms_log_error < 0.015);
    if (noise > 0.0) CHECK(f.residual_variance == doctest::Approx(noise * noise).epsilon(0.15));
    for (const Truth& t : truths) {
      const FitParameter& q = param(f, t.name);
      INFO(t.name << ": fitted " << q.value << " +- " << q.sigma << ", true " << t.value);
      CHECK_FALSE(q.at_bound);
      if (noise == 0.0) CHECK(std::abs(q.value - t.value) <= 0.05 * t.value);
      else CHECK(std::abs(q.value - t.value) <= 3.0 * q.sigma);
    }
  }
}

}  // namespace

TEST_CASE("recovery: the shipped recipe's model (learned density, rough-diffuse lobe, single scattering)") {
  check_learned_recovery({VolumeLobeType::rough_diffuse, 0.25, 0.4}, false, 31u,
                         {{"n", 1.6}, {"alpha_v", 0.2}, {"volume_roughness", 0.25}, {"volume_single_scattering", 0.4}});
}

TEST_CASE("recovery: the learned density with forward single scatterers (Henyey-Greenstein g)") {
  // A small share of strongly forward scatterers, the shape C1 takes; the fit follows both of its paths.
  check_learned_recovery({VolumeLobeType::rough_diffuse, 0.25, 0.1, 0.8}, true, 41u,
                         {{"n", 1.6}, {"alpha_v", 0.2}, {"volume_roughness", 0.25}, {"volume_single_scattering", 0.1},
                          {"volume_phase_asymmetry", 0.8}});
}

TEST_CASE("multi-angle fit: one parameter set from tables at 1, 2.29 and 5 deg, the error per angle") {
  const double s = 1.4;
  SurfaceParams p = surface(1.6, 0.8 * s * s / 4, 0.2, s);
  p.volume = {VolumeLobeType::rough_diffuse, 0.25};
  const EmbrechtsModel truth(p);
  const std::vector<Truth> truths{{"n", 1.6}, {"s", s}, {"alpha_sc", *p.alpha_sc}, {"alpha_v", 0.2},
                                  {"volume_roughness", 0.25}};
  for (double noise : {0.0, 0.05}) {
    CAPTURE(noise);
    std::vector<MeasuredTable> tables;
    unsigned seed = 23u;
    for (double a : {1.0, 2.29, 5.0}) tables.push_back(rbtest::synthetic_table(truth, a, noise, seed++));
    const FitResult f = fit_rtables(tables, options_for("gaussian", VolumeLobeType::rough_diffuse));
    INFO(format_fit_report(f, true));
    REQUIRE(f.tables.size() == 3);
    CHECK(f.n_residuals == f.tables[0].n_residuals + f.tables[1].n_residuals + f.tables[2].n_residuals);
    for (std::size_t k = 0; k < 3; ++k) {
      CHECK(f.tables[k].measured.observation_angle_deg == tables[k].observation_angle_deg);
      if (noise == 0.0) CHECK(f.tables[k].rms_log_error < 2e-3);
      else CHECK(f.tables[k].rms_log_error == doctest::Approx(noise).epsilon(0.2));
    }
    check_parameters(f, truths, noise, kNoiseFreeTol);
  }
}

TEST_CASE("held-out cells are not fitted: changing them leaves the fit unchanged, their error is reported") {
  const double s = 1.6;
  const EmbrechtsModel truth(surface(1.55, 0.7 * s * s / 4, 0.25, s));
  const MeasuredTable t = rbtest::synthetic_table(truth, 1.0, 0.05, 31u);
  FitOptions o = options_for("gaussian", VolumeLobeType::lambertian);
  o.holdout = 5;
  o.holdout_offset = 2;
  const FitResult a = fit_rtable(t, o);
  // The held-out cells times 3: outliers the fit must not see.
  MeasuredTable u = t;
  for (std::size_t c = 0; c < u.r.size(); ++c)
    if (a.tables[0].used[c] == 2) u.r[c] *= 3.0;
  const FitResult b = fit_rtable(u, o);
  INFO(format_fit_report(b, true));
  const int usable = a.tables[0].n_residuals + a.tables[0].n_holdout;
  CHECK(a.tables[0].n_holdout == (usable + 2) / 5);  // cells 2, 7, 12, ... of the usable ones
  for (std::size_t k = 0; k < a.parameters.size(); ++k) CHECK(a.parameters[k].value == b.parameters[k].value);
  CHECK(a.tables[0].rms_log_error == b.tables[0].rms_log_error);
  // Held out, the 5 % noise: ~5 %; the outliers: ~ln 3.
  CHECK(a.tables[0].holdout_rms_log_error == doctest::Approx(0.05).epsilon(0.25));
  CHECK(b.tables[0].holdout_rms_log_error == doctest::Approx(std::log(3.0)).epsilon(0.1));
}

TEST_CASE("objective options: a tight prior on n holds n at its mean; the S1 weight brings S1 to the table's") {
  const double s = 1.6;
  const EmbrechtsModel truth(surface(1.55, 0.7 * s * s / 4, 0.25, s));
  const MeasuredTable t = rbtest::synthetic_table(truth, 1.0, 0.0, 1u);
  FitOptions o = options_for("gaussian", VolumeLobeType::lambertian);
  o.index_prior_mean = 1.9;
  o.index_prior_sigma = 1e-3;
  const FitResult f = fit_rtable(t, o);
  CHECK(param(f, "n").value == doctest::Approx(1.9).epsilon(2e-3));
  // A noise-free table of another model (two textures): the Gaussian cannot follow it, and its S1 misses; with
  // the S1 term weighted, S1 comes to within 1 % and the rms error rises (the weight trades shape for S1).
  const auto mix = std::make_shared<MixtureSlopes>(
      std::vector<double>{0.3, 0.7},
      std::vector<std::shared_ptr<const SlopeDistribution>>{std::make_shared<GaussianSlopes>(0.6),
                                                            std::make_shared<GaussianSlopes>(2.2)});
  const MeasuredTable m = rbtest::synthetic_table(EmbrechtsModel(surface(1.5, 0.8 * mix->energy_consistent_alpha_sc(), 0.15, 1.0), mix),
                                    1.0, 0.0, 1u);
  FitOptions plain = options_for("gaussian", VolumeLobeType::lambertian);
  FitOptions weighted = plain;
  weighted.weight_s1 = 100.0;
  const FitResult fp = fit_rtable(m, plain), fw = fit_rtable(m, weighted);
  const auto s1_error = [](const FitResult& r) {
    return std::abs(r.tables[0].fitted_integrals.S1 / r.tables[0].measured_integrals.S1 - 1.0);
  };
  INFO("S1 error plain " << s1_error(fp) << ", weighted " << s1_error(fw));
  CHECK(s1_error(fp) > 0.03);
  CHECK(s1_error(fw) < 0.01);
  CHECK(fw.rms_log_error >= fp.rms_log_error);
}

TEST_CASE("road-luminance hook: called once per table with the fitted and the measured table, printed per table") {
  const double s = 1.6;
  const EmbrechtsModel truth(surface(1.55, 0.7 * s * s / 4, 0.25, s));
  std::vector<MeasuredTable> tables{rbtest::synthetic_table(truth, 1.0, 0.0, 3u), rbtest::synthetic_table(truth, 5.0, 0.0, 4u)};
  tables[1].name = "at 5 deg";
  FitResult f = fit_rtables(tables, options_for("gaussian", VolumeLobeType::lambertian));
  int calls = 0;
  compare_road_luminance(f, [&](const MeasuredTable& fitted, const MeasuredTable& measured) {
    ++calls;
    CHECK(fitted.observation_angle_deg == measured.observation_angle_deg);
    CHECK(fitted.r.size() == measured.r.size());
    // A stand-in for a road calculation: only the 1-degree table is usable.
    if (measured.observation_angle_deg != 1.0) return std::optional<RoadLuminanceDeltas>{};
    return std::optional<RoadLuminanceDeltas>{RoadLuminanceDeltas{"test road", 0.01, -0.02, 0.03}};
  });
  CHECK(calls == 2);
  REQUIRE(f.tables[0].road);
  CHECK_FALSE(f.tables[1].road);
  const std::string report = format_fit_report(f, true);
  CHECK(report.find("road luminance (test road): delta L_avg +1.0 %, delta U0 -2.0 %, delta Ul +3.0 %") !=
        std::string::npos);
}
