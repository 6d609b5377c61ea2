#!/usr/bin/env bash
# Installs the Debian 12 packages sensorflow builds with (as root, or through sudo).
set -euo pipefail
packages=(
  cmake g++ make
  libeigen3-dev libboost-dev libboost-filesystem-dev libboost-graph-dev
  libtomlplusplus-dev doctest-dev libcli11-dev
  nlohmann-json3-dev   # every JSON output (sensorflow/json.hpp)
  libfftw3-dev pkg-config  # the spectral plugin's Welch PSD (double-precision FFTs of any length)
  libzmq3-dev cppzmq-dev  # the live plugin's ZeroMQ source and sink
  libhdf5-dev libmatio-dev  # hdf5_source/hdf5_sink and mat_source (MATLAB v4, v5/v7, v7.3)
  python3-h5py         # tests/formats reads hdf5_sink's files back with it
  python3-zmq          # tests/live talks ZeroMQ to them
  libopenmpi-dev openmpi-bin
  python3-matplotlib   # scripts/gyro/figures.py (the gyro chain's figures, checked by its test)
  python3-dev pybind11-dev python3-numpy  # the Python module (framework/python)
  python3-pytest       # its tests (tests/python)
  python3-scipy python3-statsmodels  # examples/python/gyro_chain.py compares with them (tested)
  graphviz             # `sensorflow dot GRAPH | dot -Tsvg` (README); the CLI test reads the output back
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "all build packages are installed"
  exit 0
fi
as_root=()
[[ $(id -u) -eq 0 ]] || as_root=(sudo)
echo "installing: ${missing[*]}"
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
