// roadbrdf fit TABLE [-o FIT.h5] [--alpha DEG...] [--model NAME] [--volume lambertian|rough_diffuse]
//                    [--single-scattering] [--knots K]
//                    [--smoothness X] [--weight-s1 W] [--weight-q0 W] [--holdout N] [--residual log|q0-weighted]
//                    [--loss none|huber|cauchy] [--loss-scale X] [--shadowing NAME] [--starts N] [--threads N]
//                    [--scene-out FILE.json] [--rtables-out FILE] [--format F] [--scene-alpha DEG...] [--quiet]
//                    [--road ROAD.json] [--markdown-row]
// Fits the model to a measured r-table, or to every observation angle of a table file at once (any format of
// io_in/rtable_files.h: .csv .txt .dat .rtb .h5; Radiance and HDF5 files carry several angles), and prints the
// report; --rtables-out writes the fitted model's tables in any format (--format, else from the extension). Three parts: the options (parsed into FitCliOptions), the
// measured tables (the readers), the fit and its outputs.
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>
#include <fstream>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cli/atlas_starts.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/road_run.h"
#include "cli/validators.h"
#include "cli/rtable_options.h"
#include "io_in/rtable_files.h"
#include "grids/rtable.h"
#include "model/standard_grid.h"
#include "io_in/rtable_h5.h"
#include "storage/text_output.h"

#ifdef ROADBRDF_HAVE_FIT
#include "fit/fit_file.h"
#include "fit/fit_rtable.h"
#endif

