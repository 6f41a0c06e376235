#include "plan/atlas_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <numbers>
#include <optional>

#include "grids/interrupt.h"
#include "parallel/rounds.h"
#include "parallel/threads.h"
#include "parallel/stopwatch.h"

namespace rb {

namespace {

// A round's records as bytes: per entry its index (uint64) and its record; an empty-index marker with a message when
// an entry failed (the failure must reach every rank, or the others would wait for this one).
struct RoundPart {
  std::vector<std::size_t> entries;
  std::vector<double> records;
  std::string error;
};

std::string serialise(const RoundPart& part, std::size_t doubles) {
  std::string bytes;
  const std::uint64_t count = part.entries.size(), error_size = part.error.size();
  bytes.append(reinterpret_cast<const char*>(&count), sizeof count);
  bytes.append(reinterpret_cast<const char*>(&error_size), sizeof error_size);
  bytes.append(part.error);
  for (std::size_t i = 0; i < part.entries.size(); ++i) {
    const std::uint64_t k = part.entries[i];
    bytes.append(reinterpret_cast<const char*>(&k), sizeof k);
    bytes.append(reinterpret_cast<const char*>(&part.records[i * doubles]), doubles * sizeof(double));
  }
  return bytes;
}

RoundPart deserialise(const std::string& bytes, std::size_t doubles) {
  RoundPart part;
  std::uint64_t count = 0, error_size = 0;
  std::size_t at = 0;
  auto take = [&](void* to, std::size_t n) {
    if (at + n > bytes.size()) throw std::runtime_error("internal error: a rank's atlas round is truncated");
    std::memcpy(to, bytes.data() + at, n);
    at += n;
  };
  take(&count, sizeof count);
  take(&error_size, sizeof error_size);
  part.error.resize(error_size);
  if (error_size) take(part.error.data(), error_size);
  part.entries.resize(count);
  part.records.resize(count * doubles);
  for (std::uint64_t i = 0; i < count; ++i) {
    std::uint64_t k = 0;
    take(&k, sizeof k);
    part.entries[i] = k;
    take(&part.records[i * doubles], doubles * sizeof(double));
  }
  return part;
}

// The finished entries as one flag per entry (rank 0's store), on every rank.
std::vector<char> agreed_done(const AtlasSpec& spec, const RankGroup& ranks, const AtlasEntryStore* store) {
  std::string flags;
  if (ranks.is_root()) {
    flags.assign(spec.entries, 0);
    if (store)
      for (std::size_t k : store->known_entries())
        if (k < spec.entries) flags[k] = 1;
  }
  flags = ranks.broadcast(flags);
  if (flags.size() != spec.entries) throw std::runtime_error("internal error: the ranks disagree on the atlas size");
  return {flags.begin(), flags.end()};
}

// The entries of one round that this rank owns, computed over its threads (dynamic: entries differ in cost).
RoundPart compute_round(const AtlasSpec& spec, const std::vector<std::size_t>& pending, std::size_t begin,
                        std::size_t end, const RankGroup& ranks, int threads, std::size_t doubles) {
  RoundPart part;
  for (std::size_t p = begin; p < end; ++p)
    if (ranks.owns(p)) part.entries.push_back(pending[p]);
  part.records.assign(part.entries.size() * doubles, 0.0);
  std::vector<std::string> errors(part.entries.size());
  const long n = static_cast<long>(part.entries.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long i = 0; i < n; ++i) {
    try {
      const std::vector<double> rec = compute_atlas_entry(spec, part.entries[i]);
      std::copy(rec.begin(), rec.end(), part.records.begin() + i * doubles);
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  }
  for (const std::string& e : errors)
    if (!e.empty()) {
      part.error = e;
      break;
    }
  return part;
}

// What the file says of the run: the base scene's model and plan, and the effects any entry includes.
void describe_base(const AtlasSpec& spec, AtlasResult& out) {
  Scene base = spec.base;
  base.threads = out.threads;
  JobResult prepared = prepare_job(base);
  PlanOptions plan_options;
  plan_options.pilot_always = false;
  plan_options.threads = out.threads;
  out.plan = plan_effects(base, plan_options, job_builds_rho_surf_table(base, *prepared.model) ? &prepared.rho_surf : nullptr);
  out.base_model = prepared.model;
  auto any_positive = [&](const char* axis, double base_value) {
    for (const AtlasAxis& a : spec.axes)
      if (a.name == axis) return std::any_of(a.values.begin(), a.values.end(), [](double v) { return v > 0; });
    return base_value > 0;
  };
  out.effects = {"rough"};
  if (any_positive("alpha_v", base.surface.alpha_v)) out.effects.push_back("volume");
  if (any_positive("alpha_s", base.surface.alpha_s)) out.effects.push_back("specular_albedo");
  if (out.plan.enabled("second_order")) out.effects.push_back("second_order");
}

}  // namespace

std::size_t atlas_rho_surf_offset(const AtlasStore& store) {
  return kAtlasRTable + (store.rtable ? kStandardTanCount * kStandardBetaCount : 0);
}

std::vector<double> compute_atlas_entry(const AtlasSpec& spec, std::size_t k) {
  Scene scene = atlas_entry_scene(spec, k);
  scene.threads = 1;  // the entries are the parallel units
  const JobResult job = run_job(scene);
  const RTable& t = job.rtables.front();
  std::vector<double> rec(atlas_entry_doubles(spec.store), 0.0);
  rec[kAtlasQ0] = t.integrals.Q0;
  rec[kAtlasQd] = t.integrals.Qd;
  rec[kAtlasS1] = t.integrals.S1;
  rec[kAtlasS2] = t.integrals.S2;
  rec[kAtlasQ0Exact] = t.exact.Q0;
  rec[kAtlasQdExact] = t.exact.Qd;
  if (spec.store.rtable) std::copy(t.r.begin(), t.r.end(), rec.begin() + kAtlasRTable);
  if (spec.store.rho_surf) {
    // The job's own table where it builds one (the table the volume term used); else one for the curve alone.
    std::optional<RhoSurfTable> own;
    if (!job_builds_rho_surf_table(scene, *job.model)) own.emplace(*job.model, scene.tolerance, 1);
    const RhoSurfTable& rho = own ? *own : job.rho_surf;
    const std::size_t at = atlas_rho_surf_offset(spec.store);
    for (std::size_t i = 0; i < kAtlasRhoSurfThetaDeg.size(); ++i)
      rec[at + i] = rho(kAtlasRhoSurfThetaDeg[i] * std::numbers::pi / 180.0);
  }
  return rec;
}

AtlasResult run_atlas(const AtlasSpec& spec, const RankGroup& ranks, const AtlasRunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  AtlasResult out;
  out.entry_doubles = atlas_entry_doubles(spec.store);
  out.threads = resolve_threads(options.threads);
  out.ranks = ranks.size();
  const std::size_t doubles = out.entry_doubles;
  AtlasEntryStore* store = ranks.is_root() ? options.store : nullptr;
  if (ranks.is_root()) {
    describe_base(spec, out);
    out.records.assign(spec.entries * doubles, 0.0);
    if (store)
      for (std::size_t k : store->known_entries()) {
        const std::vector<double> rec = store->known_record(k);
        std::copy(rec.begin(), rec.end(), out.records.begin() + k * doubles);
      }
  }
  const std::vector<char> done = agreed_done(spec, ranks, store);
  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < spec.entries; ++k)
    if (!done[k]) pending.push_back(k);
  out.resumed = spec.entries - pending.size();

