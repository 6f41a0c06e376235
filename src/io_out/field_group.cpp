#include <cmath>
#include <cstdint>

#include "io_out/dataset_writing.h"
#include "io_out/groups.h"

namespace rb {

namespace {
// The isotropic field's values on 4D nodes: the azimuth steps agree (45 deg / 2^L), so the azimuth of w_o from the
// mirror direction of w_i, phi_o - phi_i - 180 deg, is always a node of the isotropic field.
void expand_to_4d(const SecondOrderField& field, const SecondOrderFieldAxes& a4, std::vector<double>& value,
                  std::vector<double>& se) {
  const SecondOrderFieldAxes& a = field.axes();
  const std::size_t nt = a4.theta_deg.size(), np = a4.phi_deg.size(), n_iso = a.phi_deg.size();
  value.assign(a4.nodes(), 0.0);
  se.assign(a4.nodes(), 0.0);
  for (std::size_t ti = 0; ti < nt; ++ti)
    for (std::size_t pi = 0; pi < np; ++pi)
      for (std::size_t to = 0; to < nt; ++to)
        for (std::size_t po = 0; po < np; ++po) {
          const std::size_t d = (po + np + np / 2 - pi) % np;  // steps of phi_o - phi_i - 180 deg, in [0, np)
          const std::size_t p = d <= np / 2 ? d : np - d;      // mirrored onto [0, 180 deg]
          const std::size_t src = a.index(ti, 0, to, std::min(p, n_iso - 1));
          value[a4.index(ti, pi, to, po)] = field.values()[src];
          se[a4.index(ti, pi, to, po)] = field.std_errors()[src];
        }
}
}  // namespace

void write_second_order_field_group(const h5::Group& parent, const SecondOrderField& field, bool as_4d) {
  const h5::Group g = parent.create_group("second_order_field");
  const SecondOrderFieldAxes& a = field.axes();
  const bool four = as_4d || !a.isotropic;
  const SecondOrderFieldAxes axes = four && a.isotropic ? second_order_field_axes(a.level, a.theta_deg.back(), false) : a;
  std::vector<double> value = field.values(), se = field.std_errors();
  if (four && a.isotropic) expand_to_4d(field, axes, value, se);
  const hsize_t nt = axes.theta_deg.size(), np = axes.phi_deg.size();
  const h5::Dataset d_t = write_scale_1d(g, "theta_deg", axes.theta_deg, "deg");
  const h5::Dataset d_p = write_scale_1d(g, "phi_deg", axes.phi_deg, "deg");
  const std::vector<hsize_t> shape = four ? std::vector<hsize_t>{nt, np, nt, np} : std::vector<hsize_t>{nt, nt, np};
  const std::vector<const h5::Dataset*> scales =
      four ? std::vector<const h5::Dataset*>{&d_t, &d_p, &d_t, &d_p} : std::vector<const h5::Dataset*>{&d_t, &d_t, &d_p};
  for (const auto& [name, data] : {std::pair<const char*, const std::vector<double>*>{"value", &value},
                                   {"std_error", &se}}) {
    h5::Dataset d = h5::write_dataset(g, name, shape, data->data());
    d.set_units("sr^-1");
    for (unsigned k = 0; k < scales.size(); ++k) h5::attach_scale(d, k, *scales[k]);
  }
  const SecondOrderFieldReport& r = field.report();
  g.set_attribute("level", static_cast<std::int64_t>(r.level));
  g.set_attribute("nodes", static_cast<std::int64_t>(r.nodes));
  g.set_attribute("estimated_nodes", static_cast<std::int64_t>(r.estimated_nodes));
  g.set_attribute("total_paths", static_cast<std::int64_t>(r.total_paths));
  g.set_attribute("nodes_at_budget", static_cast<std::int64_t>(r.nodes_at_budget));
  g.set_attribute("worst_stderr_to_target", r.worst_std_error_to_target);
  g.set_attribute("interpolation_error_p99", r.interpolation_error_p99);
  g.set_attribute("interpolation_error_max", r.interpolation_error_max);
  g.set_attribute("converged", static_cast<std::int64_t>(r.converged ? 1 : 0));
  g.set_attribute("seconds", r.seconds);
  g.set_attribute("description",
                  std::string("A q_2 of the random walk on the coarse nodes (before the energy guard), from which the "
                              "grid's second order is interpolated; the interpolation errors are those of the level "
                              "below, measured against this one, in units of the per-node target "
                              "max(absolute, relative q1) (docs/second-order.md, Grids)") +
                      (four ? "; axes (theta_i, phi_i, theta_o, phi_o), azimuths in the surface frame"
                            : "; axes (theta_i, theta_o, phi), phi the azimuth of w_o from the mirror direction of w_i"));
}

}  // namespace rb
