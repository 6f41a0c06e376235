#include "model/embrechts.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "model/phase_henyey_greenstein.h"

namespace rb {

namespace {
bool finite(double x) { return std::isfinite(x); }
std::string range_msg(const char* field, double value, const char* range) {
  std::ostringstream os;
  os.precision(17);
  os << "surface." << field << " = " << value << " is out of range: allowed " << range;
  return os.str();
}
}  // namespace

std::string validate_surface(const SurfaceParams& p, double alpha_sc_ref) {
  if (!finite(p.ior.n) || p.ior.n < 1.0) return range_msg("n", p.ior.n, "n >= 1 (finite)");
  if (!finite(p.ior.k) || p.ior.k < 0.0) return range_msg("k", p.ior.k, "k >= 0 (finite)");
  if (!finite(p.s) || p.s <= 0.0) return range_msg("s", p.s, "s > 0 (finite)");
  if (!finite(p.alpha_s) || p.alpha_s < 0.0 || p.alpha_s > 1.0) return range_msg("alpha_s", p.alpha_s, "0 <= alpha_s <= 1");
  if (!finite(p.alpha_v) || p.alpha_v < 0.0 || p.alpha_v > 1.0) return range_msg("alpha_v", p.alpha_v, "0 <= alpha_v <= 1");
  if (p.volume.type == VolumeLobeType::rough_diffuse &&
      (!finite(p.volume.roughness) || p.volume.roughness < 0.0 || p.volume.roughness > 1.0))
    return range_msg("volume.roughness", p.volume.roughness, "0 <= roughness <= 1 (the lobe is negative beyond 1)");
  if (!finite(p.volume.single_scattering) || p.volume.single_scattering < 0.0 || p.volume.single_scattering > 1.0)
    return range_msg("volume.single_scattering", p.volume.single_scattering,
                     "0 <= single_scattering <= 1 (the share of the single-scattering lobe)");
  if (!finite(p.volume.phase_asymmetry) || std::abs(p.volume.phase_asymmetry) > kPhaseAsymmetryMax)
    return range_msg("volume.phase_asymmetry", p.volume.phase_asymmetry,
                     "-0.95 <= phase_asymmetry <= 0.95 (the mean cosine of the single scatterers' phase function)");
  if (p.alpha_sc) {
    const double a = *p.alpha_sc;
    if (!finite(a) || a < 0.0) return range_msg("alpha_sc", a, "alpha_sc >= 0 (finite)");
    // Energy: the coherent and incoherent parts share the surface reflection, alpha_s + alpha_sc/alpha_sc_ref <= 1.
    if (p.alpha_s + a / alpha_sc_ref > 1.0 + 1e-12) {
      std::ostringstream os;
      os.precision(17);
      os << "surface.alpha_sc = " << a << " is out of range: allowed 0 <= alpha_sc <= (1 - alpha_s) * alpha_sc_ref = "
         << (1.0 - p.alpha_s) * alpha_sc_ref
         << " (energy conservation: alpha_s + alpha_sc / alpha_sc_ref <= 1; alpha_sc_ref = (pi/4) w(0), s^2/4 for "
            "Gaussian slopes)";
      return os.str();
    }
  }
  return {};
}

std::string shadowing_name(ShadowingCombination c) {
  switch (c) {
    case ShadowingCombination::smith_uncorrelated: return "smith_uncorrelated";
    case ShadowingCombination::smith_height_correlated: return "smith_height_correlated";
    case ShadowingCombination::embrechts_eq4:
    default: return "embrechts_eq4";
  }
}

std::optional<ShadowingCombination> shadowing_from_name(const std::string& name) {
  if (name == "embrechts_eq4") return ShadowingCombination::embrechts_eq4;
  if (name == "smith_uncorrelated") return ShadowingCombination::smith_uncorrelated;
  if (name == "smith_height_correlated") return ShadowingCombination::smith_height_correlated;
  return std::nullopt;
}

EmbrechtsModel::EmbrechtsModel(const SurfaceParams& p) : EmbrechtsModel(p, std::make_shared<GaussianSlopes>(p.s)) {}

EmbrechtsModel::EmbrechtsModel(const SurfaceParams& p, std::shared_ptr<const SlopeDistribution> slopes)
    : params_(p), slopes_(std::move(slopes)) {
  if (const auto form = slopes_->gaussian_form(); form && !form->oriented) gaussian_.emplace(form->s_x);
  const double ref = slopes_->energy_consistent_alpha_sc();
  alpha_sc_ = p.alpha_sc ? *p.alpha_sc : (1.0 - p.alpha_s) * ref;
  rough_amplitude_ = alpha_sc_ / ref;
}

double EmbrechtsModel::rough(Vec3 w_i, Vec3 w_o, const Masking& m_i, const Masking& m_o) const {
  const Vec3 h = w_i + w_o;  // q = k2 - k1 of eq. (5), along the facet normal m
  if (!(h.z > 0.0)) return 0.0;  // both directions grazing (or below): no facet reflects between them
  const double d = gaussian_ ? gaussian_->normal_pdf_from_half(h) : slopes_->normal_pdf_from_half(h);
  if (d == 0.0) return 0.0;
  const double cos_delta_i = 0.5 * std::sqrt(dot(h, h));  // w_i . m = |w_i + w_o| / 2
  const double f = fresnel(cos_delta_i, params_.ior);
  const double g = shadowing_over_cos_pair(m_i, m_o, k_factor_eq4(model_cos_phi(w_i, w_o)), params_.shadowing);
  return rough_amplitude_ * f * g * d * 0.25;
}

double EmbrechtsModel::rough_albedo_integrand(Vec3 w_i, const Masking& m_i, double gx, double gy) const {
  // Facet normal (unnormalised) n = (-gx, -gy, 1); w_i . m = (cos1 - gamma . w_i_xy) / |n|.
  const double n2 = 1.0 + gx * gx + gy * gy;
  const double proj = w_i.z - (gx * w_i.x + gy * w_i.y);  // (w_i . m) |n| = (w_i . m) / cos(alpha)
  if (!(proj > 0.0)) return 0.0;
  const double inv_len = 1.0 / std::sqrt(n2);
  const Vec3 m{-gx * inv_len, -gy * inv_len, inv_len};
  const double cos_delta_i = proj * inv_len;
  const Vec3 w_o = reflect(w_i, m);
  if (!(w_o.z > 0.0)) return 0.0;
  const Masking m_o = slopes_->masking({w_o.x, w_o.y, std::min(w_o.z, 1.0)});
  // G / cos1 = (G / (cos1 cos2)) * cos2.
  const double g_over_cos1 =
      shadowing_over_cos_pair(m_i, m_o, k_factor_eq4(model_cos_phi(w_i, w_o)), params_.shadowing) * m_o.cos_theta;
  return rough_amplitude_ * fresnel(cos_delta_i, params_.ior) * g_over_cos1 * proj;
}

}  // namespace rb
