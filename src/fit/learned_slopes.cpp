#include "fit/learned_slopes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "integrate/rho_surf.h"
#include "model/embrechts.h"
#include "model/fresnel.h"
#include "model/geometry.h"
#include "model/smith_lambda_table.h"
#include "model/tabulated_slopes.h"

namespace rb {

std::vector<double> learned_knots(int k, double r_lo, double r_hi) {
  if (k < 6 || !(r_lo > 0.0) || !(r_hi > r_lo)) throw std::invalid_argument("learned_knots: K >= 6, 0 < r_lo < r_hi");
  std::vector<double> r{0.0};
  // r_1 .. r_{K-2} log-uniform with r_2 = r_lo and r_{K-2} = r_hi: the smallest slope a cell sees lies inside a
  // penalised interval, not in the plateau [0, r_1].
  const int logs = k - 2;
  const double delta = std::log(r_hi / r_lo) / (logs - 2);
  for (int j = 0; j < logs; ++j) r.push_back(r_lo * std::exp(delta * (j - 1)));
  r.push_back(r.back() * std::min(std::exp(delta), 2.0));  // W falls to 0 one log step further, or at 2 r_hi
  return r;
}

namespace {
// Bounds of x_j = ln a_j: a flat step (a = 1e-6) to a drop by e^-1e4; neither is a density a table asks for.
constexpr double kLogDecrementMin = -13.815510557964274;  // ln 1e-6
constexpr double kLogDecrementMax = 9.2103403719761836;   // ln 1e4
// Bounds of free steps x_j = a_j: a rise by e^2 per log step (a shoulder, not a spike) to a drop by e^-50 (the
// density is 0 there for every cell).
constexpr double kFreeStepMin = -2.0;
constexpr double kFreeStepMax = 50.0;
}  // namespace

LearnedSlopes::LearnedSlopes(std::vector<double> knots, double smoothness, DensitySteps steps)
    : knots_(std::move(knots)), smoothness_(smoothness), steps_(steps) {
  if (knots_.size() < 6) throw std::invalid_argument("LearnedSlopes: at least 6 knots");
  log_step_ = std::log(knots_[2] / knots_[1]);
}

double LearnedSlopes::lower(std::size_t) const {
  return steps_ == DensitySteps::free ? kFreeStepMin : kLogDecrementMin;
}
double LearnedSlopes::upper(std::size_t) const {
  return steps_ == DensitySteps::free ? kFreeStepMax : kLogDecrementMax;
}

double LearnedSlopes::coordinate_of_step(double a) const {
  if (steps_ == DensitySteps::free) return std::clamp(a, kFreeStepMin, kFreeStepMax);
  return std::clamp(std::log(std::max(a, 1e-300)), kLogDecrementMin + 1.0, kLogDecrementMax - 1.0);
}

std::vector<double> LearnedSlopes::values(const double* x) const {
  const std::size_t k = knots_.size();
  std::vector<double> w(k, 0.0);
  double log_w = 0.0;
  w[0] = 1.0;
  for (std::size_t j = 1; j + 1 < k; ++j) {
    log_w -= step_of(x[j - 1]);
    w[j] = std::exp(log_w);
  }
  w[k - 1] = 0.0;
  return w;
}

void LearnedSlopes::normalised(const double* x, std::vector<double>& w, std::vector<double>& d) const {
  w = values(x);
  d = pchip_slopes(knots_, w);
  // 2 pi int W r dr of the Hermite cubics, exactly: h int_0^1 H(t) (a + h t) dt with the moments of the basis.
  double mass = 0.0;
  for (std::size_t j = 0; j + 1 < knots_.size(); ++j) {
    const double a = knots_[j], h = knots_[j + 1] - a;
    const double m0 = w[j] / 2 + h * d[j] / 12 + w[j + 1] / 2 - h * d[j + 1] / 12;
    const double m1 = 3 * w[j] / 20 + h * d[j] / 30 + 7 * w[j + 1] / 20 - h * d[j + 1] / 20;
    mass += h * (a * m0 + h * m1);
  }
  const double norm = 1.0 / (2.0 * kPi * mass);
  for (double& v : w) v *= norm;
  for (double& v : d) v *= norm;
}

std::shared_ptr<const SlopeDistribution> LearnedSlopes::make(const double* x) const {
  return std::make_shared<TabulatedSlopes>(knots_, values(x));
}

double LearnedSlopes::alpha_sc_ref(const double* x) const {
  std::vector<double> w, d;
  normalised(x, w, d);
  return 0.25 * kPi * w[0];
}

FitSlopeModel::Report LearnedSlopes::reported(const double* x) const {
  const std::size_t m = size(), nv = knots_.size() - 1;  // w(r_0) .. w(r_{K-2}); w(r_{K-1}) = 0 is fixed
  Report rep;
  for (std::size_t j = 0; j < nv; ++j) {
    rep.names.push_back("w_" + std::to_string(j));
    rep.coordinate.push_back(static_cast<long>(j) - 1);
  }
  std::vector<double> w, d;
  normalised(x, w, d);
  rep.values.assign(w.begin(), w.begin() + static_cast<long>(nv));
  std::vector<double>& jacobian = rep.jacobian;
  jacobian.assign(nv * m, 0.0);
  std::vector<double> xp(x, x + m);
  for (std::size_t c = 0; c < m; ++c) {
    const double h = 1e-6;
    std::vector<double> wp, wm, dd;
    xp[c] = x[c] + h;
    normalised(xp.data(), wp, dd);
    xp[c] = x[c] - h;
    normalised(xp.data(), wm, dd);
    xp[c] = x[c];
    for (std::size_t j = 0; j < nv; ++j) jacobian[j * m + c] = (wp[j] - wm[j]) / (2 * h);
  }
  return rep;
}

std::vector<std::vector<double>> LearnedSlopes::prescan_axes() const {
  // One point: the Gaussian of s = 1.5 (the orchestrator starts from a fit instead, docs/fit.md).
  const std::vector<double> x = coordinates_of_function([](double r) { return std::exp(-2.25 * r * r); });
  std::vector<std::vector<double>> axes;
  for (double v : x) axes.push_back({v});
  return axes;
}

std::vector<double> LearnedSlopes::coordinates_of(const std::vector<double>& w) const {
  std::vector<double> x;
  for (std::size_t j = 1; j + 1 < knots_.size(); ++j) {
    const double prev = std::max(w[j - 1], 1e-300), cur = std::max(w[j], 1e-300);
    x.push_back(coordinate_of_step(std::log(prev / cur)));
  }
  return x;
}

std::size_t LearnedSlopes::penalty_count() const { return knots_.size() - 3; }

void LearnedSlopes::penalty(const double* x, double* residuals, double* jacobian) const {
  // Intervals m = 2 .. K-2 ([r_{m-1}, r_m]) are log-spaced, b_m = a_m / Delta with a_m = step_of(x_{m-1}); the plateau
  // [0, r_1] counts as one more log step (b_1 = a_1 / Delta), so that a spike of flat facets below every slope the
  // table sees costs what a kink would.
  const std::size_t np = penalty_count(), m_size = size();
  const double root = std::sqrt(smoothness_);
  if (jacobian) std::fill(jacobian, jacobian + np * m_size, 0.0);
  for (std::size_t p = 0; p < np; ++p) {
    const std::size_t m = p + 1;  // residual p: b_{m+1} - b_m, m + 1 <= K - 2
    const double b0 = step_of(x[m - 1]) / log_step_, b1 = step_of(x[m]) / log_step_;
    residuals[p] = root * (b1 - b0);
    if (jacobian) {
      jacobian[p * m_size + (m - 1)] = -root * (step_derivative(x[m - 1]) / log_step_);
      jacobian[p * m_size + m] = root * (step_derivative(x[m]) / log_step_);
    }
  }
}

namespace {

// The rule's template: what rough_albedo_nodes asks of a distribution (breaks at the knots, a cap at the last one, a
// slope scale of 1, i.e. rms slopes of road textures), nothing else. Its density is never used.
class RuleTemplate final : public SlopeDistribution {
 public:
  explicit RuleTemplate(std::vector<double> knots) : r_(std::move(knots)) {}
  double slope_pdf(double, double) const override { return 0.0; }
  double normal_pdf(Vec3) const override { return 0.0; }
  double normal_pdf_from_half(Vec3) const override { return 0.0; }
  Masking masking(Vec3 w) const override { return {std::clamp(w.z, 0.0, 1.0), 0.0}; }
  // Never sampled: the template only shapes a quadrature rule.
  Slope sample_visible_slope(Vec3, double, double, double) const override { return {}; }
  double energy_consistent_alpha_sc() const override { return 1.0; }
  bool is_isotropic() const override { return true; }
  std::string name() const override { return "rule_template"; }
  std::string description() const override { return "{}"; }
  double slope_scale() const override { return 1.0; }
  double slope_cap(double) const override { return r_.back(); }
  void radial_breaks(double g_max, std::vector<double>& out) const override {
    for (std::size_t j = 1; j < r_.size(); ++j)
      if (r_[j] < g_max) out.push_back(r_[j]);
  }

