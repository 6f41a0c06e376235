#pragma once
// The atlas file (docs/atlas.md, layout: schemas/output-layout.json /atlas): written by the one write path
// (io_out/result_file.h: /surface of the base scene, /provenance with the spec as given and as run) and built in
// the checkpoint `<path>.partial` (docs/checkpoints.md), whose records of finished entries make a resumed run's
// datasets bit-identical to an uninterrupted run's.
//
//   /checkpoint/atlas/records  float64 (entries, atlas_entry_doubles + 1): an entry's record and its checksum
//   /checkpoint/atlas/done     uint8 (entries): 1 where the row of `records` is valid
#include <chrono>
#include <string>

#include "io_out/checkpoint_file.h"
#include "parallel/ranks.h"
#include "plan/atlas_job.h"
#include "scene/atlas_spec.h"
#include "storage/hdf5.h"

namespace rb {

struct AtlasFileReport {
  std::size_t resumed = 0;   // entries taken from the checkpoint
  std::size_t rejected = 0;  // recorded entries that failed their checksum (computed again)
};

// Every rank calls it; rank 0 alone opens the checkpoint and writes `path`. `request.stop` and `.policy` apply;
// options.store is set here. Throws CheckpointConflict (rank 0), Interrupted (the checkpoint closed consistently),
// or the errors of the job and the writers (the checkpoint then stays for a resume).
AtlasResult run_atlas_to_file(const AtlasSpec& spec, const std::string& path, const CheckpointRequest& request,
                              const RankGroup& ranks, AtlasRunOptions options,
                              std::chrono::steady_clock::time_point started, AtlasFileReport* report = nullptr);

// /atlas of a finished atlas: the axes as dimension scales, the stored quantities with a scale on every dimension.
void write_atlas_group(const h5::Group& root, const AtlasSpec& spec, const AtlasResult& result);

// The class index (1-based, as stored in /atlas/class_*) of a class name such as "R3".
int atlas_class_index(const std::string& class_name);

}  // namespace rb
