#!/usr/bin/env bash
# The MPI tests (docs/scaling.md): MPI_ROADBRDF (build-mpi/roadbrdf) against SERIAL_ROADBRDF (build/roadbrdf).
# Usage: tests/mpi/run.sh MPI_ROADBRDF SERIAL_ROADBRDF
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
/usr/bin/python3 "$here/test_mpi_runs.py" "$2" "$1" "$here/../.."