 private:
  std::vector<double> r_;
};

// The density at one radius as a combination of the samples and their slopes: W = c0 W_j + c1 d_j + c2 W_{j+1} +
// c3 d_{j+1} on interval j (j < 0: beyond the support).
struct DensityAt {
  int j = -1;
  double c[4] = {0, 0, 0, 0};
};

DensityAt density_at(const std::vector<double>& r, double g) {
  DensityAt out;
  if (!(g >= 0.0) || !(g < r.back())) return out;
  const std::size_t j = static_cast<std::size_t>(std::upper_bound(r.begin(), r.end(), g) - r.begin()) - 1;
  const double h = r[j + 1] - r[j], t = (g - r[j]) / h, t2 = t * t, t3 = t2 * t;
  out.j = static_cast<int>(j);
  out.c[0] = 2 * t3 - 3 * t2 + 1;
  out.c[1] = (t3 - 2 * t2 + t) * h;
  out.c[2] = -2 * t3 + 3 * t2;
  out.c[3] = (t3 - t2) * h;
  return out;
}

double density_value(const DensityAt& a, const double* w, const double* d) {
  if (a.j < 0) return 0.0;
  const std::size_t j = static_cast<std::size_t>(a.j);
  // As TabulatedSlopes::radial_pdf: the cubic, never below 0.
  return std::max(a.c[0] * w[j] + a.c[1] * d[j] + a.c[2] * w[j + 1] + a.c[3] * d[j + 1], 0.0);
}

// cos(theta) Lambda(theta) of the density as sum_j W_j V_j(theta) + d_j D_j(theta): Smith tables of the four
// Hermite basis functions of every interval (each of one sign, so that a table holds its magnitude).
class MaskingBasis {
 public:
  explicit MaskingBasis(const std::vector<double>& r) : r_(r) {
    for (std::size_t j = 0; j + 1 < r.size(); ++j) {
      const double a = r[j], b = r[j + 1], h = b - a;
      std::vector<double> nodes{0.0};
      if (a > 0.0) nodes.push_back(a);
      nodes.push_back(b);
      std::vector<double> breaks{std::atan(1.0 / b)};
      if (a > 0.0) breaks.push_back(std::atan(1.0 / a));
      for (int basis = 0; basis < 4; ++basis) {
        auto w = [a, b, h, basis](double x) {
          if (x < a || x > b) return 0.0;
          const double t = (x - a) / h, t2 = t * t, t3 = t2 * t;
          switch (basis) {
            case 0: return 2 * t3 - 3 * t2 + 1;  // value at a
            case 1: return t3 - 2 * t2 + t;      // slope at a (times h below)
            case 2: return -2 * t3 + 3 * t2;     // value at b
            default: return t2 - t3;             // minus the slope basis at b (>= 0)
          }
        };
        auto cos_lambda = [&nodes, w](double theta) {
          if (!(theta > 0.0)) return 0.0;
          theta = std::min(theta, 0.5 * kPi);
          const double st = std::sin(theta), ct = theta == 0.5 * kPi ? 0.0 : std::cos(theta);
          return st * smith_tail_from_radial(w, nodes, ct / st);
        };
        // The tolerance relative to the function's own largest value (at grazing): a basis function is not
        // normalised, and its scale is that of its interval.
        tables_.emplace_back(cos_lambda, 1e-12 * std::max(cos_lambda(0.5 * kPi), 1e-300), breaks);
      }
    }
  }

