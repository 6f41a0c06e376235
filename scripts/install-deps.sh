#!/usr/bin/env bash
# Installs the Debian packages the project needs, and only those that are missing.
set -euo pipefail
packages=(cmake g++ make pkg-config libhdf5-dev hdf5-tools libfmt-dev doctest-dev nlohmann-json3-dev
          libvalijson-dev libcli11-dev libceres-dev libeigen3-dev libfftw3-dev libbenchmark-dev
          python3 python3-numpy python3-h5py python3-matplotlib
          clang-14 libclang-rt-14-dev libomp-14-dev)  # clang: the fuzz targets (libFuzzer, scripts/fuzz.sh)
# --mpi: also what the MPI build needs (make mpi): OpenMPI and the OpenMPI flavour of HDF5.
if [ "${1:-}" = "--mpi" ]; then
  packages+=(openmpi-bin libopenmpi-dev libhdf5-openmpi-dev)
fi
# Readers the tests use to check that other tools read our files (xarray through h5netcdf reads the atlas as
# labelled arrays); their recommended packages are not needed.
readers=(python3-xarray python3-h5netcdf)
# The packages of the arguments that are not installed, one per line.
not_installed() {
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}
mapfile -t missing < <(not_installed "${packages[@]}")
mapfile -t missing_readers < <(not_installed "${readers[@]}")
if [ ${#missing[@]} -eq 0 ] && [ ${#missing_readers[@]} -eq 0 ]; then
  exit 0
fi
echo "installing: ${missing[*]} ${missing_readers[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
if [ ${#missing[@]} -gt 0 ]; then
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
if [ ${#missing_readers[@]} -gt 0 ]; then
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing_readers[@]}" >/dev/null
fi