  // The round: a few entries per thread of every rank (the largest thread count, so that all ranks agree).
  const bool second_order = spec.base.second_order.enabled && spec.base.second_order_given;
  const int per_thread = options.entries_per_thread > 0 ? options.entries_per_thread : (second_order ? 1 : 4);
  const std::size_t round = static_cast<std::size_t>(per_thread) * static_cast<std::size_t>(ranks.size()) *
                            static_cast<std::size_t>(ranks.max(static_cast<double>(out.threads)));
  RoundSteps steps;
  steps.first_round = round;
  steps.to_every_rank = false;  // rank 0 keeps the records
  steps.compute = [&](std::size_t begin, std::size_t end) {
    const RoundPart mine = compute_round(spec, pending, begin, end, ranks, out.threads, doubles);
    return RoundShare{serialise(mine, doubles), mine.error, false};
  };
  steps.take = [&](const std::vector<std::string>& shares) {
    RoundPart all;
    RoundTaken taken;
    for (const std::string& bytes : shares) {
      RoundPart p = deserialise(bytes, doubles);
      if (taken.error.empty()) taken.error = p.error;
      all.entries.insert(all.entries.end(), p.entries.begin(), p.entries.end());
      all.records.insert(all.records.end(), p.records.begin(), p.records.end());
    }
    if (!taken.error.empty()) return taken;
    for (std::size_t i = 0; i < all.entries.size(); ++i)
      std::copy_n(all.records.begin() + i * doubles, doubles, out.records.begin() + all.entries[i] * doubles);
    if (store) store->record(all.entries, all.records);
    return taken;
  };
  steps.after_round = [&](std::size_t done) {
    if (options.progress && ranks.is_root())
      options.progress("atlas", static_cast<double>(out.resumed + done) / static_cast<double>(spec.entries));
  };
  const RoundsOutcome outcome = run_rounds(ranks, pending.size(), steps, options.stop);
  out.computed = outcome.done;
  // Every rank leaves with the failure: rank 0 with the message, the others with what they know.
  if (outcome.end == RoundsEnd::failed)
    throw SceneError(outcome.error.empty() ? "an atlas entry failed on another rank" : outcome.error);
  if (outcome.end == RoundsEnd::stopped)
    throw Interrupted("interrupted after " + std::to_string(out.resumed + out.computed) + " of " +
                      std::to_string(spec.entries) + " atlas entries");
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace rb
