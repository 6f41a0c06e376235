#pragma once
// The entries of an atlas nearest a set of measured tables, as starting points of a fit (`roadbrdf fit --atlas`):
// the atlas must describe the fit's model (Gaussian slopes, a Lambertian volume, no coherent term, a real index,
// the fit's shadowing) and hold the tables' observation angles; otherwise BadInput (exit 2) says what differs.
// Nearness: the rms of ln(r_atlas / r_measured) over the measured cells when the atlas stores r-tables and the
// measured grid lies on the CIE grid, else the rms of the log ratios of Q0, S1 and S2.
#include <cstddef>
#include <string>
#include <vector>

#include "grids/measured_table.h"
#include "model/embrechts.h"

namespace rb::cli {

struct AtlasStart {
  double n = 0, f = 0, alpha_v = 0, s = 0;
  double distance = 0;   // the rms log distance to the tables
  std::size_t entry = 0; // the atlas entry (of the first table's angle)
};

struct AtlasStarts {
  std::vector<AtlasStart> starts;  // nearest first
  std::string measure;             // "r-tables" or "Q0, S1, S2"
  std::size_t candidates = 0;      // parameter sets compared
};

AtlasStarts nearest_atlas_entries(const std::string& atlas_path, const std::vector<MeasuredTable>& tables,
                                  ShadowingCombination shadowing, std::size_t count);

}  // namespace rb::cli
