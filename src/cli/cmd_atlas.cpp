// roadbrdf atlas SPEC -o ATLAS.h5 [--threads N] [--quiet] [--resume | --restart]
#include <chrono>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/interrupt.h"
#include "cli/validators.h"
#include "io_out/atlas_file.h"
#include "parallel/stopwatch.h"
#include "scene/atlas_spec.h"
#include "scene/schema.h"

namespace rb::cli {

namespace {
struct AtlasOptions {
  std::string spec_path, output;
  std::optional<int> threads;
  bool quiet = false, resume = false, restart = false;
};
}  // namespace

Action add_atlas_command(CLI::App& app) {
  auto opt = std::make_shared<AtlasOptions>();
  app.add_option("spec", opt->spec_path, "atlas spec (JSON, schemas/atlas.schema.json)")->required()->check(non_empty_path());
  app.add_option("-o,--output", opt->output, "write the atlas to this HDF5 file")->required()->check(non_empty_path());
  app.add_option("--threads", opt->threads, "threads per process (0 = all cores)");
  app.add_flag("--quiet", opt->quiet, "no progress; only the summary line");
  app.add_flag("--resume", opt->resume, "continue the interrupted run whose checkpoint is OUTPUT.partial (docs/checkpoints.md)");
  app.add_flag("--restart", opt->restart, "discard the checkpoint OUTPUT.partial of an interrupted run and start over");
  return [opt]() {
    const auto t0 = std::chrono::steady_clock::now();
    const RankGroup& ranks = *g_ranks;
    checkpoint_policy(opt->resume, opt->restart);  // both: bad input, before any work
    if (opt->threads) check_option_value("--threads", *opt->threads, "threads");
    const AtlasSpec spec = load_atlas_spec_file(opt->spec_path);
    require_writable_output(opt->output);  // every rank: each then stops alike
    AtlasRunOptions options;
    options.threads = opt->threads ? *opt->threads : spec.base.threads;
    if (ranks.is_root()) options.progress = make_progress(opt->quiet);
    AtlasFileReport report;
    AtlasResult result;
    const CheckpointRequest checkpoint = make_checkpoint_request(opt->resume, opt->restart);
    write_output(opt->output, [&] { result = run_atlas_to_file(spec, opt->output, checkpoint, ranks, options, t0, &report); });
    if (!ranks.is_root()) return kExitOk;
    if (options.progress) options.progress("done", 1.0);
    if (report.resumed > 0) fmt::print(stderr, "roadbrdf: resumed {} atlas entries from the checkpoint\n", report.resumed);
    const double seconds = seconds_since(t0);
    fmt::print("atlas: {} entries ({} computed, {} resumed) over {} axes, {} thread(s) x {} rank(s), {:.2f} s; wrote {}\n",
               spec.entries, result.computed, result.resumed, spec.axes.size(), result.threads, result.ranks, seconds,
               opt->output);
    return kExitOk;
  };
}

}  // namespace rb::cli
