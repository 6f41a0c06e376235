#pragma once
// CIE r-tables of the model: r(beta, tan gamma) = q(w_i, w_o) cos^3(gamma) on the standard 29 x 20 grid, seen
// from an observation elevation alpha_obs (docs/conventions.md, "Road-lighting geometry"). All 580 cells are
// computed; `tabulated` marks the standard staircase.
//
// The coherent specular term is a Dirac lobe in the mirror direction; a table cell would see it only if the
// luminaire sat exactly at gamma = 90 deg - alpha_obs and beta = 0, which no cell of the standard grid does
// (tan gamma <= 12 < cot alpha_obs for alpha_obs < 4.76 deg, and never exactly on a node otherwise), so r holds
// the rough and volume terms; the lobe's weight is part of rho_surf and so of the volume term.
#include <vector>

#include "grids/second_order_terms.h"
#include "model/standard_grid.h"
#include "integrate/rho_surf.h"
#include "integrate/road_integrals.h"
#include "model/embrechts.h"

namespace rb {

struct RTable {
  double observation_angle_deg = 1.0;
  // Row-major [i_tan * 20 + j_beta], absolute sr^-1.
  std::vector<double> r, rough, volume;
  RoadIntegrals integrals;       // trapezoidal rule over the staircase (as for published tables)
  ExactRoadIntegrals exact;      // Gauss-Legendre over the same region, of the model itself
  SecondOrderTerms second_order; // empty unless computed by compute_rtable_second_order (grids/second_order.h)
};

// r of the model for one cell (t = tan gamma, beta in radians), split in its terms.
struct RCell {
  double rough = 0, volume = 0;
  double total() const { return rough + volume; }
};
RCell rtable_cell(const EmbrechtsModel& model, const RhoSurfTable& rho_surf, double alpha_obs, double tan_gamma,
                  double beta);

// The cells of the table at one observation angle (degrees), r and its terms, without the road integrals.
RTable rtable_cells(const EmbrechtsModel& model, const RhoSurfTable& rho_surf, double observation_angle_deg);

// The whole table at one observation angle (degrees): its cells and their road integrals.
RTable compute_rtable(const EmbrechtsModel& model, const RhoSurfTable& rho_surf, double observation_angle_deg);

// Standard tabulation mask, row-major 29 x 20 (1 = tabulated).
std::vector<unsigned char> standard_tabulated_mask();

}  // namespace rb
