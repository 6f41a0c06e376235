#pragma once
// One function per subcommand; each registers its options on the CLI11 app and returns the action to run.
#include <functional>

#include <CLI/CLI.hpp>

namespace rb::cli {

using Action = std::function<int()>;

Action add_rtable_command(CLI::App& app);
Action add_grid_command(CLI::App& app);
Action add_eval_command(CLI::App& app);
Action add_info_command(CLI::App& app);
Action add_fit_command(CLI::App& app);
Action add_export_command(CLI::App& app);
Action add_orders_command(CLI::App& app);
Action add_plane_command(CLI::App& app);
Action add_plan_command(CLI::App& app);
Action add_accuracy_command(CLI::App& app);
Action add_luminance_command(CLI::App& app);
Action add_compare_command(CLI::App& app);
Action add_plot_command(CLI::App& app);
Action add_atlas_command(CLI::App& app);
Action add_classify_command(CLI::App& app);

}  // namespace rb::cli
