// libFuzzer target: rbfuzz::fuzz_atlas_spec (tests/fuzz/fuzz_entries.h). Build: cmake -DROADBRDF_FUZZ=ON with clang;
// run: scripts/fuzz.sh (docs/fuzzing.md).
#include "fuzz_main.h"

ROADBRDF_FUZZ_TARGET(rbfuzz::fuzz_atlas_spec)
