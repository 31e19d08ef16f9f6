#!/usr/bin/env bash
# avsa audio against ODAS (introlab/odas, SRP-PHAT localisation and Kalman tracking) on one
# 60 s four-channel recording: CPU time (user + system) of each, run alternately, and the
# ratio of the medians. ODAS is not part of avsa: build it yourself from its repository
# (it needs libfftw3-dev, libasound2-dev, libconfig-dev, libpulse-dev) and pass its build
# directory.
#
#   bash bench/peers/odas/compare.sh ODAS_BUILD_DIR [RUNS] [HOP]
#
# RUNS (default 3) alternate runs of each; HOP (default 512) ODAS's hop in samples (its frame
# is 1024, as avsa's; avsa's hop is 360). Needs /usr/bin/time and Debian's python3 with numpy.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
odas_build="${1:?usage: compare.sh ODAS_BUILD_DIR [RUNS] [HOP]}"
runs="${2:-3}"
hop="${3:-512}"
avsa="${AVSA:-$root/build/release/tools/avsa}"
odaslive="$odas_build/bin/odaslive"
for f in "$avsa" "$odaslive" /usr/bin/time; do
  [[ -x "$f" ]] || { echo "compare.sh: $f: not an executable" >&2; exit 1; }
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT INT TERM

# The recording: the flute/violin scene, the violin from 0 s, the flute from 2 s, the body
# turning 30 degrees at 0.5 s (motor noise), 70 dB SPL each.
"$avsa" audio-sim "$root/models/flute_violin.xml" --source violin:violin@70 \
  --source flute:flute@70/2-60 --joint body_yaw=30 --seconds 60 --out "$work/rec.wav" >/dev/null
# ODAS reads raw interleaved integers: the float WAV as signed 32-bit.
/usr/bin/python3 - "$work/rec.wav" "$work/rec.raw" <<'PY'
import struct, sys
import numpy as np
data = open(sys.argv[1], "rb").read()
pos, fmt = 12, None
while pos + 8 <= len(data):
    tag, size = data[pos:pos + 4], struct.unpack("<I", data[pos + 4:pos + 8])[0]
    if tag == b"fmt ":
        fmt = struct.unpack("<HHIIHH", data[pos + 8:pos + 24])
    if tag == b"data":
        x = np.frombuffer(data[pos + 8:pos + 8 + size], dtype="<f4")
        break
    pos += 8 + size + (size & 1)
assert fmt is not None and fmt[1] == 4 and fmt[2] == 48000, fmt
np.clip(x * 2147483647.0, -2147483648.0, 2147483647.0).astype("<i4").tofile(sys.argv[2])
PY
sed -e "s|@RAW@|$work/rec.raw|" -e "s|@POTS@|$work/pots.json|" -e "s|@TRACKS@|$work/tracks.json|" \
  -e "s|@HOP@|$hop|g" -e "s|@FRAME@|1024|" "$here/sig_48k.cfg.in" >"$work/odas.cfg"

cpu() {  # CPU seconds (user + system) of the command
  /usr/bin/time -f "%U %S" -o "$work/time" "$@" >/dev/null 2>"$work/stderr" ||
    { cat "$work/stderr" >&2; exit 3; }
  awk '{printf "%.3f\n", $1 + $2}' "$work/time"
}
median() { sort -n | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
: >"$work/avsa.txt"
: >"$work/odas.txt"
for ((i = 1; i <= runs; ++i)); do
  cpu "$odaslive" -c "$work/odas.cfg" >>"$work/odas.txt"
  cpu "$avsa" audio "$work/rec.wav" --motor-log "$work/rec.motors.jsonl" \
    --json "$work/avsa.json" >>"$work/avsa.txt"
done
a="$(median <"$work/avsa.txt")"
o="$(median <"$work/odas.txt")"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "ODAS  (hop $hop): $(paste -sd' ' "$work/odas.txt") s CPU, median $o s"
echo "avsa audio:      $(paste -sd' ' "$work/avsa.txt") s CPU, median $a s"
awk -v a="$a" -v o="$o" 'BEGIN {printf "avsa / ODAS = %.3f (avsa %.2fx faster)\n", a / o, o / a}'
echo "ODAS tracked-source lines: $(grep -c '"id"' "$work/tracks.json" || true)"