namespace rb::cli {

namespace {

// ---- Options ------------------------------------------------------------------------------------------------

struct FitCliOptions {
  std::string table, output, residual = "log", loss = "none", model = "gaussian", scene_out, rtables_out,
      shadowing = "embrechts_eq4", volume = "lambertian", format, atlas, road;
  double loss_scale = 0.1, smoothness = -1.0, weight_s1 = 0.0, weight_q0 = 0.0;
  std::vector<double> alphas;  // empty: every angle of the file (text formats: 1 deg)
  std::vector<double> index_prior;  // empty or (mean, sigma)
  int starts = 3, threads = 2, knots = 0, holdout = 0, holdout_offset = 1;
  std::vector<double> scene_alphas{1.0, 2.29, 5.0, 10.0};
  bool quiet = false, markdown_row = false, single_scattering = false, phase_asymmetry = false;
  std::string density_steps = "monotone";
};

void add_fit_options(CLI::App& app, FitCliOptions& opt) {
  app.add_option("table", opt.table, "measured r-table: .csv, .txt (CIE text), .rtb (DIALux) or .h5 (roadbrdf)")->check(non_empty_path())
      ->required();
  app.add_option("-o,--output", opt.output, "write the fit (parameters, tables, residuals, report) to this HDF5 file")->check(non_empty_path());
  app.add_option("--alpha", opt.alphas,
                 "observation angles of the table in degrees: for .h5 the angles of the file to fit at once (default: "
                 "every angle of the file), for text formats the table's angle (default 1)")
      ->check(finite_range(1e-6, 89.999));
  app.add_option("--model", opt.model, "slope distribution: gaussian (default), student_t, two_gaussians, tabulated "
                                       "(a density learned from the table)");
  app.add_option("--volume", opt.volume, "volume lobe: lambertian (eq. (1), default) or rough_diffuse (its roughness fitted)")
      ->check(CLI::IsMember({"lambertian", "rough_diffuse"}));
  app.add_flag("--single-scattering", opt.single_scattering,
               "also fit the share t in [0, 1] of the single-scattering (Lommel-Seeliger) volume lobe, mixed into the "
               "lobe of --volume");
  app.add_flag("--phase-asymmetry", opt.phase_asymmetry,
               "with --single-scattering: also fit the asymmetry g in [-0.95, 0.95] of the single scatterers' "
               "Henyey-Greenstein phase function (default: isotropic, g = 0)");
  app.add_option("--knots", opt.knots, "tabulated: number of knots of the density, 6 to 40 (default: chosen among 6, 9, 13, 20)")
      ->check(CLI::Range(6, 40));
  app.add_option("--density-steps", opt.density_steps,
                 "tabulated: monotone (default: the density never rises with the slope) or free (the monotone fit "
                 "refined with its steps free: it may rise again between knots, a shoulder of inclined faces)")
      ->check(CLI::IsMember({"monotone", "free"}));
  app.add_option("--smoothness", opt.smoothness, "tabulated: weight of the smoothness penalty (default 1e-2)")
      ->check(finite_range(0.0, 1e6));
  app.add_option("--weight-s1", opt.weight_s1, "weight of ln(S1 fitted / S1 measured) in the objective (default 0)")
      ->check(finite_range(0.0, 1e6));
  app.add_option("--weight-q0", opt.weight_q0, "weight of ln(Q0 fitted / Q0 measured) in the objective (default 0)")
      ->check(finite_range(0.0, 1e6));
  app.add_option("--index-prior", opt.index_prior, "a Gaussian prior of n: MEAN SIGMA (default none)")
      ->expected(2)->check(finite_range(1e-3, 100.0));
  app.add_option("--holdout", opt.holdout, "hold out every N-th usable cell (N >= 2): not fitted, errors reported")
      ->check(CLI::Range(2, 1000000));
  app.add_option("--holdout-offset", opt.holdout_offset, "which cell of every N is held out, 0 to N-1 (default 1): "
                                                         "the folds of a cross-validation")
      ->check(CLI::Range(0, 999999));
  app.add_option("--residual", opt.residual, "log: relative error of every cell; q0-weighted: cells by their share of Q0")
      ->check(CLI::IsMember({"log", "q0-weighted"}));
  app.add_option("--loss", opt.loss, "robust loss")->check(CLI::IsMember({"none", "huber", "cauchy"}));
  app.add_option("--loss-scale", opt.loss_scale, "scale of the robust loss in residual units (default 0.1)")
      ->check(finite_range(1e-12, 1e12));
  app.add_option("--shadowing", opt.shadowing, "combination of the two shadowing factors (default embrechts_eq4)")
      ->check(CLI::IsMember({"embrechts_eq4", "smith_uncorrelated", "smith_height_correlated"}));
  app.add_option("--atlas", opt.atlas, "start from the entries of this atlas (roadbrdf atlas) nearest the table instead of "
                                       "the fixed pre-scan grid (Gaussian slopes, Lambertian volume)")->check(non_empty_path());
  app.add_option("--starts", opt.starts, "number of refined starting points (default 3)")->check(CLI::Range(1, 64));
  app.add_option("--threads", opt.threads, "threads for the model evaluations (default 2; results do not depend on it)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--scene-out", opt.scene_out, "also write the fitted surface as a scene JSON (any slope model)")->check(non_empty_path());
  app.add_option("--rtables-out", opt.rtables_out, "also write the fitted model's r-tables (any model; h5: the result-file layout)")->check(non_empty_path());
  app.add_option("--format", opt.format, std::string("format of --rtables-out: ") + kFormatHelp)->check(format_names());
  app.add_option("--scene-alpha", opt.scene_alphas,
                 "observation angles of --scene-out and --rtables-out (default 1 2.29 5 10)");
  app.add_option("--road", opt.road, "also compare the luminance this road (a road description, as `luminance` reads "
                                     "it; its surface is replaced) gets from each measured table and from its fit: "
                                     "delta L_avg, U0, Ul")->check(non_empty_path());
  app.add_flag("--quiet", opt.quiet, "print only the summary lines, not the residual map");
  app.add_flag("--markdown-row", opt.markdown_row,
               "print only the rows of tables/fit-quality.md: one per table, the parameters, one per knot count tried");
}

#ifndef ROADBRDF_HAVE_FIT
// This executable is built without Ceres (fast start-up); the fit lives in roadbrdf-fit beside it.
[[noreturn]] void run_companion() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path companion = self.parent_path() / "roadbrdf-fit";
  if (ec || !std::filesystem::exists(companion))
    throw BadInput("this build has no fit support (roadbrdf-fit not found beside roadbrdf; Ceres missing at build time?)");
  std::vector<std::string> args{companion.string()};
  for (size_t i = 1; i < g_argv.size(); ++i) args.push_back(g_argv[i]);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  // The fit's parallel regions (the finite differences of one Jacobian) are short and alternate with the solver's
  // serial steps: OpenMP's default spinning between them would keep the idle thread busy for nothing, which on a
  // shared machine slows the working one. Unless the user chose a policy, the companion's threads sleep instead.
  setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
  execv(companion.c_str(), argv.data());
  throw std::runtime_error("cannot run " + companion.string() + ": " + std::strerror(errno));
}
#else

// ---- Measured tables ----------------------------------------------------------------------------------------

// The measured tables with their observation angles: every angle of a file that holds several (HDF5, Radiance),
// or the one table of the other formats.
std::vector<MeasuredTable> measured_tables(const FitCliOptions& opt) {
  check_list_length("--alpha", opt.alphas.size(), 64);
  try {
    RtableReadOptions ro;
    if (opt.alphas.size() == 1) ro.observation_angle_deg = opt.alphas[0];  // the angle of a one-table format
    std::vector<MeasuredTable> all = read_rtable_angles(opt.table, ro);
    if (opt.alphas.empty()) return all;
    std::vector<MeasuredTable> chosen;
    for (double a : opt.alphas) chosen.push_back(select_observation_angle(all, a, opt.table));  // names those it has
    return chosen;
  } catch (const std::invalid_argument& e) {
    throw BadInput(fmt::format("{}: {} (use .csv, .txt, .cie, .dat, .rtb, .h5)", opt.table, e.what()));
  }
}

// ---- The fit and its outputs --------------------------------------------------------------------------------

FitOptions fit_options_of(const FitCliOptions& opt) {
  FitOptions fo;
  fo.residual = opt.residual == "log" ? FitResidual::log_r : FitResidual::q0_weighted;
  fo.loss = opt.loss == "huber" ? FitLoss::huber : opt.loss == "cauchy" ? FitLoss::cauchy : FitLoss::none;
  fo.loss_scale = opt.loss_scale;
  try {
    check_fit_slope_model(opt.model);
  } catch (const std::invalid_argument& e) {
    throw BadInput(fmt::format("--model: {}", e.what()));
  }
  if (opt.model != "tabulated" && (opt.knots != 0 || opt.smoothness >= 0.0 || opt.density_steps != "monotone"))
    throw BadInput("--knots, --smoothness and --density-steps apply to --model tabulated only");
  fo.free_density_steps = opt.density_steps == "free";
  fo.slope_model = opt.model;
  fo.shadowing = *shadowing_from_name(opt.shadowing);
  fo.volume = *volume_lobe_from_name(opt.volume);
  if (opt.phase_asymmetry && !opt.single_scattering)
    throw BadInput("--phase-asymmetry: needs --single-scattering (the asymmetry acts through the share of single "
                   "scattering)");
  fo.single_scattering = opt.single_scattering;
  fo.phase_asymmetry = opt.phase_asymmetry;
  fo.knots = opt.knots;
  fo.smoothness = opt.smoothness;
  fo.weight_s1 = opt.weight_s1;
  fo.weight_q0 = opt.weight_q0;
  fo.holdout = opt.holdout;
  fo.holdout_offset = opt.holdout_offset;
  if (opt.index_prior.size() == 2) {
    fo.index_prior_mean = opt.index_prior[0];
    fo.index_prior_sigma = opt.index_prior[1];
  }
  fo.starts = opt.starts;
  fo.threads = opt.threads;
  return fo;
}

// The rows of tables/fit-quality.md: one fit-quality row per table, the parameter row, and for a learned density
// one row per number of knots tried.
void print_markdown_rows(const FitResult& fit) {
  const std::string volume = fit_volume_name(fit);
  const std::string model = fit.slope_model + (volume == "lambertian" ? "" : " + " + volume);
  const std::vector<std::string> bounds = fit.parameters_at_bound();
  for (const FitTableReport& t : fit.tables) {
    const RoadIntegrals& m = t.measured_integrals;
    const RoadIntegrals& f = t.fitted_integrals;
    const double ds1 = f.S1 / m.S1 - 1.0;
    fmt::print("| {} | {} | {} | {:.1f} % | {:.0f} % | {:.3f} | {:.3f} | {:+.1f} % | {:.4f} | {:.4f} | {:.4f} | {:.4f} "
               "| {} / {} | {} | {} |",
               t.measured.name, model, fit_residual_name(fit.options.residual), 100 * t.rms_log_error,
               100 * t.max_relative_error, m.S1, f.S1, 100 * ds1, m.Q0, f.Q0, m.Qd, f.Qd, m.class_R + "/" + m.class_C,
               f.class_R + "/" + f.class_C, t.rms_log_error <= 0.10 ? "yes" : "**no**",
               std::abs(ds1) <= 0.05 ? "yes" : "**no**");
    if (t.road)  // --road: the road's luminance from the fitted table against the measured one's
      fmt::print(" {:+.1f} % | {:+.1f} % | {:+.1f} % |", 100 * t.road->delta_L_avg, 100 * t.road->delta_U0,
                 100 * t.road->delta_Ul);
    fmt::print("\n");
  }
  std::string params = fmt::format("| {} | {} |", fit.tables.front().measured.name, model);
  for (const FitParameter& p : fit.parameters) {
    if (p.name.rfind("w_", 0) == 0) continue;  // the learned density: its own table in FIT.h5
    params += p.at_bound ? fmt::format(" {:.4g} (at the {}) |", p.value, p.bound_note)
                         : fmt::format(" {:.4g} ± {:.2g} |", p.value, p.sigma);
    // The share's column stays: it was asked for, and its value is the bound 0 the fit without it stands for.
    // A dropped roughness's column too; the share's and the asymmetry's follow the lobe's last column.
    if (p.name == "f" && fit.volume_roughness_dropped) params += " 0 (dropped) |";
    const bool lobe_end = p.name == (fit.volume_roughness_dropped || fit.options.volume != VolumeLobeType::rough_diffuse
                                         ? "f" : "volume_roughness");
    if (lobe_end && fit.single_scattering_dropped) params += " 0 (dropped) |";
    if (lobe_end && fit.phase_asymmetry_dropped) params += " - (dropped) |";
  }
  if (!fit.knots.empty()) params += fmt::format(" {} |", fit.knots.size());
  params += fmt::format(" {} |", bounds.empty() ? std::string("none") : fmt::format("{}", fmt::join(bounds, "; ")));
  // No wall time here: the rows are regenerated and compared byte for byte (scripts/fit-timing.sh times the fits).
  fmt::print("{}\n", params);
  for (const KnotCandidate& k : fit.knot_candidates)
    fmt::print("| {} | {} | {:.1f} % | {} | {:.1f} | {:.1f} | {} |\n", fit.tables.front().measured.name, k.knots,
               100 * k.rms_log_error, std::isnan(k.holdout_rms_log_error) ? std::string("-") : fmt::format("{:.1f} %", 100 * k.holdout_rms_log_error),
               k.effective_parameters, k.criterion, static_cast<std::size_t>(k.knots) == fit.knots.size() ? "**chosen**" : "");
}

// The fitted model's tables in a text format, with the CIE staircase of the standard tables.
void write_fitted_tables_as(RtableFormat format, const std::string& path, const FitResult& fit,
                            const std::vector<double>& alphas) {
  const EmbrechtsModel model = fit.model();
  const RhoSurfTable rho(model);
  std::vector<MeasuredTable> tables;
  for (double a : alphas) {
    const RTable t = compute_rtable(model, rho, a);
    MeasuredTable m;
    m.name = fit.tables.front().measured.name + " (fit)";
    m.observation_angle_deg = a;
    m.tan_gamma.assign(kStandardTanGamma.begin(), kStandardTanGamma.end());
    m.beta_deg.assign(kStandardBetaDeg.begin(), kStandardBetaDeg.end());
    m.r = t.r;
    for (std::size_t k = 0; k < m.r.size(); ++k)
      if (!standard_tabulated(k / kStandardBetaCount, k % kStandardBetaCount)) m.r[k] = std::nan("");
    tables.push_back(std::move(m));
  }
  RtableWriteOptions wo;
  wo.format = format;
  write_rtable_angles(tables, path, wo);
}

// The road's luminance from the measured table and from the fitted one, each used as a design package uses a
// table (its r at every point of the road, the standard method): the relative differences fitted/measured - 1.
RoadLuminanceCompare road_comparison(const RoadRun& road) {
  return [road](const MeasuredTable& fitted, const MeasuredTable& measured) -> std::optional<RoadLuminanceDeltas> {
    RoadRun with_measured = road, with_fitted = road;
    with_measured.surface = surface_from_tables({measured}, "measured " + measured.name);
    with_fitted.surface = surface_from_tables({fitted}, "fitted " + measured.name);
    compute_luminance(with_measured);
    compute_luminance(with_fitted);
    const LuminanceField &m = with_measured.result.standard, &f = with_fitted.result.standard;
    auto relative = [](double fitted_value, double measured_value) {
      return measured_value != 0.0 ? fitted_value / measured_value - 1.0 : std::nan("");
    };
    RoadLuminanceDeltas d;
    d.road = road.road.setup.name;
    d.delta_L_avg = relative(f.L_avg, m.L_avg);
    d.delta_U0 = relative(f.U0, m.U0);
    d.delta_Ul = relative(f.Ul, m.Ul);
    return d;
  };
}

void write_fit_outputs(const FitCliOptions& opt, const FitResult& fit) {
  const bool say = !opt.quiet && !opt.markdown_row;
  if (!opt.output.empty()) {
    try {
      write_fit_file(opt.output, fit, opt.table);
    } catch (const std::invalid_argument& e) {
      throw BadInput(e.what());
    }
    if (say) fmt::print("wrote {}\n", opt.output);
  }
  if (!opt.rtables_out.empty()) {
    const RtableFormat format = output_rtable_format(opt.rtables_out, format_option(opt.format));
    if (format == RtableFormat::h5)
      write_fit_rtables(opt.rtables_out, fit, opt.scene_alphas);
    else
      write_fitted_tables_as(format, opt.rtables_out, fit, opt.scene_alphas);
    if (say) fmt::print("wrote {}\n", opt.rtables_out);
  }
  if (!opt.scene_out.empty()) {
    write_text_file(opt.scene_out, fit_scene_json(fit, opt.scene_alphas).dump(2) + "\n");
    if (say) fmt::print("wrote {}\n", opt.scene_out);
  }
}

int run_fit(const FitCliOptions& opt) {
  if (!opt.output.empty()) require_writable_output(opt.output);
  if (!opt.rtables_out.empty()) {
    require_writable_output(opt.rtables_out);
    try {
      const RtableFormat f = output_rtable_format(opt.rtables_out, format_option(opt.format));
      if (f != RtableFormat::h5 && f != RtableFormat::radiance && opt.scene_alphas.size() != 1)
        throw BadInput(fmt::format("--rtables-out {}: the {} format holds one observation angle; give one --scene-alpha "
                                   "(or use radiance or h5)",
                                   opt.rtables_out, rtable_format_name(f)));
    } catch (const std::invalid_argument& e) {
      throw BadInput(fmt::format("--rtables-out {}: {}", opt.rtables_out, e.what()));
    }
  }
  if (!opt.scene_out.empty()) require_writable_output(opt.scene_out);
  for (double a : opt.scene_alphas)
    if (!(a > 0.0 && a < 90.0)) throw BadInput(fmt::format("--scene-alpha {} is out of range: allowed (0, 90)", a));
  FitOptions fo = fit_options_of(opt);
  const std::vector<MeasuredTable> tables = measured_tables(opt);
  std::optional<RoadRun> road;  // read and checked before the fit: bad input costs no computation
  if (!opt.road.empty()) road = load_road(opt.road);
  if (!opt.atlas.empty()) {
    if (opt.model != "gaussian" || opt.volume != "lambertian")
      throw BadInput("--atlas: starts a fit of --model gaussian with --volume lambertian only");
    const AtlasStarts near = nearest_atlas_entries(opt.atlas, tables, fo.shadowing, static_cast<std::size_t>(opt.starts));
    for (const AtlasStart& a : near.starts) fo.start_points.push_back({a.n, a.f, a.alpha_v, a.s});
    if (!opt.markdown_row)
      fmt::print("starts: the {} of {} atlas parameter sets nearest the table by {} (rms log distance {:.3f} .. {:.3f})\n",
                 near.starts.size(), near.candidates, near.measure, near.starts.front().distance,
                 near.starts.back().distance);
  }
  FitResult fit;
  try {
    fit = fit_rtables(tables, fo);
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  if (road) compare_road_luminance(fit, road_comparison(*road));
  if (opt.markdown_row) print_markdown_rows(fit);
  else fmt::print("{}", format_fit_report(fit, opt.quiet));
  write_fit_outputs(opt, fit);
  return kExitOk;
}
#endif
}  // namespace

Action add_fit_command(CLI::App& app) {
  auto opt = std::make_shared<FitCliOptions>();
  add_fit_options(app, *opt);
  return [opt]() -> int {
#ifndef ROADBRDF_HAVE_FIT
    run_companion();
#else
    return run_fit(*opt);
#endif
  };
}

}  // namespace rb::cli
