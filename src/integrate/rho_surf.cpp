#include "integrate/rho_surf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "integrate/quadrature.h"
#include "integrate/rough_albedo_gaussian_kernel.h"
#include "model/polynomial_rules.h"
#include "model/geometry.h"
#include "parallel/shared_map.h"
#include "parallel/threads.h"

namespace rb {

namespace {

// Radial Gauss-Legendre order for a tolerance: the pieces are smooth, so the rule converges geometrically.
int radial_order(double tolerance) {
  const double digits = -std::log10(std::max(tolerance, 1e-14));
  return std::clamp(static_cast<int>(std::ceil(1.0 + digits)), 6, 20);
}

// The incidence of one albedo integral. Isotropic slopes are integrated in the plane xz whatever phi1; at normal
// incidence there is no azimuth either, so tables at different azimuths agree exactly there.
struct Incidence {
  double c1 = 1.0, s1 = 0.0;  // cos and sin of theta1 (c1 exactly 0 at 90 deg)
  double cf = 1.0, sf = 0.0;  // cos and sin of the azimuth of the plane of incidence, surface frame
  Vec3 w_i;
  Masking m_i;
};

Incidence incidence(const SlopeDistribution& slopes, double theta1, double phi1) {
  Incidence in;
  in.c1 = (theta1 == 0.5 * kPi) ? 0.0 : std::cos(theta1);
  in.s1 = std::sin(theta1);
  const bool no_azimuth = slopes.is_isotropic() || in.s1 == 0.0;
  in.cf = no_azimuth ? 1.0 : std::cos(phi1);
  in.sf = no_azimuth ? 0.0 : std::sin(phi1);
  in.w_i = {in.s1 * in.cf, in.s1 * in.sf, in.c1};
  in.m_i = slopes.masking(in.w_i);
  return in;
}

// The radial range of slope space and the caps on its break-point ladders (docs/numerics.md, "rho_surf quadrature").
struct RadialScale {
  double s = 1.0;                   // the inverse slope scale (the Gaussian's own s)
  double g_cap = 0.0;               // slopes beyond carry a probability below 1e-3 tolerance
  std::vector<double> dist_breaks;  // the distribution's own break points, ascending
  std::size_t geometric_limit = 0, dist_limit = 0, zenith_limit = 0;
};

RadialScale radial_scale(const SlopeDistribution& slopes, const std::optional<GaussianSlopeForm>& form,
                         double tolerance) {
  RadialScale r;
  const bool gaussian = form && !form->oriented;  // the isotropic family keeps its measured ladders
  r.s = gaussian ? form->s_x : 1.0 / slopes.slope_scale();
  const double u_cap = std::sqrt(std::log(1e3 / tolerance)) + 0.5;
  r.g_cap = gaussian ? u_cap / r.s : slopes.slope_cap(1e-3 * tolerance) + 0.5 / r.s;
  slopes.radial_breaks(r.g_cap, r.dist_breaks);
  std::sort(r.dist_breaks.begin(), r.dist_breaks.end());
  // Heavy tails need the geometric ladder all the way to g_cap.
  r.geometric_limit = gaussian ? 12 : 80;
  r.dist_limit = gaussian ? 18 : 80 + r.dist_breaks.size();
  r.zenith_limit = gaussian ? 26 : r.dist_limit + 40;
  return r;
}

// The texture frame of the anisotropic Gaussian and the quadratic form Q(w) = w_u^2 / s_x^2 + w_v^2 / s_y^2 at
// w_i, for the kinks of min(C1, C2) (on = false for every other distribution).
struct TextureFrame {
  bool on = false;
  double c0 = 1.0, s0 = 0.0, inv_sx2 = 0.0, inv_sy2 = 0.0;
  double wi_u = 0.0, wi_v = 0.0, q_ii = 0.0;
};

TextureFrame texture_frame(bool isotropic, const std::optional<GaussianSlopeForm>& form, Vec3 w_i) {
  TextureFrame t;
  t.on = !isotropic && form && form->oriented;
  t.c0 = t.on ? std::cos(form->orientation) : 1.0;
  t.s0 = t.on ? std::sin(form->orientation) : 0.0;
  t.inv_sx2 = t.on ? 1.0 / (form->s_x * form->s_x) : 0.0;
  t.inv_sy2 = t.on ? 1.0 / (form->s_y * form->s_y) : 0.0;
  t.wi_u = t.c0 * w_i.x + t.s0 * w_i.y;
  t.wi_v = -t.s0 * w_i.x + t.c0 * w_i.y;
  t.q_ii = t.wi_u * t.wi_u * t.inv_sx2 + t.wi_v * t.wi_v * t.inv_sy2;
  return t;
}

// One ray gamma = g e of slope space at angle psi from the plane of incidence.
struct Ray {
  double cp = 1.0, sp = 0.0;  // cos and sin of psi
  double ex = 1.0, ey = 0.0;  // e in the surface frame
  double p = 0.0;             // sin(theta1) cos(psi)
  double g_end = 0.0;         // min(g_plus, g_cap): g_plus is where the mirror direction reaches the horizon
};

Ray ray_at(const Incidence& in, double psi, double g_cap) {
  Ray r;
  r.cp = std::cos(psi);
  r.sp = std::sin(psi);
  r.ex = r.cp * in.cf - r.sp * in.sf;
  r.ey = r.cp * in.sf + r.sp * in.cf;
  r.p = in.s1 * r.cp;
  // g_plus = (sqrt(p^2 + cos1^2) - p) / cos1, written without cancellation.
  const double p = r.p, c1 = in.c1;
  double g_plus;
  if (p > 0.0) g_plus = c1 / (std::sqrt(p * p + c1 * c1) + p);
  else if (c1 > 0.0) g_plus = (std::sqrt(p * p + c1 * c1) - p) / c1;
  else g_plus = std::numeric_limits<double>::infinity();
  r.g_end = std::min(g_plus, g_cap);
  return r;
}

// The anisotropic Gaussian's kinks of min(C1, C2) on the ray: the roots in (0, g_end) of the quadratic
//   H(g) = cos1^2 (q_ie - b q_ee) g^2 + cos1 (Q_i + cos1^2 q_ee) g + (b Q_i + cos1^2 q_ie)
// (b = e . w_i_xy, q the bilinear form of Q; docs/numerics.md, "rho_surf quadrature").
void add_anisotropic_kinks(const TextureFrame& t, const Incidence& in, const Ray& ray, std::vector<double>& breaks) {
  const double c1 = in.c1;
  const double eu = t.c0 * ray.ex + t.s0 * ray.ey, ev = -t.s0 * ray.ex + t.c0 * ray.ey;
  const double b = ray.ex * in.w_i.x + ray.ey * in.w_i.y;
  const double q_ee = eu * eu * t.inv_sx2 + ev * ev * t.inv_sy2;
  const double q_ie = t.wi_u * eu * t.inv_sx2 + t.wi_v * ev * t.inv_sy2;
  const double qa = c1 * c1 * (q_ie - b * q_ee), qb = c1 * (t.q_ii + c1 * c1 * q_ee), qc = b * t.q_ii + c1 * c1 * q_ie;
  auto add_root = [&](double g) {
    if (g > 0.0 && g < ray.g_end) breaks.push_back(g);
  };
  if (std::abs(qa) <= 1e-14 * (std::abs(qb) + std::abs(qc))) {
    if (qb != 0.0) add_root(-qc / qb);
  } else {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc >= 0.0) {
      // Cancellation-free pair of roots.
      const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
      if (q != 0.0) add_root(qc / q);
      add_root(q / qa);
    }
  }
}

// Near the facet that sends w_o to the zenith, slope (-tan(theta1/2), 0), C(theta2) of a very rough surface
// changes over a slope range ~ s: rays passing within 4 s of it get a ladder of widths s/4, s/2, s, ... around
// their point of closest approach.
void add_zenith_ladder(const Incidence& in, const Ray& ray, double s, std::size_t limit, std::vector<double>& breaks) {
  const double g_zenith = in.s1 / (1.0 + in.c1);  // tan(theta1 / 2)
  const double along = -g_zenith * ray.cp;        // projection of the zenith facet on this ray
  const double across = g_zenith * std::abs(ray.sp);
  if (!(s < 2.0 && across < 4.0 * s)) return;
  const double g_end = ray.g_end;
  const double centre = std::max(0.0, along);
  if (centre > 0.0 && centre < g_end) breaks.push_back(centre);
  for (double d = 0.25 * s; d < g_end && breaks.size() < limit; d *= 2.0) {
    if (centre + d < g_end) breaks.push_back(centre + d);
    if (centre - d > 0.0) breaks.push_back(centre - d);
  }
}

// The break points of the radial rule on one ray, ascending from 0 to g_end: a geometric ladder 1/2, 1, 2, ...
// (short pieces next to the poles g = +-i of the slope-space Jacobian), the distribution's own breaks, the kinks
// of min(C1, C2) (isotropic: theta2 = theta1 at g = -p / cos1) and the zenith ladder. The order of the pushes
// matters: the caps count the breaks so far.
void radial_breaks(const Incidence& in, const RadialScale& scale, const TextureFrame& frame, const Ray& ray,
                   std::vector<double>& breaks) {
  const double g_end = ray.g_end;
  breaks.clear();
  breaks.push_back(0.0);
  for (double g = 0.5; g < g_end && breaks.size() < scale.geometric_limit; g *= 2.0) breaks.push_back(g);
  const std::vector<double>& dist = scale.dist_breaks;
  for (std::size_t k = 0; k < dist.size() && dist[k] < g_end && breaks.size() < scale.dist_limit; ++k)
    breaks.push_back(dist[k]);
  if (frame.on && in.c1 > 0.0) {
    add_anisotropic_kinks(frame, in, ray, breaks);
  } else if (ray.p < 0.0 && in.c1 > 0.0) {
    const double g_kink = -ray.p / in.c1;
    if (g_kink < g_end) breaks.push_back(g_kink);
  }
  add_zenith_ladder(in, ray, scale.s, scale.zenith_limit, breaks);
  breaks.push_back(g_end);
  std::sort(breaks.begin(), breaks.end());
}

// Scratch space of the vectorised path, reused from ray to ray.
struct NodeBuffers {
  std::vector<double> g, weight, value;
};

// The radial integral of one ray with every node in one batch of the Gaussian kernel.
double radial_sum_vectorised(const GaussianAlbedoKernel& kernel, const QuadratureRule& gl,
                             const std::vector<double>& breaks, const Ray& ray, NodeBuffers& nodes,
                             std::size_t* node_count) {
  const int pieces = static_cast<int>(breaks.size()) - 1;
  const size_t order = gl.nodes.size();
  nodes.g.resize(pieces * order);
  nodes.weight.resize(pieces * order);
  nodes.value.resize(pieces * order);
  for (int k = 0; k < pieces; ++k) {
    const double a = breaks[k], b = breaks[k + 1];
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    for (size_t j = 0; j < order; ++j) {
      const double g = mid + half * gl.nodes[j];
      nodes.g[k * order + j] = g;
      nodes.weight[k * order + j] = gl.weights[j] * half * g;
    }
  }
  gaussian_albedo_integrand(kernel, ray.ex, ray.ey, nodes.g.data(), nodes.g.size(), nodes.value.data());
  // Four partial sums in a fixed pattern: a vectorised reduction would pick its order from the compiler's flags,
  // and the result must not depend on them (an -O1 sanitizer build reproduces the shipped tables bit for bit).
  const double* wt = nodes.weight.data();
  const double* val = nodes.value.data();
  const size_t count = nodes.g.size();
  double part[4] = {0.0, 0.0, 0.0, 0.0};
  size_t j = 0;
  for (; j + 4 <= count; j += 4)
    for (size_t l = 0; l < 4; ++l) part[l] += wt[j + l] * val[j + l];
  for (size_t l = 0; j < count; ++j, ++l) part[l] += wt[j] * val[j];
  if (node_count) *node_count += count;
  return (part[0] + part[1]) + (part[2] + part[3]);
}

// The radial integral of one ray node by node with EmbrechtsModel::rough_albedo_integrand (any distribution).
double radial_sum_general(const EmbrechtsModel& model, const Incidence& in, const QuadratureRule& gl,
                          const std::vector<double>& breaks, const Ray& ray, std::size_t* node_count) {
  const SlopeDistribution& slopes = model.slopes();
  const int pieces = static_cast<int>(breaks.size()) - 1;
  if (node_count) *node_count += static_cast<size_t>(pieces) * gl.nodes.size();
  double sum = 0.0;
  for (int k = 0; k < pieces; ++k) {
    const double a = breaks[k], b = breaks[k + 1];
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    double piece = 0.0;
    for (size_t j = 0; j < gl.nodes.size(); ++j) {
      const double g = mid + half * gl.nodes[j];
      const double gx = g * ray.ex, gy = g * ray.ey;
      const double w = slopes.slope_pdf(gx, gy);
      if (w == 0.0) continue;
      piece += gl.weights[j] * w * model.rough_albedo_integrand(in.w_i, in.m_i, gx, gy) * g;
    }
    sum += piece * half;
  }
  return sum;
}

// The break points of the azimuth psi: [0, pi] for isotropic slopes (symmetric about the plane of incidence),
// mirrored onto [0, 2 pi] otherwise, split where the radial limits switch branch,
//   g_plus(psi) = g_cap  <=>  p = cos1 (1 - g_cap^2) / (2 g_cap),   g_kink(psi) = g_cap  <=>  p = -cos1 g_cap,
// at psi = pi/2 (p changes sign) and, near grazing incidence, on a ladder p = +-cos1 4^k around it.
std::vector<double> azimuth_breaks(const Incidence& in, double g_cap, bool isotropic) {
  const double c1 = in.c1, s1 = in.s1;
  std::vector<double> psi_breaks = {0.0, 0.5 * kPi, kPi};
  if (s1 > 0.0) {
    auto add_p = [&](double p_at) {
      const double cpsi = p_at / s1;
      if (cpsi > -1.0 && cpsi < 1.0) psi_breaks.push_back(std::acos(cpsi));
    };
    add_p(c1 * (1.0 - g_cap * g_cap) / (2.0 * g_cap));
    add_p(-c1 * g_cap);
    if (c1 > 0.0 && c1 < 0.5 * s1) {
      for (double p_at = 0.25 * c1; p_at < s1; p_at *= 4.0) {
        add_p(p_at);
        add_p(-p_at);
      }
    }
  }
  if (!isotropic) {
    const size_t n = psi_breaks.size();
    for (size_t k = 0; k < n; ++k) psi_breaks.push_back(2.0 * kPi - psi_breaks[k]);
  }
  std::sort(psi_breaks.begin(), psi_breaks.end());
  return psi_breaks;
}

// Points of the fixed azimuth rule per piece, or -1 for adaptive Gauss-Kronrod (RoughAlbedoOptions::psi_order).
// Anisotropic slopes always take the adaptive rule: their kinks move along the rays as psi turns.
int azimuth_order(const RoughAlbedoOptions& options, bool isotropic) {
  int psi_order = options.psi_order != 0 ? options.psi_order
                  : options.tolerance >= 1e-7 ? 10 : options.tolerance >= 1e-8 ? 12 : -1;
  if (!isotropic && options.psi_order == 0) psi_order = -1;
  return psi_order;
}

}  // namespace