  // The row of weights of (W_0 .. W_{K-1}, d_0 .. d_{K-1}) for cos(theta).
  std::vector<double> row(double cos_theta) const {
    const std::size_t k = r_.size();
    std::vector<double> out(2 * k, 0.0);
    const double c = std::clamp(cos_theta, 0.0, 1.0);
    if (c == 1.0) return out;
    const double theta = c == 0.0 ? 0.5 * kPi : std::acos(c);
    const double sn = std::sin(theta), mu = c == 0.0 ? 0.0 : c / sn;
    for (std::size_t j = 0; j + 1 < k; ++j) {
      if (r_[j + 1] <= mu) continue;  // the interval lies below cot(theta): no contribution
      const double h = r_[j + 1] - r_[j];
      out[j] += tables_[4 * j].cos_lambda(theta);
      out[k + j] += h * tables_[4 * j + 1].cos_lambda(theta);
      out[j + 1] += tables_[4 * j + 2].cos_lambda(theta);
      out[k + j + 1] -= h * tables_[4 * j + 3].cos_lambda(theta);
    }
    return out;
  }

 private:
  std::vector<double> r_;
  std::vector<SmithLambdaTable> tables_;
};

// One node of an albedo rule with everything that does not depend on the parameters.
struct AlbedoNode {
  double weight, cos_delta, proj, cos_o, k_phi;
  DensityAt density;
  std::size_t mask;   // row of the masking basis of its outgoing direction
  std::size_t index;  // its place among all nodes (the Fresnel factors of one n)
};

// The fast terms of a learned density (header): geometry and bases once, dot products per evaluation.
class LearnedTermsEvaluator final : public FitTermsEvaluator {
 public:
  LearnedTermsEvaluator(const LearnedSlopes& slopes, const FitGeometry& g) : slopes_(slopes), g_(g) {
    const std::vector<double> r = slopes.knots();
    k_ = r.size();
    const MaskingBasis basis(r);
    auto mask_row = [&](double cos_theta) {
      const std::vector<double> row = basis.row(cos_theta);
      // The samples below cot(theta) do not contribute: the row starts at the first that does.
      std::size_t first = 0;
      while (first < k_ && row[first] == 0.0 && row[k_ + first] == 0.0) ++first;
      mask_first_.push_back(first);
      mask_rows_.insert(mask_rows_.end(), row.begin(), row.end());
      mask_cos_.push_back(std::clamp(cos_theta, 0.0, 1.0));
      return mask_cos_.size() - 1;
    };
    for (const Vec3& w : g.observer) observer_mask_.push_back(mask_row(w.z));
    std::vector<std::size_t> row_mask(g.row_theta.size(), kNone);
    for (const FitCell& c : g.cells) {
      const Vec3 w_o = g.observer[c.table];
      const Vec3 h = c.w_i + w_o;
      CellGeometry cg;
      if (row_mask[c.row] == kNone) row_mask[c.row] = mask_row(c.w_i.z);  // masking depends on cos(theta) alone
      cg.mask_i = row_mask[c.row];
      const double t2 = (h.x * h.x + h.y * h.y) / (h.z * h.z);
      cg.density = t2 < r.back() * r.back() ? density_at(r, std::sqrt(t2)) : DensityAt{};
      cg.jacobian = (1.0 + t2) * (1.0 + t2);
      cg.cos_delta = 0.5 * std::sqrt(dot(h, h));
      cg.k_phi = k_factor_eq4(model_cos_phi(c.w_i, w_o));
      cells_.push_back(cg);
    }
    // Albedo rules: at the Chebyshev nodes (or the used rows), then at the observers.
    std::vector<double> angles;
    if (g.cheb_cos.empty()) {
      for (std::size_t i = 0; i < g.row_theta.size(); ++i)
        if (g.row_used[i]) angles.push_back(g.row_theta[i]);
    } else {
      for (double c : g.cheb_cos) angles.push_back(std::acos(c));
    }
    angles.insert(angles.end(), g.observer_theta.begin(), g.observer_theta.end());
    const EmbrechtsModel rule_model(SurfaceParams{}, std::make_shared<RuleTemplate>(r));
    RoughAlbedoOptions opt;
    opt.tolerance = g.albedo_tolerance;
    const bool coarse = g.albedo_tolerance >= 1e-4;
    opt.psi_order = coarse ? 4 : 12;
    opt.radial_order = coarse ? 3 : 8;
    for (double theta : angles) {
      AlbedoRule rule;
      const double c1 = theta == 0.5 * kPi ? 0.0 : std::cos(theta), s1 = std::sin(theta);
      const Vec3 w_i{s1, 0.0, c1};
      rule.mask_i = mask_row(c1);
      for (const SlopeNode& nd : rough_albedo_nodes(rule_model, theta, opt)) {
        // The geometry of EmbrechtsModel::rough_albedo_integrand.
        const double n2 = 1.0 + nd.gx * nd.gx + nd.gy * nd.gy;
        const double proj = w_i.z - (nd.gx * w_i.x + nd.gy * w_i.y);
        if (!(proj > 0.0) || nd.weight == 0.0) continue;
        const double inv_len = 1.0 / std::sqrt(n2);
        const Vec3 m{-nd.gx * inv_len, -nd.gy * inv_len, inv_len};
        const Vec3 w_o = reflect(w_i, m);
        if (!(w_o.z > 0.0)) continue;
        const DensityAt dens = density_at(r, std::sqrt(nd.gx * nd.gx + nd.gy * nd.gy));
        if (dens.j < 0) continue;
        AlbedoNode node;
        node.weight = nd.weight;
        node.cos_delta = proj * inv_len;
        node.proj = proj;
        node.cos_o = std::min(w_o.z, 1.0);
        node.k_phi = k_factor_eq4(model_cos_phi(w_i, w_o));
        node.density = dens;
        node.mask = mask_row(node.cos_o);
        node.index = node_cos_delta_.size();
        node_cos_delta_.push_back(node.cos_delta);
        rule.nodes.push_back(node);
      }
      rules_.push_back(std::move(rule));
    }
  }

