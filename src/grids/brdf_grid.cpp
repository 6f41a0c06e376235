#include "grids/brdf_grid.h"
#include "integrate/vector_exp.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <omp.h>

#include "model/geometry.h"
#include "parallel/shared_map.h"
#include "parallel/threads.h"

namespace rb {

AngularAxes uniform_isotropic_axes(double theta_step_deg, double phi_step_deg) {
  AngularAxes axes;
  const int nt = static_cast<int>(std::ceil(90.0 / theta_step_deg - 1e-9));
  for (int i = 0; i < nt; ++i) axes.theta_i_deg.push_back(i * theta_step_deg);
  axes.theta_o_deg = axes.theta_i_deg;
  const int np = static_cast<int>(std::floor(180.0 / phi_step_deg + 1e-9)) + 1;
  for (int p = 0; p < np; ++p) axes.phi_deg.push_back(p * phi_step_deg);
  return axes;
}

namespace {

// The rough term of eq. (1) along one row of azimuths (fixed theta_i, theta_o) for isotropic Gaussian slopes and a
// real index: the same formula as EmbrechtsModel::rough, with everything that depends on one angle hoisted out
// of the loop, so that a cell costs one exp, two square roots and two divisions.
void rough_row_gaussian(const EmbrechtsModel& model, const GaussianSlopes& slopes, const Masking& m_i,
                        const Masking& m_o, double s1, double c1, double s2, double c2, const double* one_minus_cos,
                        const double* k_phi, size_t np, double* out) {
  const double qz = c1 + c2;
  if (!(qz > 0.0)) {
    for (size_t p = 0; p < np; ++p) out[p] = 0.0;
    return;
  }
  const double s_sq = slopes.s() * slopes.s();
  const double inv_qz2 = 1.0 / (qz * qz), inv_s_sq = 1.0 / s_sq;
  const double ds = s1 - s2, b = 2.0 * s1 * s2, qz2 = qz * qz;
  const double n = model.params().ior.n, n2 = n * n, nm1 = (n - 1.0) * (n + 1.0);
  // G / (cos1 cos2) = M + K(phi) (P - M) for eq. (4); constant in phi for the Smith forms.
  const ShadowingCombination comb = model.params().shadowing;
  const double g_at_k0 = shadowing_over_cos_pair(m_i, m_o, 0.0, comb);
  const double g_at_k1 = shadowing_over_cos_pair(m_i, m_o, 1.0, comb);
  const double g_slope = comb == ShadowingCombination::embrechts_eq4 ? g_at_k1 - g_at_k0 : 0.0;
  const double amp = 0.25 * model.rough_amplitude() * s_sq * kInvPi;
  if (n == 1.0) {  // no interface: rho_s = 0 everywhere
    for (size_t p = 0; p < np; ++p) out[p] = 0.0;
    return;
  }
  // Branch-free body (facets too steep to exist are masked, not skipped) so that the compiler vectorises it.
#pragma omp simd
  for (size_t p = 0; p < np; ++p) {
    const double hxy2 = ds * ds + b * one_minus_cos[p];
    const double t2 = hxy2 * inv_qz2;
    // Facets with s^2 tan^2 > 700 are too steep to exist: clamping the exponent there leaves D < 1e-293 (with
    // tan^2 <= 700/s^2 and qz >= 1e-3, see the caller), which is zero for every purpose, and keeps exp in range.
    const double e_raw = s_sq * t2;
    const double e = e_raw > 700.0 ? 700.0 : e_raw;
    const double u = 1.0 + e * inv_s_sq;  // 1 + tan^2, clamped with the exponent
    const double d = exp_vectorisable(-e) * (u * u);  // D(m) pi / s^2
    // Fresnel (unpolarised, real n) at cos(delta_i) = |h| / 2, with one division:
    //   r_s = (c - w)/(c + w), r_p = (n^2 c - w)/(n^2 c + w), w = n cos_t = sqrt(n^2 - 1 + c^2).
    const double c = 0.5 * std::sqrt(hxy2 + qz2);  // <= 1 up to rounding, harmless in the formula below
    const double w = std::sqrt(nm1 + c * c);
    const double a1 = c - w, a2 = c + w, b1 = n2 * c - w, b2 = n2 * c + w;
    const double f = 0.5 * (a1 * a1 * b2 * b2 + b1 * b1 * a2 * a2) / (a2 * a2 * b2 * b2);
    out[p] = amp * f * (g_at_k0 + k_phi[p] * g_slope) * d;
  }
}

double cos_exact(double deg) { return deg == 90.0 ? 0.0 : std::cos(deg_to_rad(deg)); }
double sin_exact(double deg) { return deg == 90.0 ? 1.0 : std::sin(deg_to_rad(deg)); }
}  // namespace

BrdfGrid compute_brdf_grid(const EmbrechtsModel& model, const RhoSurfTable& rho_surf, const AngularAxes& axes,
                           int threads, const std::function<void(double)>& progress, const RankGroup* ranks) {
  BrdfGrid g;
  g.axes = axes;
  const size_t ni = axes.theta_i_deg.size(), no = axes.theta_o_deg.size(), np = axes.phi_deg.size();
  const size_t n = ni * no * np;
  g.rough = LargeBuffer(n);
  g.specular_albedo.resize(ni);
  g.volume_i.resize(ni);
  g.volume_o.resize(no);

  // Per-axis precomputation: everything that depends on one angle only.
  std::vector<double> cos_phi(np), sin_phi(np);
  for (size_t p = 0; p < np; ++p) {
    cos_phi[p] = std::cos(deg_to_rad(axes.phi_deg[p]));
    sin_phi[p] = std::sin(deg_to_rad(axes.phi_deg[p]));
  }
  for (double t : axes.theta_i_deg) {
    g.sin_i.push_back(sin_exact(t));
    g.cos_i.push_back(cos_exact(t));
  }
  for (double t : axes.theta_o_deg) {
    g.sin_o.push_back(sin_exact(t));
    g.cos_o.push_back(cos_exact(t));
  }
  g.cos_phi = cos_phi;
  g.sin_phi = sin_phi;
  std::vector<double> rho_i(ni), rho_o(no);
  const double root = std::sqrt(model.volume_amplitude());  // sqrt(alpha_v / pi)
  g.volume_lobe = model.volume_lobe();
  for (size_t i = 0; i < ni; ++i) {
    rho_i[i] = rho_surf(deg_to_rad(axes.theta_i_deg[i]));
    g.specular_albedo[i] = model.specular_albedo(cos_exact(axes.theta_i_deg[i]));
    g.volume_i[i] = root * (1.0 - rho_i[i]);
  }
  for (size_t o = 0; o < no; ++o) {
    rho_o[o] = rho_surf(deg_to_rad(axes.theta_o_deg[o]));
    g.volume_o[o] = root * (1.0 - rho_o[o]);
  }

  // Per-phi constants. 1 - cos(phi) = 2 sin^2(phi/2) keeps |h_xy|^2 exact near the specular direction.
  std::vector<double> one_minus_cos(np), k_phi(np);
  for (size_t p = 0; p < np; ++p) {
    const double half = 0.5 * deg_to_rad(axes.phi_deg[p]);
    one_minus_cos[p] = 2.0 * std::sin(half) * std::sin(half);
    k_phi[p] = k_factor_eq4(cos_phi[p]);
  }
  const std::optional<GaussianSlopeForm> form = model.slopes().gaussian_form();
  const bool fast = form && !form->oriented && model.params().ior.k == 0.0;
  const GaussianSlopes gaussian(fast ? form->s_x : 1.0);

  // Rows one by one (dynamic: a thread that shares its core with another process takes fewer of them), shared by
  // the ranks when there are several (row k on rank k mod N, then every rank has every row).
  double* rows = g.rough.data();
  shared_map(ranks, static_cast<long>(ni * no), static_cast<int>(np), threads, rows, [&](long row, double* rough) {
    const size_t i = static_cast<size_t>(row) / no, o = static_cast<size_t>(row) % no;
    const double c1 = cos_exact(axes.theta_i_deg[i]), s1 = sin_exact(axes.theta_i_deg[i]);
    const double c2 = cos_exact(axes.theta_o_deg[o]), s2 = sin_exact(axes.theta_o_deg[o]);
    // w_i at azimuth pi, so that its mirror direction has azimuth 0 and phi is w_o's azimuth.
    const Vec3 w_i{-s1, 0.0, c1};
    const Masking m_i = model.slopes().masking(w_i);
    const Masking m_o = model.slopes().masking({s2, 0.0, c2});
    // The kernel needs qz = cos1 + cos2 away from 0 (both directions grazing); such rows take the general path.
    if (fast && c1 + c2 > 1e-3) {
      rough_row_gaussian(model, gaussian, m_i, m_o, s1, c1, s2, c2, one_minus_cos.data(), k_phi.data(), np, rough);
    } else {
      for (size_t p = 0; p < np; ++p) rough[p] = model.rough(w_i, {s2 * cos_phi[p], s2 * sin_phi[p], c2}, m_i, m_o);
    }
    if (progress && omp_get_thread_num() == 0 && row % 64 == 0) progress(static_cast<double>(row) / (ni * no));
  });
  return g;
}

}  // namespace rb
