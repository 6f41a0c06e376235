#include <cstdint>

#include "io_out/dataset_writing.h"
#include "io_out/groups.h"

namespace rb {

void write_plane_group(const h5::Group& root, const PlaneCut& cut, const EmbrechtsModel& model) {
  const h5::Group g = root.create_group("plane");
  g.set_attribute("s", model.params().s);
  g.set_attribute("n", model.params().ior.n);
  g.set_attribute("theta1_deg", cut.theta1_deg);
  g.set_attribute("relative_target", cut.relative);
  g.set_attribute("seed", static_cast<std::int64_t>(cut.seed));
  g.set_attribute("points_at_budget", static_cast<std::int64_t>(cut.points_at_budget));
  g.set_attribute("description", std::string("luminance factor beta_L = pi q in the plane of incidence; "
                                             "theta2 > 0 forward (specular side), < 0 backscattering"));
  const hsize_t n = cut.theta2_deg.size();
  const h5::Dataset d_t = write_scale_1d(g, "theta2_deg", cut.theta2_deg, "deg");
  for (auto [name, data] : {std::pair{"first", &cut.first}, std::pair{"second", &cut.second},
                            std::pair{"second_stderr", &cut.second_std_error}}) {
    h5::Dataset d = h5::write_dataset(g, name, {n}, data->data());
    d.set_units("1");
    h5::attach_scale(d, 0, d_t);
  }
  const std::vector<std::int64_t> paths(cut.paths.begin(), cut.paths.end());
  h5::Dataset d_p = h5::write_dataset(g, "paths", {n}, paths.data());
  h5::attach_scale(d_p, 0, d_t);
}

}  // namespace rb
