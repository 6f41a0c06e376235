#include "io_out/measured_rtable_file.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "io_out/dataset_writing.h"
#include "storage/atomic_file.h"

namespace rb {

namespace {

void check_tables(const std::vector<MeasuredTable>& tables) {
  if (tables.empty()) throw std::invalid_argument("HDF5 export: no table");
  const MeasuredTable& first = tables.front();
  for (std::size_t k = 0; k < tables.size(); ++k) {
    const MeasuredTable& t = tables[k];
    if (t.tan_gamma.empty() || t.beta_deg.empty() || t.r.size() != t.n_tan() * t.n_beta())
      throw std::invalid_argument("HDF5 export: a table with an empty grid or r of the wrong size");
    if (t.tan_gamma != first.tan_gamma || t.beta_deg != first.beta_deg)
      throw std::invalid_argument("HDF5 export: the tables of one file must share their grid");
    if (!(t.observation_angle_deg > 0.0 && t.observation_angle_deg < 90.0) ||
        (k > 0 && !(t.observation_angle_deg > tables[k - 1].observation_angle_deg)))
      throw std::invalid_argument("HDF5 export: observation angles must increase strictly within (0, 90)");
    for (const double v : t.r)
      if (!std::isnan(v) && !(std::isfinite(v) && v >= 0.0))
        throw std::invalid_argument("HDF5 export: r must be finite and >= 0 (or missing)");
  }
}

}  // namespace

void write_measured_rtable_file(const std::string& path, const std::vector<MeasuredTable>& tables,
                                const ToolProvenance& provenance) {
  check_tables(tables);
  const MeasuredTable& first = tables.front();
  const std::size_t na = tables.size(), nt = first.n_tan(), nb = first.n_beta();
  std::vector<double> alpha, r(na * nt * nb);
  std::vector<std::uint8_t> tabulated(na * nt * nb);
  for (std::size_t a = 0; a < na; ++a) {
    alpha.push_back(tables[a].observation_angle_deg);
    for (std::size_t k = 0; k < nt * nb; ++k) {
      const double v = tables[a].r[k];
      r[a * nt * nb + k] = std::isnan(v) ? 0.0 : v;
      tabulated[a * nt * nb + k] = std::isnan(v) ? 0 : 1;
    }
  }
  AtomicOutputPath out(path);
  {
    h5::File file = h5::File::create(out.temporary().string());
    {
      const h5::Group root = file.root();
      root.set_attribute("file_kind", std::string(kMeasuredRtableKind));
      const h5::Group g = root.create_group("rtable");
      g.set_attribute("name", first.name);
      const h5::Dataset d_a = write_scale_1d(g, "observation_angle_deg", alpha, "deg");
      const h5::Dataset d_t = write_scale_1d(g, "tan_gamma", first.tan_gamma, "1");
      const h5::Dataset d_b = write_scale_1d(g, "beta_deg", first.beta_deg, "deg");
      const h5::Dataset d_r = h5::write_dataset(g, "r", {na, nt, nb}, r.data());
      d_r.set_units("sr^-1");
      const h5::Dataset d_m = h5::write_dataset(g, "tabulated", {na, nt, nb}, tabulated.data());
      for (const h5::Dataset* d : {&d_r, &d_m}) {
        h5::attach_scale(*d, 0, d_a);
        h5::attach_scale(*d, 1, d_t);
        h5::attach_scale(*d, 2, d_b);
      }
      write_tool_provenance(root, provenance);
    }
    file.close();
  }
  out.commit();
}

}  // namespace rb
