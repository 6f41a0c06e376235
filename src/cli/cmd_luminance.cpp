// roadbrdf luminance ROAD.json [-o OUT.h5] [--png MAP.png] [--json] [--quiet] [--threads N] [--plot-script PATH]
// Road luminance of an installation by EN 13201-3 / CIE 140 (road/road_luminance.h; docs/road-luminance.md): the
// summary on stdout (or JSON), the grids and figures as HDF5, a luminance map as PNG.
#include <chrono>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/resources.h"
#include "cli/road_run.h"
#include "cli/validators.h"
#include "io_out/luminance_file.h"
#include "parallel/stopwatch.h"

namespace rb::cli {

namespace {

struct LuminanceOptions {
  std::string road, output, png, plot_script;
  bool json = false, quiet = false;
  int threads = -1;
};

nlohmann::json field_plot(const LuminanceField& f) {
  nlohmann::json lanes = nlohmann::json::array();
  for (const LaneFigures& l : f.lanes) lanes.push_back({{"L_avg", l.L_avg}, {"U0", l.U0}, {"Ul", l.Ul}, {"TI", l.TI}});
  return {{"method", f.method}, {"L", f.L}, {"lanes", lanes}};
}

nlohmann::json plot_request(const RoadRun& run) {
  const RoadLuminanceResult& r = run.result;
  nlohmann::json observers = nlohmann::json::array();
  for (const Observer& o : r.observers) observers.push_back({{"lane", o.lane + 1}, {"y_m", o.eye.y}});
  nlohmann::json fields = nlohmann::json::array({field_plot(r.standard)});
  if (r.actual) fields.push_back(field_plot(*r.actual));
  return {{"kind", "luminance"},
          {"title", fmt::format("{} ({})", run.road.setup.name, run.surface.description)},
          {"x_m", r.grid.x_m},
          {"y_m", r.grid.y_m},
          {"lanes", run.road.setup.carriageway.lanes},
          {"lane_width_m", run.road.setup.carriageway.lane_width_m},
          {"observers", observers},
          {"fields", fields}};
}

std::string command_line() {
  std::string s;
  for (const std::string& a : g_argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

}  // namespace

Action add_luminance_command(CLI::App& app) {
  auto opt = std::make_shared<LuminanceOptions>();
  app.add_option("road", opt->road, "road description (JSON, schemas/road.schema.json)")->check(non_empty_path())->required();
  app.add_option("-o,--output", opt->output, "write the grids and figures to this HDF5 file")->check(non_empty_path());
  app.add_option("--png", opt->png, "draw the luminance map to this PNG file (python3 + matplotlib)")->check(non_empty_path());
  app.add_flag("--json", opt->json, "print the figures as JSON instead of the summary");
  app.add_flag("--quiet", opt->quiet, "no progress while a scene's tables are computed");
  app.add_option("--threads", opt->threads, "threads for a scene's tables (0 = all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--plot-script", opt->plot_script, "path of scripts/plot_tables.py (found automatically)");
  return [opt]() {
    const auto t0 = std::chrono::steady_clock::now();
    if (!opt->output.empty()) require_writable_output(opt->output);
    if (!opt->png.empty()) require_writable_output(opt->png);
    RoadRun run = load_road(opt->road);
    run.surface = load_road_surface(run, opt->threads, make_progress(opt->quiet));
    compute_luminance(run);
    if (opt->json)
      fmt::print("{}\n", luminance_json(run).dump(2));
    else
      fmt::print("{}", format_luminance_summary(run));
    if (!opt->output.empty()) {
      ToolProvenance prov;
      prov.command = command_line();
      prov.source = run.road.photometry.string() + "; " + run.surface.description;
      prov.given_json = run.road.given.dump();
      prov.wall_time_s = seconds_since(t0);
      const LuminanceInputs inputs{run.surface.description, run.photometry, run.surface.angles_deg};
      write_output(opt->output, [&] { write_luminance_file(opt->output, run.road.setup, run.result, inputs, prov); });
      if (!opt->json) fmt::print("wrote {}\n", opt->output);
    }
    if (!opt->png.empty()) {
      const std::string problem = draw_plot(plot_request(run), opt->png, opt->plot_script);
      if (!problem.empty())
        fmt::print(stderr, "roadbrdf luminance: no plot: {}; the other outputs are written\n", problem);
      else if (!opt->json)
        fmt::print("wrote {}\n", opt->png);
    }
    return kExitOk;
  };
}

}  // namespace rb::cli
