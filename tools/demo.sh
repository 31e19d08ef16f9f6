#!/usr/bin/env bash
# The main job: sets up (packages, configure, build), then renders the SIG robot's stereo view of
# the flute/violin scene to out/stereo.png (left | right), with the cameras' intrinsics and poses
# in out/stereo.json.
#
#   bash tools/demo.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/setup.sh" release
cd "$root"
mkdir -p out
build/release/tools/avsa render models/flute_violin.xml --stereo --size 640x480 --quality best \
  --out out/stereo.png --info out/stereo.json
echo "demo: the stereo view is in $root/out/stereo.png"