double rough_albedo(const EmbrechtsModel& model, double theta1, const RoughAlbedoOptions& options) {
  return rough_albedo(model, theta1, 0.0, options);
}

double rough_albedo(const EmbrechtsModel& model, Vec3 w_i, const RoughAlbedoOptions& options) {
  return rough_albedo(model, std::atan2(std::hypot(w_i.x, w_i.y), w_i.z), std::atan2(w_i.y, w_i.x), options);
}

double rough_albedo(const EmbrechtsModel& model, double theta1, double phi1, const RoughAlbedoOptions& options) {
  if (model.rough_amplitude() == 0.0) return 0.0;
  theta1 = std::clamp(theta1, 0.0, 0.5 * kPi);
  const SlopeDistribution& slopes = model.slopes();
  const bool isotropic = slopes.is_isotropic();
  const Incidence in = incidence(slopes, theta1, phi1);
  const std::optional<GaussianSlopeForm> form = slopes.gaussian_form();
  const RadialScale scale = radial_scale(slopes, form, options.tolerance);
  const TextureFrame frame = texture_frame(isotropic, form, in.w_i);

  const QuadratureRule& gl =
      gauss_legendre(options.radial_order > 0 ? options.radial_order : radial_order(options.tolerance));
  const std::optional<GaussianAlbedoKernel> kernel =
      options.force_general ? std::nullopt : gaussian_albedo_kernel(model, in.w_i);
  NodeBuffers nodes;
  std::vector<double> breaks;
  breaks.reserve(scale.zenith_limit + 8);
  // The radial integral along slope direction psi (from the plane of incidence).
  auto radial = [&](double psi) {
    const Ray ray = ray_at(in, psi, scale.g_cap);
    radial_breaks(in, scale, frame, ray, breaks);
    return kernel ? radial_sum_vectorised(*kernel, gl, breaks, ray, nodes, options.node_count)
                  : radial_sum_general(model, in, gl, breaks, ray, options.node_count);
  };

  const std::vector<double> psi_breaks = azimuth_breaks(in, scale.g_cap, isotropic);
  const int psi_order = azimuth_order(options, isotropic);
  const QuadratureRule& psi_rule = gauss_legendre(std::max(psi_order, 1));
  double value = 0.0;
  for (size_t k = 0; k + 1 < psi_breaks.size(); ++k) {
    const double a = psi_breaks[k], b = psi_breaks[k + 1];
    if (b - a < 1e-15) continue;
    if (psi_order > 0) {
      double v = 0.0;
      for (size_t j = 0; j < psi_rule.nodes.size(); ++j)
        v += psi_rule.weights[j] * radial(0.5 * (a + b) + 0.5 * (b - a) * psi_rule.nodes[j]);
      value += v * 0.5 * (b - a);
    } else {
      value += integrate_adaptive(radial, a, b, 1e-5 * options.tolerance, options.tolerance);
    }
  }
  return isotropic ? 2.0 * value : value;
}

