#include "io_out/luminance_file.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "io_out/dataset_writing.h"
#include "storage/atomic_file.h"

namespace rb {

namespace {

struct Scales {
  h5::Dataset observer, x, y;
};

h5::Dataset per_observer(const h5::Group& g, const std::string& name, const std::vector<double>& v, const char* units,
                         const Scales& s) {
  require_finite(v, name.c_str());
  h5::Dataset d = write_1d(g, name, v, units);
  h5::attach_scale(d, 0, s.observer);
  return d;
}

void write_field(const h5::Group& root, const LuminanceField& f, const RoadLuminanceResult& r, const Scales& s) {
  const h5::Group g = root.create_group(f.method);
  const std::size_t no = r.observers.size(), nx = r.grid.x_m.size(), ny = r.grid.y_m.size();
  require_finite(f.L, "L");
  const h5::Dataset l = h5::write_dataset(g, "L", {no, nx, ny}, f.L.data());
  l.set_units("cd m^-2");
  const h5::Dataset a = h5::write_dataset(g, "alpha_deg", {no, nx, ny}, f.alpha_deg.data());
  a.set_units("deg");
  for (const h5::Dataset* d : {&l, &a}) {
    h5::attach_scale(*d, 0, s.observer);
    h5::attach_scale(*d, 1, s.x);
    h5::attach_scale(*d, 2, s.y);
  }
  std::vector<double> l_avg, u0, ul, ti, lv, eye_x;
  for (const LaneFigures& lane : f.lanes) {
    l_avg.push_back(lane.L_avg);
    u0.push_back(lane.U0);
    ul.push_back(lane.Ul);
    ti.push_back(lane.TI);
    lv.push_back(lane.L_v);
    eye_x.push_back(lane.TI_eye_x_m);
  }
  per_observer(g, "L_avg", l_avg, "cd m^-2", s);
  per_observer(g, "U0", u0, "1", s);
  per_observer(g, "Ul", ul, "1", s);
  per_observer(g, "TI", ti, "%", s);
  per_observer(g, "L_v", lv, "cd m^-2", s);
  per_observer(g, "TI_eye_x_m", eye_x, "m", s);
  g.set_attribute("L_avg", f.L_avg);
  g.set_attribute("U0", f.U0);
  g.set_attribute("Ul", f.Ul);
  g.set_attribute("TI", f.TI);
  g.set_attribute("points_outside_angles", static_cast<std::int64_t>(f.points_outside_angles));
}

void write_setup(const h5::Group& g, const RoadSetup& s, const LuminanceInputs& in) {
  g.set_attribute("road_name", s.name);
  g.set_attribute("lanes", static_cast<std::int64_t>(s.carriageway.lanes));
  g.set_attribute("lane_width_m", s.carriageway.lane_width_m);
  g.set_attribute("arrangement", std::string(arrangement_name(s.luminaires.arrangement)));
  g.set_attribute("spacing_m", s.luminaires.spacing_m);
  g.set_attribute("mounting_height_m", s.luminaires.mounting_height_m);
  g.set_attribute("overhang_m", s.luminaires.overhang_m);
  g.set_attribute("tilt_deg", s.luminaires.tilt_deg);
  g.set_attribute("maintenance_factor", s.luminaires.maintenance_factor);
  g.set_attribute("eye_height_m", s.observer.eye_height_m);
  g.set_attribute("observer_distance_m", s.observer.distance_m);
  g.set_attribute("standard_observation_angle_deg", s.observer.standard_observation_angle_deg);
  g.set_attribute("surface", in.surface);
  g.set_attribute("photometry", in.photometry);
  g.set_attribute("surface_observation_angles_deg", in.surface_angles_deg);
}

}  // namespace

void write_luminance_file(const std::string& path, const RoadSetup& setup, const RoadLuminanceResult& r,
                          const LuminanceInputs& inputs, const ToolProvenance& provenance) {
  if (r.E_h.size() != r.grid.size()) throw std::invalid_argument("luminance file: E_h does not match the grid");
  require_finite(r.E_h, "E_h");
  AtomicOutputPath out(path);
  {
    h5::File file = h5::File::create(out.temporary().string());
    {
      const h5::Group root = file.root();
      root.set_attribute("file_kind", std::string(kRoadLuminanceKind));
      const h5::Group g = root.create_group("luminance");
      write_setup(g, setup, inputs);
      std::vector<double> observer_y;
      std::vector<std::int64_t> lanes;
      for (const Observer& o : r.observers) {
        observer_y.push_back(o.eye.y);
        lanes.push_back(o.lane);
      }
      Scales s{write_scale_1d(g, "observer_y_m", observer_y, "m"), write_scale_1d(g, "x_m", r.grid.x_m, "m"),
               write_scale_1d(g, "y_m", r.grid.y_m, "m")};
      std::vector<std::int64_t> lane_of_y(r.grid.lane_of_y.begin(), r.grid.lane_of_y.end());
      const h5::Dataset d_lane = h5::write_dataset(g, "lane_of_y", {lane_of_y.size()}, lane_of_y.data());
      d_lane.set_units("1");
      h5::attach_scale(d_lane, 0, s.y);
      const h5::Dataset d_obs_lane = h5::write_dataset(g, "observer_lane", {lanes.size()}, lanes.data());
      d_obs_lane.set_units("1");
      h5::attach_scale(d_obs_lane, 0, s.observer);
      const h5::Dataset e = h5::write_dataset(g, "E_h", {r.grid.x_m.size(), r.grid.y_m.size()}, r.E_h.data());
      e.set_units("lx");
      h5::attach_scale(e, 0, s.x);
      h5::attach_scale(e, 1, s.y);
      write_field(g, r.standard, r, s);
      if (r.actual) write_field(g, *r.actual, r, s);
      write_tool_provenance(root, provenance);
    }
    file.close();
  }
  out.commit();
}

}  // namespace rb
