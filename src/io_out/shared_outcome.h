#pragma once
// What rank 0 alone does in a distributed run (open the checkpoint, check the output), shared with the other
// ranks: each then ends the same way, so that a refused checkpoint is reported once (by rank 0) and every rank
// exits with the same status instead of waiting for a rank 0 that has left.
#include <functional>

#include "parallel/ranks.h"

namespace rb {

// Runs `on_root` on rank 0 and tells every rank how it ended: normally, or by throwing. On every rank the same
// kind is then thrown (CheckpointConflict, Interrupted, or std::runtime_error with rank 0's message; on rank 0
// the original exception). Collective.
void run_on_root_shared(const RankGroup& ranks, const std::function<void()>& on_root);

}  // namespace rb
