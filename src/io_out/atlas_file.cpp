#include "io_out/atlas_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include <nlohmann/json.hpp>

#include "integrate/road_integrals.h"
#include "io_out/dataset_writing.h"
#include "io_out/result_file.h"
#include "io_out/shared_outcome.h"
#include "model/standard_grid.h"
#include "parallel/stopwatch.h"

namespace rb {

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The checksum of entry k's record, keyed by the run (its fingerprint hash) and the entry.
double entry_checksum(const std::string& key, std::size_t k, const double* record, std::size_t doubles) {
  const std::string entry_key = key + "/" + std::to_string(k);
  return static_cast<double>(record_checksum(entry_key, record, doubles * sizeof(double)));
}

// The finished entries in the checkpoint: rows of records (and checksum), done flags. Rows are buffered and written
// every flush_seconds (data, flush, flags, flush), and by flush().
class CheckpointAtlasStore : public AtlasEntryStore {
 public:
  CheckpointAtlasStore(const CheckpointFile& file, std::size_t entries, std::size_t doubles, double flush_seconds = 2.0)
      : file_(file), key_(file.fingerprint_hash()), entries_(entries), doubles_(doubles), flush_seconds_(flush_seconds),
        last_flush_(now_seconds()) {
    const h5::Group st = file.state();
    const std::vector<hsize_t> shape{entries, doubles + 1};
    if (st.exists("atlas")) {
      const h5::Group g = st.open_group("atlas");
      records_ds_ = g.open_dataset("records");
      done_ds_ = g.open_dataset("done");
      if (records_ds_.shape() != shape || done_ds_.shape() != std::vector<hsize_t>{entries})
        throw h5::Error("checkpoint " + file.path().string() + ": its atlas records do not have the run's shape");
      const std::vector<double> done = done_ds_.read_doubles();
      for (std::size_t k = 0; k < entries; ++k) {
        if (done[k] != 1.0) continue;
        std::vector<double> row = records_ds_.read_doubles({k, 0}, {1, doubles + 1});
        const bool finite = std::all_of(row.begin(), row.end() - 1, [](double x) { return std::isfinite(x); });
        if (finite && row.back() == entry_checksum(key_, k, row.data(), doubles)) {
          row.pop_back();
          known_.emplace_back(k, std::move(row));
        } else {
          ++rejected_;
        }
      }
    } else {
      // Written whole now, so that later writes change raw data only (no allocation, no new metadata).
      const h5::Group g = st.create_group("atlas");
      const std::vector<double> zeros(entries * (doubles + 1), 0.0);
      records_ds_ = h5::write_dataset(g, "records", shape, zeros.data());
      records_ds_.set_attribute("columns", "the entry's record (Q0, Qd, S1, S2, Q0_exact, Qd_exact, [r], [rho_surf]), checksum");
      const std::vector<std::uint8_t> flags(entries, 0);
      done_ds_ = h5::write_dataset(g, "done", {entries}, flags.data());
    }
  }

  std::vector<std::size_t> known_entries() const override {
    std::vector<std::size_t> out;
    for (const auto& [k, row] : known_) out.push_back(k);
    return out;
  }
  std::vector<double> known_record(std::size_t entry) const override {
    for (const auto& [k, row] : known_)
      if (k == entry) return row;
    throw std::logic_error("atlas checkpoint: entry " + std::to_string(entry) + " is not known");
  }
  void record(const std::vector<std::size_t>& entries, const std::vector<double>& records) override {
    for (std::size_t i = 0; i < entries.size(); ++i) {
      std::vector<double> row(records.begin() + i * doubles_, records.begin() + (i + 1) * doubles_);
      row.push_back(entry_checksum(key_, entries[i], row.data(), doubles_));
      pending_.emplace_back(entries[i], std::move(row));
    }
    if (now_seconds() - last_flush_ >= flush_seconds_) flush();
  }
  void flush() {
    if (!pending_.empty()) {
      // Data first and flushed, then the flags: a kill in between loses the batch but never flags an unwritten entry.
      for (const auto& [k, row] : pending_) records_ds_.write_slab({k, 0}, {1, doubles_ + 1}, row.data());
      file_.flush();
      const std::uint8_t one = 1;
      for (const auto& [k, row] : pending_) done_ds_.write_slab({k}, {1}, &one);
      pending_.clear();
    }
    file_.flush();
    last_flush_ = now_seconds();
  }
  void release() {
    records_ds_ = h5::Dataset();
    done_ds_ = h5::Dataset();
  }
  std::size_t rejected() const { return rejected_; }
  // known_record is a linear search: index the known rows once the store is read.
  void sort_known() { std::sort(known_.begin(), known_.end()); }

