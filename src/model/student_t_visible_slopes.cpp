#include "model/student_t_visible_slopes.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/geometry.h"
#include "model/polynomial_rules.h"
#include "model/solve_increasing.h"

namespace rb {

Slope sample_ggx_visible_slope(Vec3 w, double s, double u1, double u2) {
  // The GGX microsurface of width alpha is the unit hemisphere stretched by alpha horizontally: its visible normals
  // seen from the stretched direction are uniform over the projected area, a half disk and half an ellipse for
  // an upward direction, the lune between the two for a downward one -- the same affine map covers both.
  const Vec3 v = normalize(Vec3{w.x / s, w.y / s, w.z});
  const double len2 = v.x * v.x + v.y * v.y;
  const Vec3 t1 = len2 > 0.0 ? (1.0 / std::sqrt(len2)) * Vec3{-v.y, v.x, 0.0} : Vec3{1.0, 0.0, 0.0};
  const Vec3 t2 = cross(v, t1);
  const double r = std::sqrt(u1), phi = 2.0 * kPi * u2;
  const double p1 = r * std::cos(phi);
  const double share = 0.5 * (1.0 + v.z);  // the half disk's share of the projected area
  const double p2 = (1.0 - share) * std::sqrt(std::max(0.0, 1.0 - p1 * p1)) + share * r * std::sin(phi);
  const Vec3 n = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2)) * v;
  // Unstretch: the normal (n_x / s, n_y / s, n_z), whose slope is -(n_x, n_y) / (s n_z). A rim normal (n_z = 0 by
  // rounding, probability 0) is kept finite.
  const double nz = std::max(n.z, 1e-300);
  return {-n.x / (s * nz), -n.y / (s * nz)};
}

namespace {

constexpr double kHalfPi = 0.5 * kPi;

// The step test of solve_increasing: Newton converges quadratically, so after a step below 1e-9 of x the error left
// is of the order of its square; relative to x, not to 1 (floor 0), since the far tails live at t ~ 1e-20 and below.
constexpr double kNewtonStep = 1e-9, kNewtonFloor = 0.0;

}  // namespace

double log_incomplete_sine_power_ratio(double t, double k) {
  if (!(t > 0.0)) return 0.0;
  t = std::min(t, kHalfPi);
  const double sin_t = std::sin(t);
  const QuadratureRule& g = gauss_legendre(20);
  constexpr int kLevels = 30;
  // integral_0^t (sin u / sin t)^k du, by pieces graded geometrically towards 0 (the power u^k) and towards t (for
  // large k the integrand is concentrated in a width ~ tan(t) / k there).
  auto piece = [&](double a, double b) {
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    double v = 0.0;
    for (size_t j = 0; j < g.nodes.size(); ++j) v += g.weights[j] * std::pow(std::sin(mid + half * g.nodes[j]) / sin_t, k);
    return v * half;
  };
  double sum = 0.0;
  {
    // [0, h]: u = h v^(1/(k+1)) turns u^k du into h^(k+1)/(k+1) dv.
    const double h = std::ldexp(t, -kLevels), q = 1.0 / (k + 1.0);
    double v = 0.0;
    for (size_t j = 0; j < g.nodes.size(); ++j) {
      const double u = h * std::pow(0.5 * (1.0 + g.nodes[j]), q);
      v += g.weights[j] * std::pow(std::sin(u) / u, k);
    }
    sum += 0.5 * v * q * std::exp((k + 1.0) * std::log(h) - k * std::log(sin_t));
  }
  for (int j = kLevels; j >= 2; --j) sum += piece(std::ldexp(t, -j), std::ldexp(t, -j + 1));
  double a = 0.5 * t;
  for (int j = 2; j <= kLevels; ++j) {
    const double b = t - std::ldexp(t, -j);
    sum += piece(a, b);
    a = b;
  }
  sum += piece(a, t);
  return std::log((k + 1.0) * sum / sin_t);
}

ChebyshevPanels incomplete_sine_power_table(double k) {
  return ChebyshevPanels([k](double t) { return log_incomplete_sine_power_ratio(t, k); },
                         {0.0, 0.125 * kPi, 0.25 * kPi, 0.375 * kPi, kHalfPi}, 1e-13);
}

