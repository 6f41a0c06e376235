#pragma once
// The computation of a parameter atlas (scene/atlas_spec.h, docs/atlas.md): entry k is the job of the `rtable`
// command (run_job) for the scene of entry k, reduced to its record (atlas_entry_doubles: Q0, Qd, S1, S2, the exact
// Q0 and Qd, the r-table and the rho_surf curve when stored). Each record is a pure function of (spec, k): the same
// bits for any thread count, any number of ranks and any split of the work.
//
// The entries are computed in rounds. In each round every rank computes the pending entries it owns (by their
// position in the pending list, RankGroup::owns), threads over its entries, each entry on one thread; rank 0
// gathers the round, keeps it and hands it to the store (the checkpoint). A stop request is agreed between rounds
// (RankGroup::any), so that every rank stops after the same round and throws Interrupted. A resumed run takes the
// finished entries from rank 0's store and broadcasts which they are, so it may run on any number of ranks.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "model/embrechts.h"
#include "parallel/ranks.h"
#include "plan/effect_plan.h"
#include "plan/job.h"
#include "scene/atlas_spec.h"

namespace rb {

// Where finished entries are kept (io_out: the checkpoint). Called on rank 0 only, from the thread that runs the
// atlas.
class AtlasEntryStore {
 public:
  virtual ~AtlasEntryStore() = default;
  // The entries already finished (a resumed checkpoint), with their records, each atlas_entry_doubles long.
  virtual std::vector<std::size_t> known_entries() const = 0;
  virtual std::vector<double> known_record(std::size_t entry) const = 0;
  // One finished round: entries[i]'s record starts at records[i * atlas_entry_doubles].
  virtual void record(const std::vector<std::size_t>& entries, const std::vector<double>& records) = 0;
};

struct AtlasRunOptions {
  int threads = 0;                          // per rank; 0 = all cores
  const std::atomic<bool>* stop = nullptr;  // stop request (grids/interrupt.h)
  AtlasEntryStore* store = nullptr;         // rank 0's; null: nothing kept between runs
  ProgressFn progress;                      // rank 0: ("atlas", fraction of the entries done)
  int entries_per_thread = 0;               // per round; 0: 4 for first-order entries, 1 with second order
};

struct AtlasResult {
  std::size_t entry_doubles = 0;
  std::vector<double> records;  // rank 0: entries x entry_doubles, in entry order; empty on the other ranks
  std::size_t computed = 0, resumed = 0;  // entries computed by this run (all ranks), taken from the store
  int threads = 1, ranks = 1;
  double seconds = 0;
  // What the file's /surface and /provenance say of the run: the base scene's model, plan and effects.
  std::shared_ptr<EmbrechtsModel> base_model;
  EffectPlan plan;
  std::vector<std::string> effects;
};

// Offsets in a record.
inline constexpr std::size_t kAtlasQ0 = 0, kAtlasQd = 1, kAtlasS1 = 2, kAtlasS2 = 3, kAtlasQ0Exact = 4,
                             kAtlasQdExact = 5, kAtlasRTable = 6;
std::size_t atlas_rho_surf_offset(const AtlasStore& store);

// The record of entry k (one thread: the entry's own job runs on one thread).
std::vector<double> compute_atlas_entry(const AtlasSpec& spec, std::size_t k);

// Every rank calls it (collective). Throws Interrupted after an agreed stop, SceneError when an entry's scene is
// not valid (on every rank), or the errors of the store.
AtlasResult run_atlas(const AtlasSpec& spec, const RankGroup& ranks, const AtlasRunOptions& options);

}  // namespace rb