 private:
  const CheckpointFile& file_;
  std::string key_;
  std::size_t entries_, doubles_;
  double flush_seconds_, last_flush_;
  std::vector<std::pair<std::size_t, std::vector<double>>> known_, pending_;
  std::size_t rejected_ = 0;
  h5::Dataset records_ds_, done_ds_;
};

// A store that answers known_record by binary search over the sorted known rows.
class IndexedStore : public AtlasEntryStore {
 public:
  explicit IndexedStore(CheckpointAtlasStore& store) : store_(store) {
    keys_ = store.known_entries();
    for (std::size_t k : keys_) rows_.push_back(store.known_record(k));
  }
  std::vector<std::size_t> known_entries() const override { return keys_; }
  std::vector<double> known_record(std::size_t entry) const override {
    const auto it = std::lower_bound(keys_.begin(), keys_.end(), entry);
    if (it == keys_.end() || *it != entry) throw std::logic_error("atlas checkpoint: entry not known");
    return rows_[static_cast<std::size_t>(it - keys_.begin())];
  }
  void record(const std::vector<std::size_t>& entries, const std::vector<double>& records) override {
    store_.record(entries, records);
  }

 private:
  CheckpointAtlasStore& store_;
  std::vector<std::size_t> keys_;
  std::vector<std::vector<double>> rows_;
};

std::string class_legend(const char* system) {
  const int n = system[0] == 'C' ? 2 : 4;
  nlohmann::json legend = nlohmann::json::array();
  for (int i = 1; i <= n; ++i) legend.push_back(std::string(system) + std::to_string(i));
  return legend.dump();
}

}  // namespace

int atlas_class_index(const std::string& class_name) { return class_name.empty() ? 0 : class_name.back() - '0'; }