StudentTVisibleSlopes::StudentTVisibleSlopes(double s, double shape)
    : b_(std::sqrt(shape - 1.0) / s), k_q_(2.0 * shape - 3.0), k_x_(2.0 * shape - 2.0),
      table_q_(incomplete_sine_power_table(k_q_)), table_x_(incomplete_sine_power_table(k_x_)) {
  log_half_q_ = log_partial(table_q_, k_q_, kHalfPi);
  log_half_x_ = log_partial(table_x_, k_x_, kHalfPi);
  build_guesses();
}

void StudentTVisibleSlopes::build_guesses() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  guess_y_.assign(static_cast<size_t>(kGuessTheta + 1) * (kGuessU + 1), 0.0);
  for (int i = 0; i < kGuessTheta; ++i) {  // theta = pi (straight up-going light) meets no facet: 0 stays
    const double theta = kPi * i / kGuessTheta;
    const double c = std::cos(theta), st = i == 0 ? 0.0 : std::sin(theta);
    for (int k = 0; k <= kGuessU; ++k) {
      const double u = std::clamp(static_cast<double>(k) / kGuessU, 1e-9, 1.0 - 1e-9);
      guess_y_[static_cast<size_t>(i) * (kGuessU + 1) + k] = sample_y(c, st, u, nan);
    }
  }
  guess_x_.assign(kGuessX + 1, 0.0);
  for (int k = 0; k <= kGuessX; ++k) {
    const double level = std::max(0.5 * k / kGuessX, 1e-9);
    guess_x_[k] = sample_x(level, nan) + kHalfPi;  // the t of the lower half
  }
}

double StudentTVisibleSlopes::guess_y(double c, double sin_theta, double u) const {
  const double x = std::atan2(sin_theta, c) / kPi * kGuessTheta, y = u * kGuessU;
  const int i = std::clamp(static_cast<int>(x), 0, kGuessTheta - 1), k = std::clamp(static_cast<int>(y), 0, kGuessU - 1);
  const double fx = x - i, fy = y - k;
  auto at = [&](int a, int b) { return guess_y_[static_cast<size_t>(a) * (kGuessU + 1) + b]; };
  return (1 - fx) * ((1 - fy) * at(i, k) + fy * at(i, k + 1)) + fx * ((1 - fy) * at(i + 1, k) + fy * at(i + 1, k + 1));
}

double StudentTVisibleSlopes::guess_x(double level) const {
  const double y = 2.0 * level * kGuessX;
  const int k = std::clamp(static_cast<int>(y), 0, kGuessX - 1);
  const double f = y - k;
  return (1 - f) * guess_x_[k] + f * guess_x_[k + 1];
}

double StudentTVisibleSlopes::log_partial(const ChebyshevPanels& table, double k, double t) const {
  if (!(t > 0.0)) return -std::numeric_limits<double>::infinity();
  return (k + 1.0) * std::log(std::sin(t)) + table(t) - std::log(k + 1.0);
}

// In t = y + pi/2 in (0, pi) (q = -b cot t): the law of q seen from w, c = cos(theta), with
//   g(t) = c I(t) + sin(theta) (b/k) sin^k(t),  I(t) = integral_0^t sin^k,  g'(t) = sin^(k-1)(t) (c sin t + sin(theta) b cos t),
// as its logarithm (the left tail is a power of t).
double StudentTVisibleSlopes::q_law(double c, double sin_theta, double t) const {
  const double k = k_q_;
  if (t <= kHalfPi) {
    // I(t) = sin^(k+1)(t) J(t) / (k+1): g = sin^k(t) (c sin(t) J(t) / (k+1) + sin(theta) b / k).
    const double st = std::sin(t);
    const double j = std::exp(table_q_(t));
    return k * std::log(st) + std::log(std::max(c * st * j / (k + 1.0) + sin_theta * b_ / k, 0.0));
  }
  const double i = 2.0 * std::exp(log_half_q_) - std::exp(log_partial(table_q_, k, kPi - t));
  return std::log(c * i + sin_theta * (b_ / k) * std::pow(std::sin(t), k));
}