std::vector<SlopeNode> rough_albedo_nodes(const EmbrechtsModel& model, double theta1, const RoughAlbedoOptions& options) {
  const SlopeDistribution& slopes = model.slopes();
  if (!slopes.is_isotropic() || options.psi_order <= 0 || options.radial_order <= 0)
    throw std::invalid_argument("rough_albedo_nodes: isotropic slopes and a fixed rule (psi_order, radial_order > 0)");
  theta1 = std::clamp(theta1, 0.0, 0.5 * kPi);
  const Incidence in = incidence(slopes, theta1, 0.0);
  const std::optional<GaussianSlopeForm> form = slopes.gaussian_form();
  const RadialScale scale = radial_scale(slopes, form, options.tolerance);
  const TextureFrame frame = texture_frame(true, form, in.w_i);
  const QuadratureRule& gl = gauss_legendre(options.radial_order);
  const QuadratureRule& psi_rule = gauss_legendre(options.psi_order);
  std::vector<SlopeNode> nodes;
  std::vector<double> breaks;
  // The same rule as rough_albedo's: psi pieces, radial pieces per ray, the factor 2 of the mirrored half.
  const std::vector<double> psi_breaks = azimuth_breaks(in, scale.g_cap, true);
  for (size_t k = 0; k + 1 < psi_breaks.size(); ++k) {
    const double a = psi_breaks[k], b = psi_breaks[k + 1];
    if (b - a < 1e-15) continue;
    for (size_t j = 0; j < psi_rule.nodes.size(); ++j) {
      const double psi_weight = 2.0 * psi_rule.weights[j] * 0.5 * (b - a);
      const Ray ray = ray_at(in, 0.5 * (a + b) + 0.5 * (b - a) * psi_rule.nodes[j], scale.g_cap);
      radial_breaks(in, scale, frame, ray, breaks);
      for (size_t piece = 0; piece + 1 < breaks.size(); ++piece) {
        const double lo = breaks[piece], hi = breaks[piece + 1];
        const double half = 0.5 * (hi - lo), mid = 0.5 * (lo + hi);
        for (size_t l = 0; l < gl.nodes.size(); ++l) {
          const double g = mid + half * gl.nodes[l];
          nodes.push_back({g * ray.ex, g * ray.ey, psi_weight * half * gl.weights[l] * g});
        }
      }
    }
  }
  return nodes;
}


