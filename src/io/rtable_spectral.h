#pragma once
// /rtable/spectral (outputs.rtable.spectral in a spectral scene): the r-table per wavelength, and the photometric
// weight of each wavelength, so that /rtable/r = sum_lambda weight(lambda) r(lambda) (to rounding).
//
//  - alpha_v(lambda) only: r is linear in alpha_v, r = rough + alpha_v * (volume per unit alpha_v), so the tables
//    at the wavelengths of the alpha_v spectrum follow from the photometric one exactly:
//    r(lambda) = rough + volume * alpha_v(lambda) / alpha_v,eff.
//  - n(lambda) or k(lambda): the model was evaluated at each wavelength (plan/spectral_job.h); those tables are
//    written as computed.
#include <vector>

#include "grids/rtable.h"
#include "io/hdf5.h"
#include "io/scene.h"

namespace rb {

// The model evaluated per wavelength (a spectral n or k; plan/spectral_job.h computes it).
struct SpectralRTables {
  std::vector<double> wavelength_nm;  // V(lambda)'s nodes 380, 385, ..., 780 nm
  std::vector<double> weight;         // photometric weights S V / sum S V: photometric table = sum weight * table
  std::vector<double> n, k, alpha_v;  // the model's inputs at each wavelength
  // [wavelength][observation angle], the job's angles: rough term computed there, volume term interpolated from
  // volume_wavelength_nm (and exact Q0, Qd likewise).
  std::vector<std::vector<RTable>> tables;
  std::vector<double> volume_wavelength_nm;  // where rho_surf and the volume term were computed (empty: alpha_v = 0)
  double volume_step_nm = 0;          // their step (20, 10 or 5 nm, plus the given nodes of n and k)
  double error_estimate = 0;          // estimated relative error of the photometric r from that step (0 at 5 nm)
  int distinct_models = 0;            // distinct (n, k) of the rough term
  int rho_surf_tables = 0;            // distinct (n, k) of the volume term: rho_surf tables built
};

// True if the scene asks for spectral r-tables (outputs.rtable.spectral) and something in it is spectral.
bool wants_spectral_rtable(const Scene& scene);

// Writes /rtable/spectral under root (the /rtable group and its scales must exist). Requires
// wants_spectral_rtable(scene). `per_wavelength` is the job's per-wavelength evaluation: required when the scene
// has a spectral n or k, ignored otherwise. With alpha_v(lambda) only, the volume per unit alpha_v must be
// known, i.e. alpha_v,eff > 0; otherwise nothing is written and false is returned.
bool write_spectral_rtables(const h5::Group& root, const Scene& scene, const std::vector<RTable>& tables,
                            const SpectralRTables* per_wavelength = nullptr);

}  // namespace rb