  FitTerms terms(double n, const double* x) const override {
    std::vector<double> w, d;
    slopes_.normalised(x, w, d);
    std::vector<double> p(w);
    p.insert(p.end(), d.begin(), d.end());
    // cos(theta) Lambda of every direction: sum_j W_j V_j + d_j D_j (two independent sums).
    const std::size_t nm = mask_cos_.size(), width = 2 * k_;
    std::vector<Masking> mask(nm);
    for (std::size_t i = 0; i < nm; ++i) {
      const double* row = &mask_rows_[i * width];
      const std::size_t first = mask_first_[i];
      double sw = 0.0, sd = 0.0;
      for (std::size_t j = first; j < k_; ++j) {
        sw += row[j] * w[j];
        sd += row[k_ + j] * d[j];
      }
      mask[i] = {mask_cos_[i], std::max(sw + sd, 0.0)};
    }
    const RefractiveIndex ior{n, 0.0};
    const std::shared_ptr<const std::vector<double>> node_fresnel = fresnel_of_nodes(n);
    const ShadowingCombination comb = g_.shadowing;
    FitTerms t;
    t.rough.resize(cells_.size());
    for (std::size_t k = 0; k < cells_.size(); ++k) {
      const CellGeometry& c = cells_[k];
      const double dens = density_value(c.density, w.data(), d.data()) * c.jacobian;
      if (dens == 0.0) {
        t.rough[k] = 0.0;
        continue;
      }
      const double g = shadowing_over_cos_pair(mask[c.mask_i], mask[observer_mask_[g_.cells[k].table]], c.k_phi, comb);
      t.rough[k] = fresnel(c.cos_delta, ior) * g * dens * 0.25 * g_.cells[k].cos3;
    }
    std::vector<double> albedo(rules_.size());
    const double* fr = node_fresnel->data();
    for (std::size_t a = 0; a < rules_.size(); ++a) {
      const AlbedoRule& rule = rules_[a];
      const Masking& m_i = mask[rule.mask_i];
      double sum = 0.0;
      for (const AlbedoNode& nd : rule.nodes) {
        const double dens = density_value(nd.density, w.data(), d.data());
        const Masking& m_o = mask[nd.mask];
        const double g_over_cos1 = shadowing_over_cos_pair(m_i, m_o, nd.k_phi, comb) * m_o.cos_theta;
        sum += nd.weight * dens * fr[nd.index] * g_over_cos1 * nd.proj;
      }
      albedo[a] = sum;
    }
    const std::size_t n_obs = g_.observer.size(), n_rows = rules_.size() - n_obs;
    const std::vector<double> at_rows(albedo.begin(), albedo.begin() + static_cast<long>(n_rows));
    if (g_.cheb_cos.empty()) {
      t.albedo_row.assign(g_.row_theta.size(), 0.0);
      std::size_t q = 0;
      for (std::size_t i = 0; i < g_.row_theta.size(); ++i)
        if (g_.row_used[i]) t.albedo_row[i] = at_rows[q++];
    } else {
      interpolate_albedo_rows(g_, at_rows, t.albedo_row);
    }
    t.albedo_obs.assign(albedo.begin() + static_cast<long>(n_rows), albedo.end());
    return t;
  }

