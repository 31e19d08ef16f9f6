#!/usr/bin/env bash
# The main job: sets up (packages, configure, build), then runs the flute/violin scenario of
# Sect. 8.5 headless (the closed loop in simulation) and writes its report to out/flute_violin/
# (report.html, Table 1, summary, images, video); also the stereo view at t = 0 to out/stereo.png.
#
#   bash tools/demo.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/setup.sh" release
cd "$root"
mkdir -p out
build/release/tools/avsa render models/flute_violin.xml --stereo --size 640x480 --quality best \
  --out out/stereo.png --info out/stereo.json
status=0
build/release/tools/avsa run scenarios/flute_violin.yaml --out out/flute_violin || status=$?
echo "demo: the report is $root/out/flute_violin/report.html (Table 1: out/flute_violin/table1.md)"
exit "$status"
