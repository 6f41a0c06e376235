#!/usr/bin/env bash
# make bench: every speed figure of the issues, into bench/results.md. make bench BENCH_ARGS="--quick" for fewer
# runs, BENCH_ARGS="--baseline=OLD/roadbrdf" to time an older build beside this one.
set -euo pipefail
cd "$(dirname "$0")/.."
/usr/bin/python3 bench/run_bench.py "${1:-build}" "${@:2}"
# Scaling over ranks (docs/scaling.md) when the MPI build is there (make mpi): bench/scaling.md.
if [ -x build-mpi/roadbrdf ] && command -v mpirun > /dev/null; then
  if [ "$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
  /usr/bin/python3 bench/run_scaling.py "${1:-build}" build-mpi "${@:2}"
else
  echo "bench: no build-mpi/roadbrdf (make mpi): scaling over ranks not measured" >&2
fi