double StudentTVisibleSlopes::sample_y(double c, double sin_theta, double u, double guess) const {
  const double k = k_q_;
  const double t_top = std::atan2(sin_theta * b_, -c);  // q = mu: the facets seen edge-on
  const double log_top = q_law(c, sin_theta, t_top);
  const double target = std::log(u) + log_top;
  auto f = [&](double t, double& d) {
    const double lg = q_law(c, sin_theta, t);
    const double st = std::sin(t);
    // g'/g = sin^(k-1) (c sin t + sin(theta) b cos t) / g.
    const double slope = c * st + sin_theta * b_ * std::cos(t);
    d = std::exp((k - 1.0) * std::log(st) - lg) * slope;
    return lg - target;
  };
  // Start from the tail g ~ sin(theta) (b/k) t^k (or c t^(k+1)/(k+1) for a vertical w).
  double t0 = sin_theta > 0.0 ? std::exp((std::log(k / (sin_theta * b_)) + target) / k)
                              : std::exp((std::log((k + 1.0) / c) + target) / (k + 1.0));
  if (!std::isnan(guess)) t0 = guess;
  if (!(t0 > 0.0 && t0 < t_top)) t0 = 0.5 * t_top;
  return solve_increasing(f, 0.0, t_top, t0, kNewtonStep, kNewtonFloor);
}

double StudentTVisibleSlopes::sample_x(double u, double guess) const {
  // x = t - pi/2, density sin^k(t); by symmetry about t = pi/2 solve in the lower half.
  const double k = k_x_;
  const bool upper = u > 0.5;
  const double level = upper ? 1.0 - u : u;  // in (0, 1/2]
  const double target = std::log(2.0 * level) + log_half_x_;
  auto f = [&](double t, double& d) {
    const double j = table_x_(t);
    d = (k + 1.0) / (std::sin(t) * std::exp(j));
    return (k + 1.0) * std::log(std::sin(t)) + j - std::log(k + 1.0) - target;
  };
  double t0 = std::isnan(guess) ? std::exp((std::log(k + 1.0) + target) / (k + 1.0)) : guess;
  if (!(t0 > 0.0 && t0 < kHalfPi)) t0 = 0.5 * kHalfPi;
  const double t = solve_increasing(f, 0.0, kHalfPi, t0, kNewtonStep, kNewtonFloor);
  return upper ? kHalfPi - t : t - kHalfPi;
}

Slope StudentTVisibleSlopes::sample(Vec3 w, double u1, double u2) const {
  const double sin_theta = std::sqrt(w.x * w.x + w.y * w.y);
  const double c = w.z;
  if (sin_theta == 0.0 && !(c > 0.0)) return {};  // straight up-going light meets no facet from below
  const double t = sample_y(c, sin_theta, u1, guess_y(c, sin_theta, u1));
  const double st = std::sin(t);
  const double q = -b_ * std::cos(t) / st;   // b tan(y)
  const double p = b_ * std::tan(sample_x(u2, guess_x(u2 > 0.5 ? 1.0 - u2 : u2))) / st;  // (b / cos y) tan(x)
  const double cp = sin_theta > 0.0 ? w.x / sin_theta : 1.0, sp = sin_theta > 0.0 ? w.y / sin_theta : 0.0;
  return {cp * q - sp * p, sp * q + cp * p};
}

double StudentTVisibleSlopes::q_cdf(Vec3 w, double y) const {
  const double sin_theta = std::sqrt(w.x * w.x + w.y * w.y);
  const double t_top = std::atan2(sin_theta * b_, -w.z);
  const double t = std::min(y + kHalfPi, t_top);
  if (!(t > 0.0)) return 0.0;
  return std::exp(q_law(w.z, sin_theta, t) - q_law(w.z, sin_theta, t_top));
}

double StudentTVisibleSlopes::x_cdf(double x) const {
  if (x > 0.0) return 1.0 - x_cdf(-x);
  return 0.5 * std::exp(log_partial(table_x_, k_x_, x + kHalfPi) - log_half_x_);
}

}  // namespace rb
