#include "model/radial_visible_slopes.h"

#include <algorithm>
#include <cmath>

#include "model/geometry.h"
#include "model/polynomial_rules.h"
#include "model/smith_lambda_table.h"
#include "model/solve_increasing.h"

namespace rb {

namespace {

// The step test of solve_increasing: the slope d is exact or accurate to 1e-10 (the marginal's table), so after a
// step below 1e-10 the error left is below ~1e-20, far under the tables' own 1e-13.
constexpr double kNewtonStep = 1e-10, kNewtonFloor = 1.0;

// Cubic Hermite on [0, 1] with values f0, f1 and slopes d0, d1 (per unit of the local variable), and its slope.
double hermite(double f0, double f1, double d0, double d1, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * f1 + (t3 - t2) * d1;
}
double hermite_slope(double f0, double f1, double d0, double d1, double t) {
  const double t2 = t * t;
  return (6 * t2 - 6 * t) * f0 + (3 * t2 - 4 * t + 1) * d0 + (-6 * t2 + 6 * t) * f1 + (3 * t2 - 2 * t) * d1;
}

// The edges of the q tables: the nodes where the density is not smooth (at most about 128 of them).
std::vector<double> table_edges(const std::vector<double>& nodes) {
  std::vector<double> e;
  const size_t step = std::max<size_t>(1, (nodes.size() + 127) / 128);
  for (size_t j = 0; j < nodes.size(); j += step) e.push_back(nodes[j]);
  if (e.back() != nodes.back()) e.push_back(nodes.back());
  return e;
}

}  // namespace

RadialVisibleSlopes::RadialVisibleSlopes(std::function<double(double)> radial_density, std::vector<double> nodes)
    : w_(std::move(radial_density)), nodes_(std::move(nodes)), r_max_(nodes_.back()) {
  const std::vector<double> edges = table_edges(nodes_);
  // The marginal density only steers the Newton steps (the level is set by the survival function and T): a
  // looser tolerance suffices.
  marginal_ = ChebyshevPanels([this](double q) { return marginal_by_quadrature(q); }, edges,
                              1e-10 * marginal_by_quadrature(0.0));
  survival_ = ChebyshevPanels([this](double q) { return survival_by_quadrature(q); }, edges, 1e-13 * 0.5);
  const double t0 = smith_tail_from_radial(w_, nodes_, 0.0);
  // (T by quadrature is accurate to ~1e-14 of T(0): a tighter table would only resolve that noise.)
  tail_ = ChebyshevPanels([this](double q) { return smith_tail_from_radial(w_, nodes_, q); }, edges, 1e-12 * t0);
  build_conditional();
  conditional_error_ = measure_conditional_error();
  build_guesses();
}

// The starting points of the inversion of the law along w: its quantiles on a grid of theta (the law depends on
// the polar angle only) and u, by the exact inversion; a sample starts from their bilinear interpolation.
void RadialVisibleSlopes::build_guesses() {
  guess_.assign(static_cast<size_t>(kGuessTheta + 1) * (kGuessU + 1), 0.0);
  for (int i = 0; i <= kGuessTheta; ++i) {
    const double theta = kPi * i / kGuessTheta;
    const double c = i == kGuessTheta ? -1.0 : std::cos(theta), st = (i == 0 || i == kGuessTheta) ? 0.0 : std::sin(theta);
    const bool visible = st > 0.0 ? c > -r_max_ * st : c > 0.0;
    for (int k = 0; k <= kGuessU; ++k) {
      const double u = std::clamp(static_cast<double>(k) / kGuessU, 1e-9, 1.0 - 1e-9);
      guess_[static_cast<size_t>(i) * (kGuessU + 1) + k] = visible ? sample_q(c, st, u, std::nan("")) : -r_max_;
    }
  }
}

double RadialVisibleSlopes::guess_q(double c, double sin_theta, double u) const {
  if (guess_.empty()) return 0.0;
  const double x = std::atan2(sin_theta, c) / kPi * kGuessTheta, y = u * kGuessU;
  const int i = std::min(static_cast<int>(x), kGuessTheta - 1), k = std::min(static_cast<int>(y), kGuessU - 1);
  const double fx = x - i, fy = y - k;
  auto at = [&](int a, int b) { return guess_[static_cast<size_t>(a) * (kGuessU + 1) + b]; };
  return (1 - fx) * ((1 - fy) * at(i, k) + fy * at(i, k + 1)) + fx * ((1 - fy) * at(i + 1, k) + fy * at(i + 1, k + 1));
}

// ---- quadratures -----------------------------------------------------------------------------------------
// Over r in [q, R] with r = q + v^2: the square-root edge of the kernels at r = q becomes smooth in v.

namespace {
template <class Integrand>
double radial_integral(const std::vector<double>& nodes, double q, Integrand&& f) {
  const QuadratureRule& g = gauss_legendre(20);
  double sum = 0.0, v_lo = 0.0;
  for (size_t j = 0; j < nodes.size(); ++j) {
    if (!(nodes[j] > q)) continue;
    const double v_hi = std::sqrt(nodes[j] - q);
    const double half = 0.5 * (v_hi - v_lo), mid = 0.5 * (v_hi + v_lo);
    double piece = 0.0;
    for (size_t k = 0; k < g.nodes.size(); ++k) piece += g.weights[k] * f(mid + half * g.nodes[k]);
    sum += half * piece;
    v_lo = v_hi;
  }
  return sum;
}
}  // namespace

double RadialVisibleSlopes::marginal_by_quadrature(double q) const {
  // P(q) = 2 integral_q^R W(r) r / sqrt(r^2 - q^2) dr = integral 4 W(r) r / sqrt(r + q) dv.
  q = std::fabs(q);
  return radial_integral(nodes_, q, [&](double v) {
    const double r = q + v * v;
    return r > 0.0 ? 4.0 * w_(r) * r / std::sqrt(r + q) : 0.0;
  });
}

double RadialVisibleSlopes::survival_by_quadrature(double q) const {
  // P(X > q) = integral_q^R W(r) r 2 acos(q / r) dr, acos(q / r) = atan2(v sqrt(r + q), q).
  return radial_integral(nodes_, q, [&](double v) {
    const double r = q + v * v;
    return 4.0 * v * w_(r) * r * std::atan2(v * std::sqrt(r + q), q);
  });
}

// The conditional cumulative distribution of v given q on `cells` equal cells of [0, 1]: integral_0^{v L}
// W(sqrt(q^2 + t^2)) dt, L = sqrt(R^2 - q^2), Gauss-Legendre on the pieces between the cell edges and the points
// where sqrt(q^2 + t^2) crosses a node.
RadialVisibleSlopes::ConditionalRow RadialVisibleSlopes::conditional_row(double q) const {
  const int cells = kVCells;
  const double len = std::sqrt((r_max_ - q) * (r_max_ + q));
  std::vector<double> kinks;
  for (double r : nodes_)
    if (r > q && r < r_max_) kinks.push_back(std::sqrt((r - q) * (r + q)));
  // Five Gauss-Legendre points per piece: a piece spans at most 1/128 of the chord and W is a cubic in r on it.
  const QuadratureRule& g = gauss_legendre(5);
  auto density = [&](double t) { return w_(std::sqrt(q * q + t * t)); };
  auto integrate = [&](double a, double b) {
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    double v = 0.0;
    for (size_t k = 0; k < g.nodes.size(); ++k) v += g.weights[k] * density(mid + half * g.nodes[k]);
    return v * half;
  };
  ConditionalRow row;
  row.cdf.assign(cells + 1, 0.0);
  row.slope.assign(cells + 1, 0.0);
  size_t next_kink = 0;
  for (int k = 0; k < cells; ++k) {
    double a = len * k / cells;
    const double b = len * (k + 1) / cells;
    double cell = 0.0;
    while (next_kink < kinks.size() && kinks[next_kink] < b) {
      if (kinks[next_kink] > a) {
        cell += integrate(a, kinks[next_kink]);
        a = kinks[next_kink];
      }
      ++next_kink;
    }
    cell += integrate(a, b);
    row.cdf[k + 1] = row.cdf[k] + cell;
  }
  const double total = row.cdf[cells];
  if (!(total > 0.0)) {  // no density along this chord (never sampled): any law will do
    for (int k = 0; k <= cells; ++k) {
      row.cdf[k] = static_cast<double>(k) / cells;
      row.slope[k] = 1.0;
    }
    return row;
  }
  for (int k = 0; k <= cells; ++k) {
    row.cdf[k] /= total;
    row.slope[k] = len * density(len * k / cells) / total;
  }
  row.cdf[cells] = 1.0;
  // Fritsch-Carlson: slopes limited so that every cell's cubic is monotone.
  const double h = 1.0 / cells;
  for (int k = 0; k < cells; ++k) {
    const double secant = (row.cdf[k + 1] - row.cdf[k]) / h;
    if (!(secant > 0.0)) {
      row.slope[k] = row.slope[k + 1] = 0.0;
      continue;
    }
    const double a = row.slope[k] / secant, b = row.slope[k + 1] / secant;
    const double r2 = a * a + b * b;
    if (r2 > 9.0) {
      const double tau = 3.0 / std::sqrt(r2);
      row.slope[k] = tau * a * secant;
      row.slope[k + 1] = tau * b * secant;
    }
  }
  return row;
}

void RadialVisibleSlopes::build_conditional() {
  // The rows start at the nodes of the density: as q passes a node r_j from below, the point where the chord
  // crosses r_j leaves it, and the conditional law has a (r_j - q)^(3/2) term there. A cell is bisected until
  // the linear interpolation of its end rows misses the row at its midpoint by at most half of kRowTolerance
  // (every row computed is kept), down to widths of 1e-9 R.
  constexpr double kRowTolerance = 1e-5;
  constexpr size_t kMaxRows = 1 << 14;
  const double q_end = r_max_ * (1.0 - 0x1p-30);  // the last row just inside R, where the chord has a length
  std::vector<double> start;
  for (double r : nodes_)
    if (r < q_end) start.push_back(r);
  start.push_back(q_end);
  std::vector<std::pair<double, ConditionalRow>> rows;
  for (double q : start) rows.emplace_back(q, conditional_row(q));
  std::vector<std::pair<size_t, size_t>> todo;  // cells as indices into `rows`
  for (size_t i = 0; i + 1 < rows.size(); ++i) todo.emplace_back(i, i + 1);
  while (!todo.empty()) {
    const auto [a, b] = todo.back();
    todo.pop_back();
    const double qa = rows[a].first, qb = rows[b].first, mid = 0.5 * (qa + qb);
    ConditionalRow row = conditional_row(mid);
    double miss = 0.0;
    for (int k = 0; k <= kVCells; ++k)
      miss = std::max(miss, std::fabs(0.5 * (rows[a].second.cdf[k] + rows[b].second.cdf[k]) - row.cdf[k]));
    rows.emplace_back(mid, std::move(row));
    const size_t m = rows.size() - 1;
    if (miss > 0.5 * kRowTolerance && qb - qa > 1e-9 * r_max_ && rows.size() < kMaxRows) {
      todo.emplace_back(a, m);
      todo.emplace_back(m, b);
    }
  }
  std::sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  q_rows_.clear();
  rows_.clear();
  for (auto& [q, row] : rows) {
    q_rows_.push_back(q);
    rows_.push_back(std::move(row));
  }
}

// The cell of q among the rows and the position within it.
RadialVisibleSlopes::RowCell RadialVisibleSlopes::row_cell(double q) const {
  q = std::clamp(std::fabs(q), q_rows_.front(), q_rows_.back());
  size_t i = static_cast<size_t>(std::upper_bound(q_rows_.begin(), q_rows_.end(), q) - q_rows_.begin());
  i = std::clamp<size_t>(i, 1, q_rows_.size() - 1) - 1;
  return {i, (q - q_rows_[i]) / (q_rows_[i + 1] - q_rows_[i])};
}

double RadialVisibleSlopes::conditional_cdf(double q, double v) const {
  const RowCell c = row_cell(q);
  const double y = std::clamp(v, 0.0, 1.0) * kVCells;
  const int k = std::min(static_cast<int>(y), kVCells - 1);
  const double t = y - k, h = 1.0 / kVCells;
  auto row_value = [&](const ConditionalRow& r) {
    return hermite(r.cdf[k], r.cdf[k + 1], h * r.slope[k], h * r.slope[k + 1], t);
  };
  return (1.0 - c.f) * row_value(rows_[c.i]) + c.f * row_value(rows_[c.i + 1]);
}

double RadialVisibleSlopes::conditional_cdf_by_quadrature(double q, double v) const {
  // integral_0^{v L} W(sqrt(q^2 + t^2)) dt over the whole chord's integral, 20-point Gauss-Legendre between the
  // points where sqrt(q^2 + t^2) crosses a node.
  q = std::min(std::fabs(q), r_max_ * (1.0 - 0x1p-30));
  v = std::clamp(v, 0.0, 1.0);
  const double len = std::sqrt((r_max_ - q) * (r_max_ + q));
  const QuadratureRule& g = gauss_legendre(20);
  auto integral = [&](double b) {
    std::vector<double> cuts{0.0};
    for (double r : nodes_)
      if (r > q) {
        const double t = std::sqrt((r - q) * (r + q));
        if (t < b) cuts.push_back(t);
      }
    cuts.push_back(b);
    double sum = 0.0;
    for (size_t j = 0; j + 1 < cuts.size(); ++j) {
      const double half = 0.5 * (cuts[j + 1] - cuts[j]), mid = 0.5 * (cuts[j + 1] + cuts[j]);
      for (size_t m = 0; m < g.nodes.size(); ++m) {
        const double t = mid + half * g.nodes[m];
        sum += half * g.weights[m] * w_(std::sqrt(q * q + t * t));
      }
    }
    return sum;
  };
  const double chord = integral(len);
  if (!(chord > 0.0)) return v;
  return std::clamp(integral(v * len) / chord, 0.0, 1.0);
}

double RadialVisibleSlopes::measure_conditional_error() const {
  // 509 points of a Kronecker lattice in (q, v), none on a row or a v node, against quadrature.
  double worst = 0.0;
  for (int j = 1; j <= 509; ++j) {
    const double q = r_max_ * std::fmod(j * 0.6180339887498949, 1.0), v = std::fmod(j * 0.7548776662466927, 1.0);
    worst = std::max(worst, std::fabs(conditional_cdf(q, v) - conditional_cdf_by_quadrature(q, v)));
  }
  return worst;
}

// ---- sampling --------------------------------------------------------------------------------------------

// H(x) = (c - sigma x) P(X <= x) + sigma T(-x), without cancellation: for x >= 0, T(-x) = x + T(x) gives
// c - (c - sigma x) S(x) + sigma T(x); for x < 0, (c + sigma |x|) S(|x|) + sigma T(|x|) (S the survival function).
double RadialVisibleSlopes::unnormalised_q_law(double c, double sin_theta, double x) const {
  const double z = std::min(std::fabs(x), r_max_);
  const double s = z < r_max_ ? survival_(z) : 0.0, t = z < r_max_ ? tail_(z) : 0.0;
  if (x >= 0.0) return c - (c - sin_theta * x) * s + sin_theta * t;
  return (c + sin_theta * z) * s + sin_theta * t;
}

double RadialVisibleSlopes::q_cdf(Vec3 w, double x) const {
  const double sin_theta = std::sqrt(w.x * w.x + w.y * w.y), c = w.z;
  const double top = sin_theta > 0.0 ? std::min(c / sin_theta, r_max_) : r_max_;
  const double h_top = unnormalised_q_law(c, sin_theta, top);
  return std::clamp(unnormalised_q_law(c, sin_theta, std::clamp(x, -r_max_, top)) / h_top, 0.0, 1.0);
}

double RadialVisibleSlopes::sample_q(double c, double sin_theta, double u, double guess) const {
  const double top = sin_theta > 0.0 ? std::min(c / sin_theta, r_max_) : r_max_;
  const double target = u * unnormalised_q_law(c, sin_theta, top);
  auto f = [&](double x, double& d) {
    d = (c - sin_theta * x) * std::max(marginal_(std::fabs(x)), 0.0);
    return unnormalised_q_law(c, sin_theta, x) - target;
  };
  return solve_increasing(f, -r_max_, top, std::isnan(guess) ? 0.5 * (top - r_max_) : guess, kNewtonStep, kNewtonFloor);
}

double RadialVisibleSlopes::sample_v(double q, double u) const {
  const RowCell c = row_cell(q);
  const double f = c.f;
  const ConditionalRow &a = rows_[c.i], &b = rows_[c.i + 1];
  auto node = [&](int k) { return (1.0 - f) * a.cdf[k] + f * b.cdf[k]; };
  int lo = 0, hi = kVCells;  // node(lo) <= u < node(hi)
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (node(mid) <= u ? lo : hi) = mid;
  }
  const int k = lo;
  const double h = 1.0 / kVCells;
  auto g = [&](double t, double& d) {
    d = (1.0 - f) * hermite_slope(a.cdf[k], a.cdf[k + 1], h * a.slope[k], h * a.slope[k + 1], t) +
        f * hermite_slope(b.cdf[k], b.cdf[k + 1], h * b.slope[k], h * b.slope[k + 1], t);
    return (1.0 - f) * hermite(a.cdf[k], a.cdf[k + 1], h * a.slope[k], h * a.slope[k + 1], t) +
           f * hermite(b.cdf[k], b.cdf[k + 1], h * b.slope[k], h * b.slope[k + 1], t) - u;
  };
  const double n0 = node(k), n1 = node(k + 1);
  const double t0 = n1 > n0 ? (u - n0) / (n1 - n0) : 0.5;
  return (k + solve_increasing(g, 0.0, 1.0, t0, kNewtonStep, kNewtonFloor)) * h;
}

Slope RadialVisibleSlopes::sample(Vec3 w, double u1, double u2) const {
  const double sin_theta = std::sqrt(w.x * w.x + w.y * w.y), c = w.z;
  if (sin_theta > 0.0 ? !(c > -r_max_ * sin_theta) : !(c > 0.0)) return {};  // no facet faces w
  const double q = sample_q(c, sin_theta, u1, guess_q(c, sin_theta, u1));
  const double level = 2.0 * u2 - 1.0;  // the sign of p and, in its magnitude, the level of v
  const double len = std::sqrt(std::max(0.0, (r_max_ - q) * (r_max_ + q)));
  const double p = std::copysign(sample_v(q, std::fabs(level)) * len, level);
  const double cp = sin_theta > 0.0 ? w.x / sin_theta : 1.0, sp = sin_theta > 0.0 ? w.y / sin_theta : 0.0;
  return {cp * q - sp * p, sp * q + cp * p};
}

}  // namespace rb