void write_atlas_group(const h5::Group& root, const AtlasSpec& spec, const AtlasResult& result) {
  const h5::Group g = root.create_group("atlas");
  const std::size_t n = spec.entries, doubles = result.entry_doubles;
  nlohmann::json axis_names = nlohmann::json::array();
  std::vector<hsize_t> lengths;
  std::vector<h5::Dataset> scales;
  for (const AtlasAxis& a : spec.axes) {
    h5::Dataset d = write_scale_1d(g, a.name, a.values, a.units);
    d.set_attribute("scene_key", a.scene_key.empty() ? std::string("surface.alpha_sc / alpha_sc_ref") : a.scene_key);
    scales.push_back(std::move(d));
    lengths.push_back(a.values.size());
    axis_names.push_back(a.name);
  }
  g.set_attribute("axes", axis_names.dump());
  g.set_attribute("entries", static_cast<std::int64_t>(n));
  g.set_attribute("name", spec.name);
  if (!spec.observation_is_axis) g.set_attribute("observation_angle_deg", spec.observation_angle_deg);
  g.set_attribute("stored", atlas_spec_to_json(spec)["store"].dump());
  auto attach_axes = [&](const h5::Dataset& d) {
    for (std::size_t a = 0; a < scales.size(); ++a) h5::attach_scale(d, static_cast<unsigned>(a), scales[a]);
  };
  auto column = [&](std::size_t offset) {
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = result.records[k * doubles + offset];
    return v;
  };
  auto write_scalar = [&](const char* name, std::size_t offset, const char* units) {
    const std::vector<double> v = column(offset);
    h5::Dataset d = h5::write_dataset(g, name, lengths, v.data());
    d.set_units(units);
    attach_axes(d);
  };
  const AtlasStore& st = spec.store;
  if (st.Q0) write_scalar("Q0", kAtlasQ0, "sr^-1"), write_scalar("Q0_exact", kAtlasQ0Exact, "sr^-1");
  if (st.Qd) write_scalar("Qd", kAtlasQd, "sr^-1"), write_scalar("Qd_exact", kAtlasQdExact, "sr^-1");
  if (st.S1) write_scalar("S1", kAtlasS1, "1");
  if (st.S2) write_scalar("S2", kAtlasS2, "1");
  if (st.classes) {
    const std::vector<double> s1 = column(kAtlasS1);
    for (auto [name, system, of] : {std::tuple{"class_R", "R", &class_R_from_S1}, std::tuple{"class_N", "N", &class_N_from_S1},
                                    std::tuple{"class_C", "C", &class_C_from_S1}}) {
      std::vector<std::uint8_t> c(n);
      for (std::size_t k = 0; k < n; ++k) c[k] = static_cast<std::uint8_t>(atlas_class_index((*of)(s1[k])));
      h5::Dataset d = h5::write_dataset(g, name, lengths, c.data());
      d.set_attribute("legend", class_legend(system));
      d.set_attribute("rule", "by S1, docs/conventions.md; value v is legend[v - 1]");
      attach_axes(d);
    }
  }
  if (st.rtable) {
    const std::size_t cells = kStandardTanCount * kStandardBetaCount;
    const h5::Dataset d_tan = write_scale_1d(g, "tan_gamma", kStandardTanGamma, "1");
    const h5::Dataset d_beta = write_scale_1d(g, "beta_deg", kStandardBetaDeg, "deg");
    std::vector<double> r(n * cells);
    for (std::size_t k = 0; k < n; ++k)
      std::copy_n(result.records.begin() + k * doubles + kAtlasRTable, cells, r.begin() + k * cells);
    std::vector<hsize_t> shape = lengths;
    shape.push_back(kStandardTanCount);
    shape.push_back(kStandardBetaCount);
    h5::Dataset d = h5::write_dataset(g, "rtable", shape, r.data());
    d.set_units("sr^-1");
    attach_axes(d);
    h5::attach_scale(d, static_cast<unsigned>(lengths.size()), d_tan);
    h5::attach_scale(d, static_cast<unsigned>(lengths.size() + 1), d_beta);
  }
  if (st.rho_surf) {
    const std::size_t nt = kAtlasRhoSurfThetaDeg.size(), at = atlas_rho_surf_offset(st);
    const h5::Dataset d_theta = write_scale_1d(g, "theta_deg", kAtlasRhoSurfThetaDeg, "deg");
    std::vector<double> rho(n * nt);
    for (std::size_t k = 0; k < n; ++k) std::copy_n(result.records.begin() + k * doubles + at, nt, rho.begin() + k * nt);
    std::vector<hsize_t> shape = lengths;
    shape.push_back(nt);
    h5::Dataset d = h5::write_dataset(g, "rho_surf", shape, rho.data());
    d.set_units("1");
    attach_axes(d);
    h5::attach_scale(d, static_cast<unsigned>(lengths.size()), d_theta);
  }
}

