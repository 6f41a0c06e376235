// roadbrdf classify ATLAS.h5 [--csv]: where the R/N/C classes (by S1, docs/conventions.md) lie in the atlas's
// parameters: per class its entries and the range of every axis over them, and a map of the class over the two
// axes with the most values (a cell shows one class when every entry of it agrees over the other axes, else the
// range, e.g. R2-3). --csv: one line per entry with its axis values, Q0, Qd, S1, S2 and classes.
#include <algorithm>
#include <limits>
#include <memory>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/validators.h"
#include "integrate/road_integrals.h"
#include "io_in/atlas_h5.h"
#include "io_in/rtable_formats.h"
#include "io_in/result_summary.h"

namespace rb::cli {

namespace {

struct ClassSystem {
  const char* letter;
  int classes;
  const std::vector<int>* index;
};

// The classes of every entry: as stored, or from S1 when the atlas stores S1 but not the classes.
void complete_classes(AtlasData& a) {
  if (!a.class_R.empty() || a.S1.empty()) return;
  for (double s1 : a.S1) {
    a.class_R.push_back(class_R_from_S1(s1).back() - '0');
    a.class_N.push_back(class_N_from_S1(s1).back() - '0');
    a.class_C.push_back(class_C_from_S1(s1).back() - '0');
  }
}

std::string class_table(const AtlasData& a, const ClassSystem& sys) {
  std::string out = fmt::format("{:<6}{:>8}", "class", "entries");
  for (const AtlasAxisData& axis : a.axes) out += fmt::format("  {:>24}", printable(axis.name));
  if (!a.S1.empty()) out += fmt::format("  {:>16}", "S1");
  out += '\n';
  for (int c = 1; c <= sys.classes; ++c) {
    std::vector<double> lo(a.axes.size(), std::numeric_limits<double>::infinity()), hi(a.axes.size(), -lo[0]);
    double s1_lo = lo[0], s1_hi = -lo[0];
    std::size_t count = 0;
    for (std::size_t k = 0; k < a.entries; ++k) {
      if ((*sys.index)[k] != c) continue;
      ++count;
      const std::vector<std::size_t> idx = a.index_of(k);
      for (std::size_t ax = 0; ax < a.axes.size(); ++ax) {
        lo[ax] = std::min(lo[ax], a.axes[ax].values[idx[ax]]);
        hi[ax] = std::max(hi[ax], a.axes[ax].values[idx[ax]]);
      }
      if (!a.S1.empty()) s1_lo = std::min(s1_lo, a.S1[k]), s1_hi = std::max(s1_hi, a.S1[k]);
    }
    out += fmt::format("{:<6}{:>8}", fmt::format("{}{}", sys.letter, c), count);
    for (std::size_t ax = 0; ax < a.axes.size(); ++ax)
      out += count ? fmt::format("  {:>10.4g} .. {:<10.4g}", lo[ax], hi[ax]) : fmt::format("  {:>24}", "-");
    if (!a.S1.empty()) out += count ? fmt::format("  {:>6.3f} .. {:<6.3f}", s1_lo, s1_hi) : fmt::format("  {:>16}", "-");
    out += '\n';
  }
  return out;
}

// The two axes with the most values (the first of equals), rows and columns of the map.
std::pair<int, int> map_axes(const AtlasData& a) {
  std::vector<int> order(a.axes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int x, int y) { return a.axes[x].values.size() > a.axes[y].values.size(); });
  if (order.size() == 1) return {order[0], -1};
  return {std::min(order[0], order[1]), std::max(order[0], order[1])};
}

std::string class_map(const AtlasData& a, const ClassSystem& sys) {
  const auto [row_axis, col_axis] = map_axes(a);
  const std::size_t nr = a.axes[row_axis].values.size(), nc = col_axis >= 0 ? a.axes[col_axis].values.size() : 1;
  std::vector<int> lo(nr * nc, 99), hi(nr * nc, 0);
  for (std::size_t k = 0; k < a.entries; ++k) {
    const std::vector<std::size_t> idx = a.index_of(k);
    const std::size_t cell = idx[row_axis] * nc + (col_axis >= 0 ? idx[col_axis] : 0);
    lo[cell] = std::min(lo[cell], (*sys.index)[k]);
    hi[cell] = std::max(hi[cell], (*sys.index)[k]);
  }
  // At most 40 rows and 16 columns are shown: every step-th value of a longer axis.
  const std::size_t row_step = (nr + 39) / 40, col_step = (nc + 15) / 16;
  std::string out = fmt::format("{} class over {} (rows){}{}\n", sys.letter, printable(a.axes[row_axis].name),
                                col_axis >= 0 ? " and " + printable(a.axes[col_axis].name) + " (columns)" : "",
                                a.axes.size() > 2 ? ", over every value of the other axes" : "");
  if (row_step > 1 || col_step > 1)
    out += fmt::format("(every {}th row and {}th column shown)\n", row_step, col_step);
  out += fmt::format("{:>10}", "");
  if (col_axis >= 0)
    for (std::size_t j = 0; j < nc; j += col_step) out += fmt::format(" {:>7.4g}", a.axes[col_axis].values[j]);
  out += '\n';
  for (std::size_t i = 0; i < nr; i += row_step) {
    out += fmt::format("{:>10.4g}", a.axes[row_axis].values[i]);
    for (std::size_t j = 0; j < nc; j += col_step) {
      const std::size_t cell = i * nc + j;
      out += lo[cell] == hi[cell] ? fmt::format(" {:>7}", fmt::format("{}{}", sys.letter, lo[cell]))
                                  : fmt::format(" {:>7}", fmt::format("{}{}-{}", sys.letter, lo[cell], hi[cell]));
    }
    out += '\n';
  }
  return out;
}

std::string atlas_csv(const AtlasData& a) {
  std::string out;
  for (const AtlasAxisData& axis : a.axes) out += printable(axis.name) + ",";
  std::vector<std::pair<const char*, const std::vector<double>*>> values;
  for (auto [name, v] : {std::pair{"Q0", &a.Q0}, {"Qd", &a.Qd}, {"S1", &a.S1}, {"S2", &a.S2}})
    if (!v->empty()) values.push_back({name, v});
  for (const auto& [name, v] : values) out += std::string(name) + ",";
  out += "class_R,class_N,class_C\n";
  for (std::size_t k = 0; k < a.entries; ++k) {
    const std::vector<std::size_t> idx = a.index_of(k);
    for (std::size_t ax = 0; ax < a.axes.size(); ++ax) out += fmt::format("{:.17g},", a.axes[ax].values[idx[ax]]);
    for (const auto& [name, v] : values) out += fmt::format("{:.17g},", (*v)[k]);
    out += fmt::format("R{},N{},C{}\n", a.class_R[k], a.class_N[k], a.class_C[k]);
  }
  return out;
}

}  // namespace

