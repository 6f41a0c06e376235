#pragma once
// Shared pieces of the subcommands: the exit-status convention, progress on stderr, table printing.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "grids/rtable.h"
#include "grids/second_order_field.h"
#include "parallel/ranks.h"
#include "plan/job.h"
#include "scene/scene.h"

namespace rb::cli {

// Exit statuses: 0 success, 1 internal failure (e.g. the disk filled up), 2 bad input.
inline constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2;

// Bad input found by a subcommand: printed as "roadbrdf: <message>", exit 2.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The process arguments as given (set by main), for subcommands that hand over to a companion executable.
inline std::vector<std::string> g_argv;

// The processes of this run (parallel/ranks.h), set by main: single_process() in the serial build or without
// mpirun. Commands hand it down with their requests; rank 0 alone writes files and prints.
inline const RankGroup* g_ranks = &single_process();

// The scene file at `path`, or the built-in default surface when `path` is empty.
Scene load_scene_or_default(const std::string& path);

// Progress on stderr: only when stderr is a terminal and not --quiet.
ProgressFn make_progress(bool quiet);

// The familiar r x 1e4 layout: beta across, tan gamma down; cells outside the CIE staircase shown as '.'
// unless all_cells.
std::string format_rtable(const RTable& table, bool all_cells);

// One-line summary of a table: Q0, Qd, S1, S2 and classes.
std::string format_rtable_summary(const RTable& table);

// One-line summary of a table's second-order term (empty if it has none): worst relative standard error and
// its cell, cells that hit the path budget, paths and their rate.
std::string format_second_order_summary(const RTable& table);
// The one-line summary of a grid's second-order field (grids/second_order_field.h) and its worst cell.
std::string format_field_summary(const SecondOrderFieldReport& field, double worst_relative_std_error);

// Checks that the output path can be written before any work is done (exit 2 otherwise).
void require_writable_output(const std::string& path);

// Runs `write`, which writes the output file `target` (through AtomicOutputPath, so a failure leaves no file at
// the target). An HDF5 failure on the way (disk full, file size limit, I/O error) becomes one
// std::runtime_error "cannot write '<target>': <HDF5's one-line reason>", which main reports as an internal
// failure (exit 1); HDF5 names only the temporary, the user wants the name they gave.
void write_output(const std::string& target, const std::function<void()>& write);

}  // namespace rb::cli
