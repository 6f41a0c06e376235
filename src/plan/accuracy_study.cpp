#include "plan/accuracy_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <omp.h>

#include "grids/brdf_grid.h"
#include "grids/rtable.h"
#include "grids/second_order.h"
#include "integrate/rho_surf.h"
#include "parallel/threads.h"
#include "parallel/stopwatch.h"

namespace rb {

namespace {
using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// Max over cells of |a - ref| / |ref| (cells where ref = 0 count by |a|, which is then 0 for a sane model).
double max_relative_difference(const std::vector<double>& a, const std::vector<double>& ref) {
  double worst = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    const double d = std::abs(a[k] - ref[k]);
    worst = std::max(worst, ref[k] != 0.0 ? d / std::abs(ref[k]) : d);
  }
  return worst;
}
double rms_relative_difference(const std::vector<double>& a, const std::vector<double>& ref) {
  double sum = 0.0;
  size_t n = 0;
  for (size_t k = 0; k < a.size(); ++k)
    if (ref[k] != 0.0) {
      const double d = (a[k] - ref[k]) / ref[k];
      sum += d * d;
      ++n;
    }
  return n ? std::sqrt(sum / n) : 0.0;
}
double relative_difference(double a, double ref) { return ref != 0.0 ? std::abs(a - ref) / std::abs(ref) : std::abs(a); }

void set_errors(AccuracyRow& row, const RTable& t, const RTable& ref) {
  row.max_rel_error_r = max_relative_difference(t.r, ref.r);
  row.rms_rel_error_r = rms_relative_difference(t.r, ref.r);
  row.rel_error_Q0 = relative_difference(t.integrals.Q0, ref.integrals.Q0);
  row.rel_error_Q0_exact = relative_difference(t.exact.Q0, ref.exact.Q0);
}

struct SecondOrderRun {
  RTable table;
  double seconds = 0;
};
SecondOrderRun run_second_order(const EmbrechtsModel& model, const RhoSurfTable& rho, double alpha_deg,
                                SecondOrderSettings so, int threads) {
  const auto t0 = Clock::now();
  const SecondOrderAlbedoCurve curve(model, so.seed, so.rho_nodes, so.rho_paths, threads);  // as the job (plan/job.cpp)
  SecondOrderRun run;
  run.table = compute_rtable_second_order(model, rho, alpha_deg, so, curve, threads);
  run.seconds = seconds_since(t0);
  return run;
}
// What every study of one run shares: the scene's model, the angle, the threads and the rows it adds to.
struct Study {
  const Scene& scene;
  const AccuracyLadder& ladder;
  std::shared_ptr<EmbrechtsModel> model;
  int threads = 1;
  const std::function<void(const std::string&)>& progress;
  std::vector<AccuracyRow> rows;