// The 2D table of anisotropic slopes (rho_surf.h): per band of theta, theta tables at equispaced incidence
// azimuths, their number M doubled until the interpolant agrees with check tables at midpoints. Every stage of
// every band is computed in one batch (build_panels_batch). Design: docs/numerics.md, "rho_surf cache".
class RhoSurfTable::AzimuthRefinement {
 public:
  AzimuthRefinement(RhoSurfTable& table, const EmbrechtsModel& model) : table_(table), model_(model) {
    opt_2d_.tolerance = kQuadratureFraction2D * table.tolerance_;
    const std::optional<GaussianSlopeForm> form = model.slopes().gaussian_form();
    mirror_ = form && form->oriented;
    phi0_ = mirror_ ? form->orientation : 0.0;
    range_ = mirror_ ? 0.5 * kPi : kPi;
  }

  // The first sets, then rounds of checks and doubling until every band is done; the result goes to the table.
  void run() {
    compute_first_sets();
    for (;;) {
      const std::vector<Request> checks = check_requests();
      if (checks.empty()) break;
      compute(checks);
      compute(judge_checks());
      double_sets();
    }
    for (Band& band : bands_) {
      table_.azimuth_error_ = std::max(table_.azimuth_error_, band.error);
      table_.azimuth_bands_.push_back({deg_to_rad(band.hi_deg), std::move(band.set)});
    }
  }

