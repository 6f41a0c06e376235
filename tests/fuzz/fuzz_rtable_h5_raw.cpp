// libFuzzer target: raw HDF5 bytes through read_rtable_h5 (rbfuzz::fuzz_rtable_h5_raw). Not run in CI: libhdf5
// itself crashes on corrupted files (docs/fuzzing.md); kept to repeat that experiment.
#include "fuzz_main.h"

ROADBRDF_FUZZ_TARGET(rbfuzz::fuzz_rtable_h5_raw)
