#pragma once
// The r-tables of a scene with a spectral refractive index n(lambda) + i k(lambda) (io/scene_spectral.h).
//
// Nothing is linear in n or k (the Fresnel factor of the rough term, and rho_surf in the volume term), so the
// photometric table is the V(lambda)-weighted sum of tables computed at separate wavelengths, with the same
// convention as alpha_v,eff (model/photometry.h):
//   r_phot = sum_k r(lambda_k) S(lambda_k) V(lambda_k) / sum_k S V   over V's 5 nm grid, 380..780 nm.
// Computing the model at all 81 nodes is that sum itself. Fewer evaluations suffice when r(lambda) is smooth:
// the model is evaluated on a coarser grid and r interpolated linearly to the 81 nodes, which is the weighted
// sum sum_j W_j r(lambda_j) with the weights of photometric_weights(). Choice of the grid (nested, so that no
// evaluation is wasted):
//   level 20 nm: 380, 400, ..., 780 plus the given wavelengths of n, k and alpha_v inside (380, 780) (so that a
//                step or kink of the inputs is a sample, not smeared over 20 nm);
//   level 10 nm: the same with 10 nm;
//   level 5 nm:  the 81 nodes of V(lambda): no interpolation at all (the convention itself).
// Linear interpolation is second order, so the error of a level is estimated from the next coarser one
// (Richardson): e_h = max over cells |R_h - R_2h| / 3, relative to max(|R_h|, 1e-3 max|R_h|) of its table. The
// first level with e_h <= tolerance (the scene's) is taken; level 5 nm is always acceptable. A level whose
// wavelengths (with the given ones) would outnumber the 81 nodes is skipped.
//
// Samples with the same (n, k, alpha_v) are computed once (a constant spectrum costs one model, a two-level
// one two). The distinct models run in parallel over wavelengths, each with one thread (rho_surf's own loop
// then runs serially inside): results do not depend on the number of threads.
#include <vector>

#include "grids/rtable.h"
#include "io/rtable_spectral.h"
#include "io/scene.h"

namespace rb {

// Requires scene_has_spectral_index(scene) (isotropic slopes, no second order: io/scene.cpp refuses the rest).
// angles_deg: the observation angles of the tables. threads <= 0: OpenMP's default.
SpectralRTables compute_spectral_rtables(const Scene& scene, const std::vector<double>& angles_deg, int threads);

// The photometric tables, sum_j weight_j tables[j] per observation angle: rough and volume weighted, r their sum,
// the trapezoidal integrals recomputed from r, the exact Q0 and Qd weighted (they are linear in r). When every
// sample is the same model its tables are returned unchanged (a constant n(lambda) reproduces the scalar run).
std::vector<RTable> photometric_rtables(const SpectralRTables& spectral);

}  // namespace rb
