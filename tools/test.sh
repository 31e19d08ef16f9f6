#!/usr/bin/env bash
# Sets up (packages, configure, build) and runs the whole test suite with CTest.
#
#   bash tools/test.sh [release|debug|asan]
set -euo pipefail
preset="${1:-release}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/setup.sh" "$preset"
cd "$root"
# Rendering is headless: no test may depend on an X display.
env -u DISPLAY ctest --preset "$preset" -j "$(nproc)"
