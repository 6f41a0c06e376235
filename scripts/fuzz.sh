#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ROADBRDF_FUZZ=ON, build directory build-fuzz) and runs each one for a
# bounded time on its seed corpus (tests/fuzz/corpus/<target>). Fails on any crash, leak, timeout or
# out-of-memory; libFuzzer then leaves the input as build-fuzz/artifacts/<target>/crash-* (or leak-*, timeout-*,
# oom-*). See docs/fuzzing.md.
#
#   scripts/fuzz.sh                     every CI target, FUZZ_SECONDS (default 25) each
#   FUZZ_SECONDS=600 scripts/fuzz.sh fuzz_scene
# Environment: FUZZ_SECONDS, FUZZ_BUILD (build directory), FUZZ_JOBS (compile jobs, default nproc),
# FUZZ_MAX_LEN (default 4096 bytes), FUZZ_TIMEOUT (seconds per input, default 10), FUZZ_RSS_MB (default 2048).
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
seconds=${FUZZ_SECONDS:-25}
build=${FUZZ_BUILD:-build-fuzz}
jobs=${FUZZ_JOBS:-$(nproc)}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  # fuzz_rtable_h5_raw is left out on purpose: libhdf5 crashes on corrupted files (docs/fuzzing.md).
  targets=(fuzz_scene fuzz_rtable_csv fuzz_rtable_grid_text fuzz_rtable_rtb fuzz_rtable_cie_data fuzz_rtable_radiance
           fuzz_photometry_ldt fuzz_photometry_ies fuzz_road fuzz_atlas_spec fuzz_rtable_h5 fuzz_info fuzz_checkpoint)
fi
cc=${FUZZ_CC:-$(command -v clang-14 || command -v clang)}
cxx=${FUZZ_CXX:-$(command -v clang++-14 || command -v clang++)}
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO='-O1 -g1' -DCMAKE_C_FLAGS_RELWITHDEBINFO='-O1 -g1' -DROADBRDF_FUZZ=ON -DCMAKE_C_COMPILER="$cc" \
      -DCMAKE_CXX_COMPILER="$cxx" "${launcher[@]}" > "$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
cmake --build "$build" -j "$jobs" --target "${targets[@]}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
status=0
for t in "${targets[@]}"; do
  corpus_seed="$src/tests/fuzz/corpus/$t"
  work="$build/corpus/$t"        # grows during the run; the seeds in the tree are not touched
  artifacts="$build/artifacts/$t/"
  mkdir -p "$work" "$artifacts"
  echo "== $t: ${seconds} s"
  # The regression inputs are seeds too: a fixed bug must stay fixed under mutation.
  seeds=("$corpus_seed")
  [ -d "$src/tests/fuzz/regressions/$t" ] && seeds+=("$src/tests/fuzz/regressions/$t")
  if ! "$build/$t" "$work" "${seeds[@]}" -max_total_time="$seconds" -max_len="${FUZZ_MAX_LEN:-4096}" \
        -timeout="${FUZZ_TIMEOUT:-10}" -rss_limit_mb="${FUZZ_RSS_MB:-2048}" -artifact_prefix="$artifacts" \
        -print_final_stats=1 > "$build/$t.log" 2>&1; then
    echo "FAILED: $t (log: $build/$t.log; inputs: $artifacts)" >&2
    tail -n 60 "$build/$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$build/$t.log" | tail -n 2
  fi
done
exit $status
