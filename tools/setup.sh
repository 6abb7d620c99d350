#!/usr/bin/env bash
# Installs the Debian 12 packages pcube needs (idempotent; silent when everything is present).
# Used by tools/quickstart.sh; safe to run on its own. `--fuzz` adds clang and its libFuzzer
# runtime for the preset `fuzz` (tools/fuzz.sh); `--peers` the renderers pcube is compared with
# (bench/peers/peers.py: VolPack, Embree 3, VTK's Python module and numpy for Debian's python3);
# `--profile` Valgrind, for bench/instruction_counts.py (callgrind's instruction counts).
set -euo pipefail

packages=(
  g++ cmake ninja-build          # toolchain (CMake ≥ 3.25: Debian 12 has 3.25.1)
  zlib1g-dev libpng-dev          # NRRD/MetaImage gzip and zlib data; PNG output
  libtbb-dev                     # oneTBB 2021.8: tile parallelism
  libhwy-dev                     # Google Highway 1.0.3: SIMD kernels
  libgtest-dev libbenchmark-dev  # GoogleTest suite, Google Benchmark programs
  nlohmann-json3-dev             # statistics JSON (written by the CLI, read by the tests)
  libcli11-dev                   # command-line parsing of the pcube program
  python3                        # tools/results_table.py and its test (standard library only)
  clang-format                   # the formatting check of the test suite (.clang-format, clang-format 14)
  pybind11-dev python3-dev       # the Python module (tools/python)
  python3-numpy python3-pytest python3-matplotlib  # its arrays, its pytest suite, its examples
  libcpp-httplib-dev pkg-config  # pcube view's HTTP server (cpp-httplib 0.11, found by pkg-config)
  libgdcm-dev libnifti2-dev      # DICOM series (GDCM 3.0) and NIfTI-1/-2 (nifticlib) readers
  libopenmpi-dev openmpi-bin     # pcube_mpi: bricks over MPI (OpenMPI 4.1, mpirun)
  python3-nibabel python3-pydicom  # their tests: nibabel reads the same NIfTI files; pydicom's sample slices
  chromium chromium-driver python3-selenium fonts-liberation  # pcube view's browser test (headless Chromium)
)
case "${1:-}" in
  --fuzz) packages+=(clang libclang-rt-14-dev) ;;  # libFuzzer, AddressSanitizer and UBSan runtimes for clang 14
  --peers) packages+=(libvolpack1-dev libembree-dev python3-vtk9 python3-numpy) ;;
  --profile) packages+=(valgrind) ;;  # callgrind and callgrind_annotate
  "") ;;
  *) echo "setup: unknown option ${1} (--fuzz, --peers or --profile)" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
