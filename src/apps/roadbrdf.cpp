// roadbrdf: command-line entry point. Each subcommand lives in its own file (cli/cmd_*.cpp); this file only
// dispatches and turns errors into the exit-status convention of cli/common.h.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/interrupt.h"
#include "grids/interrupt.h"
#include "io_out/checkpoint_file.h"
#include "storage/hdf5.h"
#include "io_in/rtable_formats.h"
#include "parallel/ranks.h"
#include "scene/scene.h"
#include "version.h"

int main(int argc, char** argv) {
  using namespace rb::cli;
  // A file-size limit (RLIMIT_FSIZE, e.g. `ulimit -f`) would otherwise kill the process with SIGXFSZ in the
  // middle of a write; ignored, the write fails with EFBIG and is reported like a full disk (exit 1, no file
  // at the target).
  std::signal(SIGXFSZ, SIG_IGN);
  // MPI (in the MPI build) before anything reads the arguments: mpirun may add its own.
  static rb::RankSession session(argc, argv);
  g_ranks = &session.group();
  g_argv.assign(argv, argv + argc);
  CLI::App app{"roadbrdf: Embrechts' road-surface reflection model, CIE r-tables and BRDF grids in HDF5"};
  app.set_version_flag("--version", std::string(rb::kToolVersion) + " (" + rb::kGitCommit + ")");
  app.require_subcommand(1);
  std::map<CLI::App*, Action> actions;
  auto add = [&](const char* name, const char* help, Action (*adder)(CLI::App&)) {
    CLI::App* sub = app.add_subcommand(name, help);
    actions[sub] = adder(*sub);
  };
  add("rtable", "compute the CIE r-table(s) of a scene (default: the built-in default surface)", add_rtable_command);
  add("grid", "compute the dense isotropic BRDF grid of a scene", add_grid_command);
  add("eval", "evaluate the model for one pair of directions and print every term", add_eval_command);
  add("info", "summarise a roadbrdf HDF5 file", add_info_command);
  add("fit", "fit the model to a measured r-table (.csv, .txt, .dat, .rtb, .h5)", add_fit_command);
  add("export", "convert an r-table between formats (csv, grid-text, cie-data, radiance, rtb, h5)", add_export_command);
  add("orders", "directional albedo per scattering order from the Smith random walk (CSV)", add_orders_command);
  add("plane", "luminance factor in the plane of incidence, first and second order (HDF5)", add_plane_command);
  add("plan", "print which effects a scene's job simulates, and the bound that justifies each one skipped",
      add_plan_command);
  add("accuracy", "accuracy versus time: error and wall time over ladders of tolerances (CSV, PNG plot)",
      add_accuracy_command);
  add("luminance", "road luminance of an installation by EN 13201-3 / CIE 140: L_avg, U0, Ul, TI (HDF5, PNG)",
      add_luminance_command);
  add("compare", "compare two r-tables cell by cell, by Q0, Qd, S1, S2, classes and (--road) road luminance",
      add_compare_command);
  add("plot", "draw an r-table, a fit, a 4D grid slice or a luminance file as PNG (matplotlib)", add_plot_command);
  add("atlas", "tables of a surface over a grid of its parameters (HDF5; resumable)", add_atlas_command);
  add("classify", "where the R/N/C classes lie in an atlas's parameters", add_classify_command);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (g_ranks->is_root()) fmt::print(stderr, "roadbrdf: {}\n", e.what());
    return kExitBadInput;
  }
  // Errors: every rank of a distributed run meets the same bad input (each parses the same files; what rank 0
  // alone checks, it shares, io_out/shared_outcome.h), so rank 0 alone reports it and every rank exits 2. A failure of
  // one rank alone (exit 1) ends the whole job, since the others would wait for it.
  const bool root = g_ranks->is_root();
  const auto report = [root](const std::string& line) {
    if (root) fmt::print(stderr, "roadbrdf: {}\n", line);
  };
  int status = kExitFailure;
  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) {
        status = action();
        break;
      }
  } catch (const rb::Interrupted&) {
    // SIGINT / SIGTERM in a checkpointed run (cli/interrupt.h): the checkpoint is closed, tell how to go on.
    report("interrupted; resume with: " + resume_command_line());
    const int sig = stop_signal();
    status = sig > 0 ? 128 + sig : kExitFailure;
  } catch (const rb::CheckpointConflict& e) {
    report(e.what());
    status = kExitBadInput;
  } catch (const BadInput& e) {
    report(e.what());
    status = kExitBadInput;
  } catch (const rb::SceneError& e) {
    report(e.what());
    status = kExitBadInput;
  } catch (const rb::FormatError& e) {
    report(e.what());
    status = kExitBadInput;
  } catch (const std::exception& e) {
    const std::string where = g_ranks->distributed() ? fmt::format(" (rank {})", g_ranks->rank()) : "";
    fmt::print(stderr, "roadbrdf: error{}: {}\n", where, e.what());
    std::fflush(stderr);
    if (g_ranks->distributed()) rb::RankSession::abort_job(kExitFailure);
    status = kExitFailure;
  }
  if (status == kExitOk) return status;  // the normal exit: MPI ends with the session
  // After a failure, leave without the exit handlers: when closing a file failed (disk full), libhdf5 1.10
  // keeps the half-closed file in its tables and its own atexit clean-up (H5_term_library) then crashes in
  // H5F__close_cb, turning a clean exit 1 into a segmentation fault. Everything of ours is already cleaned up
  // (the temporary was removed while the stack unwound); only the C streams need flushing, and MPI ending.
  std::fflush(stdout);
  std::fflush(stderr);
  session.end();
  std::_Exit(status);
}