 private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  struct CellGeometry {
    std::size_t mask_i = 0;
    DensityAt density;
    double jacobian = 1, cos_delta = 1, k_phi = 1;
  };
  struct AlbedoRule {
    std::size_t mask_i = 0;
    std::vector<AlbedoNode> nodes;
  };
  // rho_s(delta_i) of every node for the index n: the finite differences of the slope coordinates share one n, so
  // the last two are kept (thread-safe).
  std::shared_ptr<const std::vector<double>> fresnel_of_nodes(double n) const {
    {
      std::lock_guard<std::mutex> lock(fresnel_mutex_);
      for (const auto& [key, values] : fresnel_cache_)
        if (key == n && values) return values;
    }
    auto values = std::make_shared<std::vector<double>>(node_cos_delta_.size());
    const RefractiveIndex ior{n, 0.0};
    for (std::size_t i = 0; i < node_cos_delta_.size(); ++i) (*values)[i] = fresnel(node_cos_delta_[i], ior);
    std::lock_guard<std::mutex> lock(fresnel_mutex_);
    fresnel_cache_[fresnel_next_] = {n, values};
    fresnel_next_ = 1 - fresnel_next_;
    return values;
  }

  const LearnedSlopes& slopes_;
  const FitGeometry& g_;
  std::size_t k_ = 0;
  std::vector<double> mask_rows_, mask_cos_, node_cos_delta_;
  std::vector<std::size_t> mask_first_;
  mutable std::mutex fresnel_mutex_;
  mutable std::pair<double, std::shared_ptr<const std::vector<double>>> fresnel_cache_[2];
  mutable int fresnel_next_ = 0;
  std::vector<std::size_t> observer_mask_;
  std::vector<CellGeometry> cells_;
  std::vector<AlbedoRule> rules_;
};

}  // namespace

std::unique_ptr<FitTermsEvaluator> LearnedSlopes::evaluator(const FitGeometry& geometry) const {
  return std::make_unique<LearnedTermsEvaluator>(*this, geometry);
}

}  // namespace rb