 private:
  using AzimuthTables = std::vector<std::pair<double, std::vector<Panel>>>;  // (a or phi, theta table)
  // A band of theta with its own azimuth count: the bands are initial theta panels, so its theta tables are what
  // a table over [0, 90] would hold there.
  struct Band {
    Band(double lo, double hi) : lo_deg(lo), hi_deg(hi) {}
    double lo_deg, hi_deg;
    int m = 8;
    AzimuthTables computed;  // integrated azimuths a
    AzimuthTables set;       // the full set over one period (mirrored for the Gaussian)
    std::vector<int> check_js;
    AzimuthTables checks;
    double error = 0.0;
    bool done = false;
  };
  // Tables at the azimuths j range / m, j in js, for one band, stored into `into`.
  struct Request {
    Band* band;
    int m;
    std::vector<int> js;
    AzimuthTables* into;
  };
  static constexpr int kChecks = 4, kMaxAzimuths = 64;

  // The set over one period from the integrated azimuths: a -> phi0 + a, and phi0 - a for the mirror.
  AzimuthTables full_set(const AzimuthTables& computed) const {
    AzimuthTables full;
    for (const auto& [a, panels] : computed) {
      full.emplace_back(phi0_ + a, panels);
      if (mirror_ && a > 0.0 && a < 0.5 * kPi - 1e-12) full.emplace_back(phi0_ - a, panels);
    }
    std::sort(full.begin(), full.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    return full;
  }

  // Every table of every request in one batch: one parallel loop per refinement round for all of them.
  void compute(const std::vector<Request>& requests) {
    std::vector<std::function<double(double)>> albedos;
    std::vector<std::vector<double>> breaks;
    for (const Request& r : requests)
      for (int j : r.js) {
        const double phi = phi0_ + range_ * j / r.m;
        albedos.push_back([&model = model_, &opt = opt_2d_, phi](double theta) {
          return rough_albedo(model, theta, phi, opt);
        });
        breaks.push_back({r.band->lo_deg, r.band->hi_deg});
      }
    std::vector<std::vector<Panel>> tables;
    table_.build_panels_batch(albedos, tables, kTailFraction2D, breaks);
    size_t k = 0;
    for (const Request& r : requests)
      for (int j : r.js) r.into->emplace_back(range_ * j / r.m, std::move(tables[k++]));
  }

  // Largest difference, relative to max(rho_surf, 1e-3), between the interpolant of `set` and the tables
  // `checks`, at the Chebyshev nodes of their panels (exact there to quadrature accuracy) and halfway between.
  double check_error(const AzimuthTables& set, const AzimuthTables& checks) const {
    double err = 0.0;
    for (const auto& [a, panels] : checks)
      for (const Panel& pn : panels)
        for (int j = 0; j <= 2 * pn.degree; ++j) {
          const double theta = 0.5 * (pn.a + pn.b) - 0.5 * (pn.b - pn.a) * std::cos(0.5 * kPi * j / pn.degree);
          const double exact = rough_from(panels, theta);
          const double scale = std::max(std::abs(exact + table_.specular_(theta)), 1e-3);
          err = std::max(err, std::abs(interpolate_azimuth(set, theta, phi0_ + a) - exact) / scale);
        }
    return err;
  }

  // M = 8 azimuths in each of the bands [0, 65], [65, 85], [85, 90] deg.
  void compute_first_sets() {
    bands_ = {{0.0, 65.0}, {65.0, 85.0}, {85.0, 90.0}};
    std::vector<Request> first;
    for (Band& band : bands_) {
      std::vector<int> js;
      for (int j = 0; j <= (mirror_ ? band.m : band.m - 1); ++j) js.push_back(j);
      first.push_back({&band, band.m, js, &band.computed});
    }
    compute(first);
    for (Band& band : bands_) band.set = full_set(band.computed);
  }

  // kChecks of the midpoints (odd j of 2m, spread over the range; the last one next to a = pi/2 for the mirror)
  // of every band not done: the interpolation error of an analytic function peaks between the nodes.
  std::vector<Request> check_requests() {
    std::vector<Request> checks;
    for (Band& band : bands_) {
      if (band.done) continue;
      const int m = band.m;
      band.check_js.clear();
      for (int k = 0; k < kChecks; ++k) band.check_js.push_back(2 * ((k * m) / kChecks) + 1);
      if (mirror_) band.check_js.back() = 2 * m - 1;
      std::sort(band.check_js.begin(), band.check_js.end());
      band.check_js.erase(std::unique(band.check_js.begin(), band.check_js.end()), band.check_js.end());
      band.checks.clear();
      checks.push_back({&band, 2 * m, band.check_js, &band.checks});
    }
    return checks;
  }

  // Marks the bands whose checks pass (or that reached kMaxAzimuths) done; the others keep their checks and ask
  // for the remaining midpoints of the doubled set.
  std::vector<Request> judge_checks() {
    std::vector<Request> rest;
    for (Band& band : bands_) {
      if (band.done) continue;
      band.error = check_error(band.set, band.checks);
      if (band.error <= 0.5 * table_.tolerance_ || 2 * band.m > kMaxAzimuths) {
        band.done = true;
        continue;
      }
      std::vector<int> js;
      for (int j = 1; j <= 2 * band.m - 1; j += 2)
        if (!std::binary_search(band.check_js.begin(), band.check_js.end(), j)) js.push_back(j);
      band.computed.insert(band.computed.end(), band.checks.begin(), band.checks.end());
      rest.push_back({&band, 2 * band.m, js, &band.computed});
    }
    return rest;
  }

  void double_sets() {
    for (Band& band : bands_) {
      if (band.done) continue;
      std::sort(band.computed.begin(), band.computed.end(),
                [](const auto& x, const auto& y) { return x.first < y.first; });
      band.m *= 2;
      band.set = full_set(band.computed);
    }
  }

  RhoSurfTable& table_;
  const EmbrechtsModel& model_;
  RoughAlbedoOptions opt_2d_;
  bool mirror_ = false;  // the anisotropic Gaussian: mirror-symmetric about its texture axes
  double phi0_ = 0.0;    // its orientation
  double range_ = kPi;   // azimuths a in [0, range] (mirror) or [0, range)
  std::vector<Band> bands_;
};

RhoSurfTable::RhoSurfTable(const EmbrechtsModel& model, double tolerance, int threads, const RankGroup* ranks)
    : threads_(threads), ranks_(ranks), alpha_s_(model.params().alpha_s), ior_(model.params().ior), tolerance_(tolerance) {
  build(model);
  ranks_ = nullptr;  // a copy of the table is used by one rank; the sharing ends with the construction
}

void RhoSurfTable::build(const EmbrechtsModel& model) {
  RoughAlbedoOptions opt;
  opt.tolerance = 0.1 * tolerance_;  // the quadrature must be well below the interpolation target
  if (model.rough_amplitude() == 0.0) {
    panels_.push_back(Panel{0.0, 0.5 * kPi, 0, {}});
    return;
  }
  if (model.slopes().is_isotropic()) {
    build_panels([&](double theta) { return rough_albedo(model, theta, opt); }, panels_);
    return;
  }
  AzimuthRefinement(*this, model).run();
}

void RhoSurfTable::build_panels(const std::function<double(double)>& albedo, std::vector<Panel>& panels,
                                double tail_fraction, const std::vector<double>& initial_breaks_deg) {
  std::vector<std::vector<Panel>> out(1);
  build_panels_batch({albedo}, out, tail_fraction, {initial_breaks_deg});
  panels = std::move(out[0]);
}

void RhoSurfTable::build_panels_batch(const std::vector<std::function<double(double)>>& albedos,
                                      std::vector<std::vector<Panel>>& panels, double tail_fraction,
                                      const std::vector<std::vector<double>>& initial_breaks) {
  const double tolerance = tolerance_;
  // Values at the Lobatto points of degree kDegree; the points of degree kDegree/2 are every other one, so a
  // panel is first tried at the lower degree and refined without discarding any integral.
  constexpr int n_hi = kDegree, n_lo = kDegree / 2;
  auto theta_at = [](double a, double b, int j, int n) { return 0.5 * (a + b) - 0.5 * (b - a) * std::cos(kPi * j / n); };
  auto converged = [&](const double* coeffs, int n, const double* f, int count) {
    double scale = 1e-3;
    for (int j = 0; j < count; ++j) scale = std::max(scale, std::abs(f[j]));
    const double tail = std::abs(coeffs[n]) + std::abs(coeffs[n - 1]) + std::abs(coeffs[n - 2]);
    return tail <= tail_fraction * tolerance * scale;
  };

  // Panels are refined breadth first: every round gathers the integrals that all pending panels of all tables
  // need (the even Lobatto points of a new panel, the odd ones of a panel promoted to the higher degree) and
  // computes them in one parallel loop, so that the costly grazing nodes of one panel balance the cheap nodes of
  // the others, and the threads wait at a round's end once for all tables, not once per table. Each node's value
  // depends on its table and angle only, so the tables are the same for any thread count and any batch.
  struct Pending {
    size_t table;
    double a, b;
    bool high;  // false: needs the even points (degree n_lo); true: needs the odd points (degree n_hi)
    double f[n_hi + 1];
  };
  const size_t n_tables = albedos.size();
  panels.assign(n_tables, {});
  std::vector<Pending> pending;
  for (size_t t = 0; t < n_tables; ++t) {
    const std::vector<double>& initial_breaks_deg = initial_breaks[t];
    if (!initial_breaks_deg.empty()) {
      for (size_t i = 0; i + 1 < initial_breaks_deg.size(); ++i)
        pending.push_back({t, deg_to_rad(initial_breaks_deg[i]), deg_to_rad(initial_breaks_deg[i + 1]), false, {}});
    } else {
      double a = 0.0, b = 0.25 * kPi;
      for (int i = 0; i < 4; ++i) {
        pending.push_back({t, a, b, false, {}});
        a = b;
        b = 0.5 * (b + 0.5 * kPi);
      }
      pending.push_back({t, a, 0.5 * kPi, false, {}});
    }
  }
  while (!pending.empty()) {
    std::vector<std::pair<int, int>> tasks;  // (pending index, node index)
    for (int k = 0; k < static_cast<int>(pending.size()); ++k)
      for (int j = pending[k].high ? 1 : 0; j <= n_hi; j += 2) tasks.emplace_back(k, j);
    std::vector<double> values(tasks.size());
    shared_map(ranks_, static_cast<long>(tasks.size()), 1, threads_, values.data(), [&](long t, double* v) {
      const Pending& p = pending[tasks[t].first];
      *v = albedos[p.table](theta_at(p.a, p.b, tasks[t].second, n_hi));
    });
    for (std::size_t t = 0; t < tasks.size(); ++t) pending[tasks[t].first].f[tasks[t].second] = values[t];
    evaluations_ += static_cast<int>(tasks.size());
    std::vector<Pending> next;
    for (Pending& p : pending) {
      Panel panel{p.a, p.b, p.high ? n_hi : n_lo, {}};
      if (!p.high) {
        double f_lo[n_lo + 1];
        for (int j = 0; j <= n_lo; ++j) f_lo[j] = p.f[2 * j];
        chebyshev_coefficients(f_lo, n_lo, panel.coeffs);
        if (converged(panel.coeffs, n_lo, f_lo, n_lo + 1)) {
          panels[p.table].push_back(panel);
        } else {
          p.high = true;
          next.push_back(p);
        }
      } else {
        chebyshev_coefficients(p.f, n_hi, panel.coeffs);
        if (converged(panel.coeffs, n_hi, p.f, n_hi + 1) || (p.b - p.a) < 1e-7) {
          panels[p.table].push_back(panel);
        } else {
          const double mid = 0.5 * (p.a + p.b);
          next.push_back({p.table, p.a, mid, false, {}});
          next.push_back({p.table, mid, p.b, false, {}});
        }
      }
    }
    pending.swap(next);
  }
  for (auto& set : panels)
    std::sort(set.begin(), set.end(), [](const Panel& x, const Panel& y) { return x.a < y.a; });
}

double RhoSurfTable::specular_(double theta) const {
  if (alpha_s_ == 0.0) return 0.0;
  theta = std::clamp(theta, 0.0, 0.5 * kPi);
  return alpha_s_ * fresnel(theta == 0.5 * kPi ? 0.0 : std::cos(theta), ior_);
}

double RhoSurfTable::operator()(double theta, double phi) const {
  if (azimuth_bands_.empty()) return (*this)(theta);
  theta = std::clamp(theta, 0.0, 0.5 * kPi);
  return specular_(theta) + interpolate_azimuth(band_tables(theta), theta, phi);
}

double RhoSurfTable::at(Vec3 w) const {
  const double theta = std::atan2(std::hypot(w.x, w.y), w.z);
  if (azimuth_bands_.empty()) return (*this)(theta);
  return (*this)(theta, std::atan2(w.y, w.x));
}

const std::vector<std::pair<double, std::vector<RhoSurfTable::Panel>>>& RhoSurfTable::band_tables(double theta) const {
  for (const auto& [hi, tables] : azimuth_bands_)
    if (theta <= hi) return tables;
  return azimuth_bands_.back().second;
}

int RhoSurfTable::azimuth_count() const {
  size_t n = 0;
  for (const auto& band : azimuth_bands_) n = std::max(n, band.second.size());
  return static_cast<int>(n);
}

double RhoSurfTable::interpolate_azimuth(const std::vector<std::pair<double, std::vector<Panel>>>& tables, double theta,
                                         double phi) {
  // Period pi in phi: with x = 2 phi the M nodes x_j = 2 pi j / M are equispaced on the circle, and the
  // trigonometric interpolant of even order M is sum_j f_j sin(M t / 2) cot(t / 2) / M, t = x - x_j.
  const int m = static_cast<int>(tables.size());
  double sum = 0.0;
  for (int j = 0; j < m; ++j) {
    const double t = 2.0 * (phi - tables[j].first);
    const double sh = std::sin(0.5 * t);
    if (std::abs(sh) < 1e-14) return rough_from(tables[j].second, theta);
    const double weight = std::sin(0.5 * m * t) * std::cos(0.5 * t) / (sh * m);
    sum += weight * rough_from(tables[j].second, theta);
  }
  return sum;
}

double RhoSurfTable::rough(double theta) const {
  if (!azimuth_bands_.empty()) {
    theta = std::clamp(theta, 0.0, 0.5 * kPi);
    return interpolate_azimuth(band_tables(theta), theta, 0.0);
  }
  return rough_from(panels_, theta);
}

double RhoSurfTable::rough_from(const std::vector<Panel>& panels, double theta) {
  if (panels.empty()) return 0.0;
  theta = std::clamp(theta, 0.0, 0.5 * kPi);
  // Panels are few (tens): binary search on their left ends.
  auto it = std::upper_bound(panels.begin(), panels.end(), theta, [](double t, const Panel& p) { return t < p.a; });
  const Panel& p = (it == panels.begin()) ? panels.front() : *(it - 1);
  const double x = std::clamp((2.0 * theta - (p.a + p.b)) / (p.b - p.a), -1.0, 1.0);
  // Clenshaw recurrence.
  double b1 = 0.0, b2 = 0.0;
  for (int k = p.degree; k >= 1; --k) {
    const double b0 = 2.0 * x * b1 - b2 + p.coeffs[k];
    b2 = b1;
    b1 = b0;
  }
  return x * b1 - b2 + p.coeffs[0];
}

}  // namespace rb
