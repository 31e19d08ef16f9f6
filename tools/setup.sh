#!/usr/bin/env bash
# Installs every Debian 12 package avsa needs (as root, through apt only), then configures and
# builds the given CMake preset (default: release). Idempotent: when every package is already
# installed it runs no apt command at all and prints nothing but the build's own output.
#
#   bash tools/setup.sh [release|debug|asan]
set -euo pipefail

preset="${1:-release}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config clang-format
  # simulation and rendering
  libmujoco-dev libqhull-dev libosmesa6-dev
  # numerics, images, signals
  libeigen3-dev libopencv-dev libfftw3-dev libsndfile1-dev libpng-dev libsamplerate0-dev
  # real sounds: General MIDI instruments (FluidSynth and a small SoundFont), speech (eSpeak NG)
  libfluidsynth-dev libglib2.0-dev timgm6mb-soundfont libespeak-ng-dev espeak-ng-data
  # configuration, CLI, logging
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev
  # the live view (avsa run --view: OpenCV's window on X) and its test under a virtual display
  libxcb1-dev xvfb x11-apps
  # hardware drivers (VISCA PTZ on a serial port, the motor controller over Modbus, ALSA)
  libserialport-dev libmodbus-dev libasound2-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev libboost-graph-dev
  # sweeps: a real one-node SLURM cluster in the tests, the HTML report checked in Chromium
  slurm-wlm munge chromium
  # reliability: libFuzzer (clang-14 and its runtime), the loaded-machine run of the suite
  clang-14 libclang-rt-14-dev stress-ng
  # the Python module (pybind11) and its tests and example, for Debian's /usr/bin/python3
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python-matplotlib-data
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} > 0)); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup: missing Debian packages: ${missing[*]}" >&2
    echo "setup: run this script as root (or install them with apt-get) and try again" >&2
    exit 1
  fi
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cd "$root"
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset"
