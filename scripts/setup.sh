#!/usr/bin/env bash
# Installs the Debian packages dexelmill needs, and only those that are missing.
# Idempotent: a second run calls no apt-get at all.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy
  # the Python module (pybind11; pip install --no-build-isolation, its tests with pytest)
  pybind11-dev python3-pybind11 python3-pytest python3-setuptools python3-pip python3-venv
  # the independent geometry reference of `dexelmill validate paths` (GEOS)
  python3-shapely
  # parameter studies (dexelmill study, dexelmill.study): Dask's distributed scheduler, xarray, netCDF
  python3-distributed python3-xarray python3-netcdf4 python3-tqdm
  # the FMU importer test unpacks the FMUs (they are packed with Python's zipfile)
  unzip
  # the fuzz targets (libFuzzer and the sanitizer runtimes come with clang's runtime package)
  clang libclang-rt-14-dev
  # the real CNC for the hardware-in-the-loop runs (about 2.5 minutes to install)
  linuxcnc-uspace linuxcnc-uspace-dev
)
# DEXELMILL_SETUP_NO_LINUXCNC=1 leaves LinuxCNC out (the HIL tests are then skipped).
if [[ -n "${DEXELMILL_SETUP_NO_LINUXCNC:-}" ]]; then
  packages=("${packages[@]/linuxcnc-uspace*/}")
  packages=(${packages[@]})
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} Debian packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