Action add_classify_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto csv = std::make_shared<bool>(false);
  app.add_option("atlas", *path, "atlas file written by roadbrdf atlas")->check(non_empty_path())->required();
  app.add_flag("--csv", *csv, "one CSV line per entry (axis values, Q0, Qd, S1, S2, classes) instead of the summary");
  return [path, csv]() {
    AtlasData a = read_atlas_h5(*path);
    complete_classes(a);
    if (a.class_R.empty())
      throw BadInput(fmt::format("{}: the atlas stores neither the classes nor S1 (allowed: an atlas whose store "
                                 "has classes or S1)", printable(*path)));
    if (*csv) {
      fmt::print("{}", atlas_csv(a));
      return kExitOk;
    }
    fmt::print("atlas '{}': {} entries{}; classes by S1 (docs/conventions.md)\n", printable(a.name), a.entries,
               a.observation_angle_deg ? fmt::format(" at observation angle {:g} deg", *a.observation_angle_deg) : "");
    for (const ClassSystem& sys : {ClassSystem{"R", 4, &a.class_R}, ClassSystem{"N", 4, &a.class_N},
                                   ClassSystem{"C", 2, &a.class_C}}) {
      fmt::print("\n{}", class_table(a, sys));
      fmt::print("\n{}", class_map(a, sys));
    }
    return kExitOk;
  };
}

}  // namespace rb::cli