  double alpha() const { return ladder.observation_angle_deg; }
  int repeats() const { return std::max(1, ladder.repeats); }
  void add(AccuracyRow row) {
    if (progress)
      progress(fmt::format("{} {:g}: error r {:.3g}, Q0 {:.3g}, {:.4f} s", row.study, row.parameter,
                           row.max_rel_error_r, row.rel_error_Q0, row.wall_s));
    rows.push_back(std::move(row));
  }
  // The first-order table at tolerance tol, rebuilt `repeats` times (the cache included): the last table and the
  // median wall time.
  RTable timed_first_order(double tol, double& seconds, int& runs) const {
    std::vector<double> times;
    RTable t;
    for (int k = 0; k < repeats(); ++k) {
      const auto t0 = Clock::now();
      const RhoSurfTable rho(*model, tol, threads);
      t = compute_rtable(*model, rho, alpha());
      times.push_back(seconds_since(t0));
    }
    seconds = median(times);
    runs = static_cast<int>(times.size());
    return t;
  }
};

AccuracyRow row_of(const char* study, double parameter, double cells) {
  AccuracyRow row;
  row.study = study;
  row.parameter = parameter;
  row.cells = cells;
  return row;
}

// Quadrature: every rung against the reference tolerance (median of repeats; every run rebuilds the cache).
void study_quadrature(Study& st, const RTable& ref) {
  for (double tol : st.ladder.quadrature) {
    AccuracyRow row = row_of("quadrature", tol, 580);
    const RTable t = st.timed_first_order(tol, row.wall_s, row.runs);
    set_errors(row, t, ref);
    st.add(row);
  }
}

void add_second_order_row(Study& st, const char* study, double parameter, const SecondOrderRun& run,
                          const RTable& reference) {
  AccuracyRow row = row_of(study, parameter, 580);
  set_errors(row, run.table, reference);
  row.wall_s = run.seconds;
  row.reported_stderr = run.table.second_order.worst_relative_std_error;
  row.paths = run.table.second_order.total_paths;
  st.add(row);
}

// Second order at each target, and the cost of the scattering order, against a tight reference of its own seed.
void study_second_order(Study& st, const RhoSurfTable& rho_ref, const RhoSurfTable& rho_scene) {
  const AccuracyLadder& ladder = st.ladder;
  SecondOrderSettings base = st.scene.second_order;
  base.enabled = true;
  SecondOrderSettings so_ref = base;
  so_ref.relative = ladder.so_reference_relative;
  const long min_paths = ladder.so_min_paths > 0 ? ladder.so_min_paths : base.min_paths;
  so_ref.min_paths = std::max(min_paths, base.min_paths);
  so_ref.rho_paths = base.rho_paths * 4;
  so_ref.seed = st.scene.seed + 1000003;  // independent of the rungs' paths
  const SecondOrderRun reference = run_second_order(*st.model, rho_ref, st.alpha(), so_ref, st.threads);
  if (st.progress)
    st.progress(fmt::format("second-order reference at {:g}: {:.2f} s", so_ref.relative, reference.seconds));
  for (double rel : ladder.second_order) {
    SecondOrderSettings so = base;
    so.relative = rel;
    so.min_paths = min_paths;
    add_second_order_row(st, "second_order", rel, run_second_order(*st.model, rho_scene, st.alpha(), so, st.threads),
                         reference.table);
  }
  if (!ladder.order) return;
  AccuracyRow one = row_of("order", 1, 580);
  const RTable first = st.timed_first_order(st.scene.tolerance, one.wall_s, one.runs);
  set_errors(one, first, reference.table);  // what first order leaves out
  st.add(one);
  const auto t0 = Clock::now();
  const RhoSurfTable rho(*st.model, st.scene.tolerance, st.threads);
  SecondOrderRun two = run_second_order(*st.model, rho, st.alpha(), base, st.threads);
  two.seconds = seconds_since(t0);  // with the cache, as the first-order rung
  add_second_order_row(st, "order", 2, two, reference.table);
}

void study_grid(Study& st, const RhoSurfTable& rho_scene) {
  for (double step : st.ladder.grid_steps) {
    const AngularAxes axes = uniform_isotropic_axes(step, step);
    std::vector<double> times;
    for (int k = 0; k < st.repeats(); ++k) {
      const auto t0 = Clock::now();
      const BrdfGrid g = compute_brdf_grid(*st.model, rho_scene, axes, st.threads);
      times.push_back(seconds_since(t0));
    }
    AccuracyRow row = row_of("grid", step, static_cast<double>(axes.cells()));
    row.wall_s = median(times);
    row.runs = static_cast<int>(times.size());
    st.add(row);
  }
}
}  // namespace

std::vector<AccuracyRow> run_accuracy_study(const Scene& scene, const AccuracyLadder& ladder,
                                            const std::function<void(const std::string&)>& progress) {
  Study st{scene, ladder, make_model(scene), resolve_threads(ladder.threads > 0 ? ladder.threads : scene.threads),
           progress, {}};
  const RhoSurfTable rho_ref(*st.model, ladder.reference_tolerance, st.threads);
  study_quadrature(st, compute_rtable(*st.model, rho_ref, st.alpha()));
  const bool walk = st.model->rough_amplitude() > 0;
  const RhoSurfTable rho_scene(*st.model, scene.tolerance, st.threads);
  if (walk && (!ladder.second_order.empty() || ladder.order)) study_second_order(st, rho_ref, rho_scene);
  if (st.model->slopes().is_isotropic()) study_grid(st, rho_scene);
  return st.rows;
}

std::string accuracy_csv(const std::vector<AccuracyRow>& rows) {
  auto num = [](double v) { return v < 0 ? std::string() : fmt::format("{:.6g}", v); };
  std::string s =
      "study,parameter,cells,max_rel_error_r,rms_rel_error_r,rel_error_Q0,rel_error_Q0_exact,wall_s,runs,"
      "reported_stderr,paths\n";
  for (const AccuracyRow& r : rows)
    s += fmt::format("{},{:g},{:.0f},{},{},{},{},{:.6g},{},{},{}\n", r.study, r.parameter, r.cells,
                     num(r.max_rel_error_r), num(r.rms_rel_error_r), num(r.rel_error_Q0), num(r.rel_error_Q0_exact), r.wall_s, r.runs, num(r.reported_stderr),
                     r.paths > 0 ? std::to_string(r.paths) : std::string());
  return s;
}

}  // namespace rb
