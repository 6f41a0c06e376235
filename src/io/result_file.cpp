#include "io/result_file.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "grids/standard_grid.h"
#include "io/atomic_file.h"
#include "io/chunk_codec.h"
#include "io/hdf5.h"
#include "version.h"

namespace rb {

std::string utc_timestamp() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

namespace {

void require_finite(const std::vector<double>& v, const char* what) {
  for (double x : v)
    if (!std::isfinite(x)) throw std::runtime_error(std::string("internal error: non-finite value in ") + what);
}

h5::Dataset write_1d(const h5::Group& g, const std::string& name, const std::vector<double>& v, const char* units) {
  h5::Dataset d = h5::write_dataset(g, name, {v.size()}, v.data());
  d.set_units(units);
  return d;
}

// /rtable/terms/second_order and its standard error (present together, only when computed), with the summary
// of the error control as attributes of second_order: the worst cell over all tables and the budget.
template <class Attach>
void write_second_order_terms(const h5::Group& terms, const std::vector<RTable>& tables,
                              const SecondOrderSettings& settings, const std::vector<hsize_t>& shape, Attach attach3) {
  if (tables.empty() || tables.front().second_order.empty()) return;
  const size_t cells = kStandardTanCount * kStandardBetaCount;
  std::vector<double> value(tables.size() * cells), error(tables.size() * cells);
  double worst = -1, worst_alpha = 0, worst_tan = 0, worst_beta = 0, rho_error = 0, seconds = 0;
  std::int64_t at_budget = 0, paths = 0;
  nlohmann::json per_table = nlohmann::json::array();
  for (size_t a = 0; a < tables.size(); ++a) {
    const SecondOrderTerms& so = tables[a].second_order;
    if (so.value.size() != cells) throw std::runtime_error("internal error: r-table without its second-order term");
    std::copy(so.value.begin(), so.value.end(), value.begin() + a * cells);
    std::copy(so.std_error.begin(), so.std_error.end(), error.begin() + a * cells);
    const double tan_w = so.worst_cell >= 0 ? kStandardTanGamma[so.worst_cell / kStandardBetaCount] : 0.0;
    const double beta_w = so.worst_cell >= 0 ? kStandardBetaDeg[so.worst_cell % kStandardBetaCount] : 0.0;
    if (so.worst_relative_std_error > worst) {
      worst = so.worst_relative_std_error;
      worst_alpha = tables[a].observation_angle_deg;
      worst_tan = tan_w;
      worst_beta = beta_w;
    }
    at_budget += so.cells_at_budget;
    paths += so.total_paths;
    seconds += so.seconds;
    rho_error = std::max(rho_error, so.rho_surf_correction_max_std_error);
    per_table.push_back({{"observation_angle_deg", tables[a].observation_angle_deg},
                         {"worst_relative_stderr", so.worst_relative_std_error},
                         {"worst_tan_gamma", tan_w},
                         {"worst_beta_deg", beta_w},
                         {"cells_at_budget", so.cells_at_budget},
                         {"total_paths", so.total_paths},
                         {"seconds", so.seconds},
                         {"rho_surf_correction_observer", so.rho_surf_correction_observer}});
  }
  require_finite(value, "/rtable/terms/second_order");
  require_finite(error, "/rtable/terms/second_order_stderr");
  h5::Dataset d = h5::write_dataset(terms, "second_order", shape, value.data());
  d.set_units("sr^-1");
  attach3(d);
  d.set_attribute("worst_relative_stderr", std::max(0.0, worst));
  d.set_attribute("worst_observation_angle_deg", worst_alpha);
  d.set_attribute("worst_tan_gamma", worst_tan);
  d.set_attribute("worst_beta_deg", worst_beta);
  d.set_attribute("cells_at_budget", at_budget);
  d.set_attribute("total_paths", paths);
  d.set_attribute("seconds", seconds);
  d.set_attribute("target_relative", settings.relative);
  d.set_attribute("target_absolute", settings.absolute);
  d.set_attribute("max_paths", static_cast<std::int64_t>(settings.max_paths));
  d.set_attribute("rho_surf_correction_max_stderr", rho_error);
  d.set_attribute("summary_json", per_table.dump());
  h5::Dataset e = h5::write_dataset(terms, "second_order_stderr", shape, error.data());
  e.set_units("sr^-1");
  attach3(e);
}

void write_rtables(const h5::Group& root, const std::vector<RTable>& tables, const SecondOrderSettings& second) {
  const h5::Group g = root.create_group("rtable");
  const size_t na = tables.size(), nt = kStandardTanCount, nb = kStandardBetaCount;
  std::vector<double> angles(na), r(na * nt * nb), rough(na * nt * nb), volume(na * nt * nb);
  std::vector<double> q0(na), qd(na), s1(na), s2(na), q0x(na), qdx(na);
  nlohmann::json classes = nlohmann::json::array();
  for (size_t a = 0; a < na; ++a) {
    const RTable& t = tables[a];
    angles[a] = t.observation_angle_deg;
    std::copy(t.r.begin(), t.r.end(), r.begin() + a * nt * nb);
    std::copy(t.rough.begin(), t.rough.end(), rough.begin() + a * nt * nb);
    std::copy(t.volume.begin(), t.volume.end(), volume.begin() + a * nt * nb);
    q0[a] = t.integrals.Q0;
    qd[a] = t.integrals.Qd;
    s1[a] = t.integrals.S1;
    s2[a] = t.integrals.S2;
    q0x[a] = t.exact.Q0;
    qdx[a] = t.exact.Qd;
    classes.push_back({{"observation_angle_deg", t.observation_angle_deg},
                       {"R", t.integrals.class_R},
                       {"N", t.integrals.class_N},
                       {"C", t.integrals.class_C}});
  }
  require_finite(r, "/rtable/r");
  const std::vector<hsize_t> shape{na, nt, nb};
  const h5::Dataset d_alpha = write_1d(g, "observation_angle_deg", angles, "deg");
  const h5::Dataset d_tan = write_1d(g, "tan_gamma", {kStandardTanGamma.begin(), kStandardTanGamma.end()}, "1");
  const h5::Dataset d_beta = write_1d(g, "beta_deg", {kStandardBetaDeg.begin(), kStandardBetaDeg.end()}, "deg");
  h5::make_scale(d_alpha, "observation_angle_deg");
  h5::make_scale(d_tan, "tan_gamma");
  h5::make_scale(d_beta, "beta_deg");
  auto attach3 = [&](const h5::Dataset& d) {
    h5::attach_scale(d, 0, d_alpha);
    h5::attach_scale(d, 1, d_tan);
    h5::attach_scale(d, 2, d_beta);
  };
  h5::Dataset d_r = h5::write_dataset(g, "r", shape, r.data());
  d_r.set_units("sr^-1");
  attach3(d_r);
  const h5::Group terms = g.create_group("terms");
  for (auto [name, data] : {std::pair{"rough", &rough}, std::pair{"volume", &volume}}) {
    h5::Dataset d = h5::write_dataset(terms, name, shape, data->data());
    d.set_units("sr^-1");
    attach3(d);
  }
  write_second_order_terms(terms, tables, second, shape, attach3);
  const std::vector<unsigned char> mask = standard_tabulated_mask();
  const std::vector<std::uint8_t> mask8(mask.begin(), mask.end());
  h5::Dataset d_mask = h5::write_dataset(g, "tabulated", {nt, nb}, mask8.data());
  h5::attach_scale(d_mask, 0, d_tan);
  h5::attach_scale(d_mask, 1, d_beta);
  for (auto [name, data, units] : {std::tuple{"Q0", &q0, "sr^-1"}, std::tuple{"Qd", &qd, "sr^-1"},
                                   std::tuple{"S1", &s1, "1"}, std::tuple{"S2", &s2, "1"},
                                   std::tuple{"Q0_exact", &q0x, "sr^-1"}, std::tuple{"Qd_exact", &qdx, "sr^-1"}}) {
    h5::Dataset d = write_1d(g, name, *data, units);
    h5::attach_scale(d, 0, d_alpha);
  }
  g.set_attribute("class_R", tables.front().integrals.class_R);
  g.set_attribute("class_N", tables.front().integrals.class_N);
  g.set_attribute("class_C", tables.front().integrals.class_C);
  g.set_attribute("classes_json", classes.dump());
}

void write_brdf(const h5::Group& root, const BrdfGrid& grid) {
  const h5::Group g = root.create_group("brdf");
  const size_t ni = grid.axes.theta_i_deg.size(), no = grid.axes.theta_o_deg.size(), np = grid.axes.phi_deg.size();
  const h5::Dataset d_ti = write_1d(g, "theta_i_deg", grid.axes.theta_i_deg, "deg");
  const h5::Dataset d_to = write_1d(g, "theta_o_deg", grid.axes.theta_o_deg, "deg");
  const h5::Dataset d_phi = write_1d(g, "phi_deg", grid.axes.phi_deg, "deg");
  h5::make_scale(d_ti, "theta_i_deg");
  h5::make_scale(d_to, "theta_o_deg");
  h5::make_scale(d_phi, "phi_deg");
  // Chunks of whole phi rows for a block of theta_o: users slice by (theta_i, theta_o) pairs.
  h5::DatasetOptions opt;
  opt.chunk = {1, std::min<hsize_t>(no, 64), np};
  opt.deflate_level = 1;
  opt.shuffle = true;
  const h5::Group terms = g.create_group("terms");
  auto make3 = [&](const h5::Group& grp, const char* name) {
    h5::Dataset d = h5::create_dataset(grp, name, {ni, no, np}, "float64", opt);
    d.set_units("sr^-1");
    h5::attach_scale(d, 0, d_ti);
    h5::attach_scale(d, 1, d_to);
    h5::attach_scale(d, 2, d_phi);
    return d;
  };
  const h5::Dataset d_q = make3(g, "q"), d_rough = make3(terms, "rough"), d_volume = make3(terms, "volume");
  // Stream one theta_i plane at a time: q and the volume term are expanded from their factors only here. The
  // chunks of a plane are encoded in parallel (io/chunk_codec.h, level 1: the same fast coder as the 4D grid) and
  // stored as they are: HDF5's own deflate filter is single-threaded and took 2.9 s for the 3 x 47 MB of a 1-deg
  // grid, a hundred times the computing.
  const size_t rows = opt.chunk[1], chunks_per_plane = (no + rows - 1) / rows, chunk_cells = rows * np;
  const h5::Dataset* datasets[3] = {&d_rough, &d_volume, &d_q};
  std::vector<double> plane_q(no * np), plane_v(no * np);
  std::vector<EncodedChunk> chunks(3 * chunks_per_plane);
  for (size_t i = 0; i < ni; ++i) {
    const double* rough = grid.rough.data() + i * no * np;
    for (size_t o = 0; o < no; ++o) {
      const double v = grid.volume(i, o);
      for (size_t p = 0; p < np; ++p) {
        const double r = rough[o * np + p];
        if (!std::isfinite(r)) throw std::runtime_error("internal error: non-finite value in /brdf/terms/rough");
        plane_v[o * np + p] = v;
        plane_q[o * np + p] = r + v + (grid.second_order.empty() ? 0.0 : grid.second_order[grid.index(i, o, p)]);
      }
    }
    const double* planes[3] = {rough, plane_v.data(), plane_q.data()};
    bool finite = true;
#pragma omp parallel reduction(&& : finite)
    {
      ChunkEncoder encoder;
      std::vector<double> edge;  // a chunk that reaches past theta_o's end, padded with HDF5's fill value 0
#pragma omp for schedule(dynamic, 1)
      for (long c = 0; c < static_cast<long>(3 * chunks_per_plane); ++c) {
        const size_t k = static_cast<size_t>(c) / chunks_per_plane, b = static_cast<size_t>(c) % chunks_per_plane;
        const size_t first = b * rows, n_rows = std::min(rows, no - first);
        const double* src = planes[k] + first * np;
        if (n_rows < rows) {
          edge.assign(chunk_cells, 0.0);
          std::copy(src, src + n_rows * np, edge.begin());
          src = edge.data();
        }
        finite = encoder.encode(src, chunk_cells, StoredType::float64, 1, chunks[c]) && finite;
      }
    }
    if (!finite) throw std::runtime_error("internal error: non-finite value in /brdf");
    for (size_t c = 0; c < chunks.size(); ++c) {
      const size_t k = c / chunks_per_plane, b = c % chunks_per_plane;
      datasets[k]->write_chunk({i, b * rows, 0}, chunks[c].filter_mask, chunks[c].bytes.data(), chunks[c].bytes.size());
    }
  }
  if (!grid.second_order.empty()) {  // optional pair (layout: present_with)
    require_finite(grid.second_order, "/brdf/terms/second_order");
    const h5::Dataset d_so = make3(terms, "second_order"), d_se = make3(terms, "second_order_stderr");
    const std::vector<hsize_t> zero{0, 0, 0}, all{ni, no, np};
    d_so.write_slab(zero, all, grid.second_order.data());
    d_se.write_slab(zero, all, grid.second_order_stderr.data());
    d_so.set_attribute("worst_relative_stderr", grid.second_order_worst_relative_std_error);
    d_so.set_attribute("cells_at_budget", static_cast<std::int64_t>(grid.second_order_cells_at_budget));
  }
  h5::Dataset d_spec = write_1d(g, "specular_albedo", grid.specular_albedo, "1");
  h5::attach_scale(d_spec, 0, d_ti);
}

}  // namespace

void write_result_file(const std::string& path, const Scene& scene, const EmbrechtsModel& model,
                       const std::vector<RTable>& rtables, const BrdfGrid* brdf, const Provenance& provenance) {
  write_result_file(path, scene, model, rtables, brdf, provenance, {});
}

void write_result_file(const std::string& path, const Scene& scene, const EmbrechtsModel& model,
                       const std::vector<RTable>& rtables, const BrdfGrid* brdf, const Provenance& provenance,
                       const std::function<void(const h5::Group& root)>& extra) {
  AtomicOutputPath out(path);
  {
    h5::File file = h5::File::create(out.temporary().string());
    {
    const h5::Group root = file.root();
    write_result_groups(root, scene, model, rtables, brdf, provenance, extra);
    }  // every group and dataset handle is closed here, before the file
    file.close();
  }
  out.commit();
}

void write_rtable_group(const h5::Group& root, const Scene& scene, const std::vector<RTable>& rtables) {
  write_rtables(root, rtables, scene.second_order);
}

void write_result_groups(const h5::Group& root, const Scene& scene, const EmbrechtsModel& model,
                         const std::vector<RTable>& rtables, const BrdfGrid* brdf, const Provenance& provenance,
                         const std::function<void(const h5::Group& root)>& extra) {
    if (!rtables.empty()) write_rtables(root, rtables, scene.second_order);
    if (brdf) write_brdf(root, *brdf);
    if (extra) extra(root);

    const h5::Group surf = root.create_group("surface");
    const SurfaceParams& p = model.params();
    surf.set_attribute("n", p.ior.n);
    surf.set_attribute("k", p.ior.k);
    surf.set_attribute("s", p.s);
    surf.set_attribute("alpha_s", p.alpha_s);
    surf.set_attribute("alpha_sc", model.alpha_sc());
    surf.set_attribute("alpha_v", p.alpha_v);
    surf.set_attribute("slope_distribution", model.slopes().name());
    surf.set_attribute("slope_parameters", model.slopes().description());
    surf.set_attribute("alpha_sc_ref", model.slopes().energy_consistent_alpha_sc());
    surf.set_attribute("shadowing", shadowing_name(p.shadowing));

    const h5::Group prov = root.create_group("provenance");
    prov.set_attribute("tool_version", std::string(kToolVersion));
    prov.set_attribute("git_commit", std::string(kGitCommit));
    prov.set_attribute("scene_json", scene.source.dump());
    prov.set_attribute("effects", nlohmann::json(provenance.effects).dump());
    prov.set_attribute("tolerance", provenance.tolerance);
    prov.set_attribute("threads", static_cast<std::int64_t>(provenance.threads));
    prov.set_attribute("wall_time_s", provenance.wall_time_s);
    prov.set_attribute("created_utc", utc_timestamp());
    prov.set_attribute("seed", static_cast<std::int64_t>(scene.seed));
    if (!provenance.plan_json.empty()) {
      prov.set_attribute("plan", provenance.plan_json);
      nlohmann::json names = nlohmann::json::array();
      for (const Provenance::SkippedEffect& e : provenance.skipped) {
        names.push_back(e.name);
        prov.set_attribute("skipped_" + e.name + "_bound", e.bound);
        prov.set_attribute("skipped_" + e.name + "_bound_kind", e.bound_kind);
      }
      prov.set_attribute("skipped_effects", names.dump());
    }
}

}  // namespace rb
