#!/usr/bin/env bash
# Sets up (packages, configure, build) and runs the whole test suite with CTest; then the
# sanitizer job: the `fuzz` preset (clang-14 with ASan and UBSan) builds the libFuzzer targets
# and the libraries' unit tests, runs the unit tests and each fuzz target for a bounded time
# (docs/reliability.md).
#
#   bash tools/test.sh [release|debug|asan] [--stress] [--no-fuzz]
#
# --stress: every test three times in a row while stress-ng keeps every core busy (a test must
# not depend on how fast the machine runs); stress-ng is stopped by its pid afterwards.
set -euo pipefail
preset="release"
stress=0
fuzz=1
for a in "$@"; do
  case "$a" in
    release | debug | asan) preset="$a" ;;
    --stress) stress=1 ;;
    --no-fuzz) fuzz=0 ;;
    *) echo "test.sh: unknown argument '$a' (expected release|debug|asan, --stress, --no-fuzz)" >&2; exit 1 ;;
  esac
done
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/setup.sh" "$preset"
cd "$root"
repeat=()
stress_pid=""
stop_stress() { [[ -n "$stress_pid" ]] && kill "$stress_pid" 2>/dev/null && wait "$stress_pid" 2>/dev/null; stress_pid=""; }
trap stop_stress EXIT
if ((stress)); then
  stress-ng --cpu "$(nproc)" --timeout 0 --quiet &
  stress_pid=$!
  repeat=(--repeat until-fail:3)
  echo "test.sh: stress-ng (pid $stress_pid) keeps $(nproc) cores busy; every test runs 3 times"
fi
# Rendering is headless: no test may depend on an X display.
env -u DISPLAY ctest --preset "$preset" -j "$(nproc)" "${repeat[@]}"
stop_stress
if ((fuzz)); then
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz
  # The unit tests under the sanitizers, without those that render or sweep for minutes there
  # (docs/reliability.md, "Sanitizers in CI"); the normal presets run every test.
  long='OnRenders|EndStoppedCorners\.PolygonsAtAnyRotation|InterauralDifferencesMatchThePointSourceSphere'
  env -u DISPLAY ctest --preset fuzz -j "$(nproc)" -E "$long"
fi
