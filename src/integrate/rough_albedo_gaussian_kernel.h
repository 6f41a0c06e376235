#pragma once
// The integrand of the rough directional albedo (integrate/rho_surf.h) for Gaussian slopes, isotropic or
// anisotropic, evaluated for a batch of slopes along one ray gamma = g e of slope space in one branch-free loop
// that GCC vectorises. It is EmbrechtsModel::rough_albedo_integrand times the slope density w(gamma), i.e.
//   w(gamma) * amplitude * rho_s(delta_i) * (G / cos1) * (cos1 - gamma . w_i_xy),
// with everything that depends on the incidence or the ray only hoisted out of the node loop, and written with
// fewer divisions and square roots (3 divisions and 5 square roots per node instead of ~8 and 5, no calls):
//  - facet: with n2 = 1 + g^2 and proj = cos1 - g (e . w_i_xy) = (w_i . m) |n|, the reflected direction is
//    w_o = 2 t (-gamma, 1) - w_i, t = proj / n2, and cos(delta_i)^2 = proj t;
//  - masking of w_o (eq. (3), Bass-Fuks with the directional roughness s_e of the anisotropic Gaussian): with
//    Q = w_o,u^2 / s_x^2 + w_o,v^2 / s_y^2 (texture frame) and sin^2(theta_o) = |w_o,xy|^2, s_e^2 = |w_o,xy|^2 / Q,
//    so a = s_e cot(theta_o) = cos2 / sqrt(Q) and sin / (2 s_e sqrt(pi)) = sqrt(Q) / (2 sqrt(pi)):
//      cos2 Lambda = sqrt(Q) exp(-a^2) / (2 sqrt(pi)) - cos2 erfc(a) / 2,
//    with erfc(a) = exp(-a^2) erfcx(a) (erfcx_times_linear of integrate/erfc_vectorisable.h; Lambda = 0 for
//    a > 26, as in the general code) and exp by exp_short_latency (integrate/vector_exp.h, <= 2 ulp);
//  - Fresnel (real n) as one quotient, written without the cancellation of the general form as n -> 1 (there the
//    general code loses ~ eps 2 c^2 / (n^2 - 1) relative: 1e-10 at n = 1.000001; this kernel does not);
//  - eq. (4) over cos1 cos2 with min(C1, C2) / (cos1 cos2) = 1 / max(d1 cos2, d2 cos1) (d = cos (1 + Lambda)),
//    K(phi) = ((1 + cos phi) / 2)^(3/2) as a quotient and erfcx's 1 + sqrt(pi) a as a common factor, all joined
//    with Fresnel's quotient in one division.
// Nodes whose facet faces away from w_i (w_i . m <= 0), whose w_o leaves below the horizon, or whose density
// exponent exceeds 700 (w < 1e-304: zero for every purpose) give exactly 0 (selected, not branched).
// The results equal the general code's node by node to rounding, up to the conditioning both share (the
// difference w_o.z = 2 (w_i.m) m_z - cos1 at grazing w_o, the density exp(-e) for large exponents e) and the
// general code's own Fresnel cancellation for n -> 1 (tests/integrate/test_rough_albedo_kernel.cpp).
#include <cstddef>
#include <optional>

#include "model/embrechts.h"

namespace rb {

// Everything the kernel needs that is constant for one incidence direction w_i.
struct GaussianAlbedoKernel {
  // Model: texture axes, s_x^2, s_y^2 and their inverses, w(0) = s_x s_y / pi, amplitude, real index n.
  double cos0 = 1.0, sin0 = 0.0;
  double sx2 = 1.0, sy2 = 1.0, inv_sx2 = 1.0, inv_sy2 = 1.0, norm = 1.0 / 3.14159265358979323846;
  double amplitude = 1.0, n = 1.5;
  bool eq4 = true;  // embrechts_eq4; false: smith_uncorrelated (C1 C2)
  // Incidence: cos1, the texture-frame horizontal components of w_i, sin1 = |w_i,xy|, and
  // d1 = cos1 (1 + Lambda1) from the slope distribution's own masking.
  double c1 = 1.0, wi_u = 0.0, wi_v = 0.0, s1 = 0.0, d1 = 1.0;
};

// The kernel's constants for model and incidence w_i (unit, w_i.z >= 0), or nothing if the fast form does not
// apply: it needs GaussianSlopes or AnisotropicGaussianSlopes, a real index n != 1 (k = 0) and the combination
// embrechts_eq4 or smith_uncorrelated.
std::optional<GaussianAlbedoKernel> gaussian_albedo_kernel(const EmbrechtsModel& model, Vec3 w_i);

// out[j] = w(gamma_j) * rough_albedo_integrand(w_i, gamma_j) for gamma_j = g[j] (ex, ey), j < count, with
// (ex, ey) a unit horizontal vector in the surface frame and g[j] >= 0. Any count; no allocation.
void gaussian_albedo_integrand(const GaussianAlbedoKernel& k, double ex, double ey, const double* g, std::size_t count,
                               double* out);

// The two compiled variants behind it: x86-64-v2 (SSE2, 2 lanes) and, on x86-64 with GCC, AVX2 (4 lanes), used
// when the processor has it. AVX2 without FMA: the same IEEE operations lane by lane, so both give bit-identical
// results (tested). The AVX2 variant may only be called if gaussian_albedo_avx2_available().
void gaussian_albedo_integrand_portable(const GaussianAlbedoKernel& k, double ex, double ey, const double* g,
                                        std::size_t count, double* out);
void gaussian_albedo_integrand_avx2(const GaussianAlbedoKernel& k, double ex, double ey, const double* g,
                                    std::size_t count, double* out);
bool gaussian_albedo_avx2_available();

}  // namespace rb