namespace {

// Rank 0's checkpoint and store of a run.
struct AtlasCheckpoint {
  std::optional<CheckpointFile> file;
  std::optional<CheckpointAtlasStore> store;
  std::optional<IndexedStore> indexed;
};

// Opens (or resumes) rank 0's checkpoint and reads its records: what rank 0 does alone before the rounds.
void open_atlas_checkpoint(AtlasCheckpoint& cp, const AtlasSpec& spec, const std::string& path,
                           const CheckpointRequest& request) {
  const std::size_t doubles = atlas_entry_doubles(spec.store);
  const std::vector<hsize_t> shape{spec.entries, doubles + 1};
  cp.file.emplace(path, run_fingerprint("atlas", spec.base, atlas_spec_to_json(spec)), scene_to_json(spec.base).dump(),
                  request.policy, request.note, [&](const h5::Group& root) -> std::string {
                    if (!root.exists("checkpoint/atlas")) return "";
                    const h5::Group g = root.open_group("checkpoint/atlas");
                    if (g.object_type("records") != h5::ObjectType::dataset ||
                        g.object_type("done") != h5::ObjectType::dataset)
                      return "its /checkpoint/atlas lacks its datasets";
                    if (g.open_dataset("records").shape() != shape) return "its atlas records have another shape";
                    return "";
                  });
  if (cp.file->resumed()) cp.file->clear_results();
  cp.store.emplace(*cp.file, spec.entries, doubles);
  cp.store->sort_known();
  if (!cp.file->resumed()) cp.file->mark_ready();
  if (cp.store->rejected() > 0 && request.note)
    request.note("checkpoint '" + cp.file->path().string() + "': " + std::to_string(cp.store->rejected()) +
                 " recorded atlas entries fail their checksum: they are computed again");
  cp.indexed.emplace(*cp.store);
}

// The finished atlas into rank 0's checkpoint, which becomes the file.
void commit_atlas(AtlasCheckpoint& cp, const AtlasSpec& spec, const AtlasResult& result,
                  std::chrono::steady_clock::time_point started) {
  Scene base = spec.base;
  base.given = spec.base_given;
  RunRecord record{base, *result.base_model, result.plan, result.effects, result.threads, seconds_since(started), {}};
  ResultContent content;
  content.groups = [&](const h5::Group& root) { write_atlas_group(root, spec, result); };
  write_result_groups(cp.file->root(), record, content);
  {
    const h5::Group prov = cp.file->root().open_group("provenance");
    prov.set_attribute("atlas_spec_json", spec.given.dump());
    prov.set_attribute("atlas_spec_run_json", atlas_spec_to_json(spec).dump());
    prov.set_attribute("ranks", static_cast<std::int64_t>(result.ranks));
  }
  cp.file->commit();
}

}  // namespace

AtlasResult run_atlas_to_file(const AtlasSpec& spec, const std::string& path, const CheckpointRequest& request,
                              const RankGroup& ranks, AtlasRunOptions options,
                              std::chrono::steady_clock::time_point started, AtlasFileReport* report) {
  options.stop = request.stop;
  AtlasCheckpoint cp;
  // Rank 0 alone: in a distributed run its outcome (a refused checkpoint) reaches the other ranks before the
  // rounds, which they would otherwise wait in (io_out/shared_outcome.h).
  run_on_root_shared(ranks, [&] { open_atlas_checkpoint(cp, spec, path, request); });
  options.store = ranks.is_root() ? &*cp.indexed : nullptr;
  std::optional<AtlasResult> result;
  try {
    result = run_atlas(spec, ranks, options);
  } catch (...) {
    // Interrupted or failed: keep what was computed, close the checkpoint consistently, pass the error on.
    if (ranks.is_root()) try {
        cp.store->flush();
        cp.store->release();
        cp.file->close();
      } catch (...) {
      }
    throw;
  }
  if (!ranks.is_root()) return std::move(*result);  // rank 0 keeps and writes
  cp.store->flush();
  cp.store->release();
  if (report) {
    report->resumed = result->resumed;
    report->rejected = cp.store->rejected();
  }
  cp.indexed.reset();
  cp.store.reset();
  commit_atlas(cp, spec, *result, started);
  return std::move(*result);
}

}  // namespace rb
