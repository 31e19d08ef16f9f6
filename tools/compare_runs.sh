#!/usr/bin/env bash
# Runs the shipped and suite scenarios with two builds of avsa and compares what every run wrote:
# events.jsonl, table1.md, table1.csv, audio_directions.csv and knowledge.yaml byte for byte, and
# summary.json without its wall-clock fields (wall_time_s, real_time_factor, time_share). For
# changes that must not change behaviour (a refactoring): build the commit before the change,
# keep its tools/avsa and tools/avsa-full, build the change, then
#
#   bash tools/compare_runs.sh BEFORE/avsa AFTER/avsa [OUT_DIR] [SWEEP.yaml ...]
#
# SWEEP defaults to scenarios/suite.sweep.yaml (every shipped and suite scenario at 320 x 240)
# and scenarios/modes.sweep.yaml (the flute/violin scenario in every processing mode, 640 x 480
# among them). AVSA_COMPARE_KEEP_BEFORE=1 keeps a baseline already in OUT_DIR. Exit status 0 when every file agrees, 2 when one differs (each is listed), 1 for
# bad arguments.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if (($# < 2)); then
  echo "usage: bash tools/compare_runs.sh BEFORE_AVSA AFTER_AVSA [OUT_DIR] [SWEEP.yaml ...]" >&2
  exit 1
fi
before="$(realpath "$1")"
after="$(realpath "$2")"
out="${3:-$(mktemp -d /tmp/avsa_compare.XXXXXX)}"
shift $(($# < 3 ? $# : 3))
sweeps=("$@")
((${#sweeps[@]} > 0)) || sweeps=("$root/scenarios/suite.sweep.yaml" "$root/scenarios/modes.sweep.yaml")
for b in "$before" "$after"; do
  [[ -x "$b" ]] || { echo "compare_runs.sh: $b: not an executable" >&2; exit 1; }
done

# A sweep's job fails its expectation with exit status 2 and still writes its run: compare
# those too, so the sweep's own status is not this script's.
mkdir -p "$out"
for sweep in "${sweeps[@]}"; do
  name="$(basename "$sweep" .yaml)"
  for side in before after; do
    bin="$before"
    [[ "$side" == after ]] && bin="$after"
    # AVSA_COMPARE_KEEP_BEFORE=1: a baseline already in OUT_DIR is kept (one baseline, many
    # candidates).
    if [[ "$side" == before && "${AVSA_COMPARE_KEEP_BEFORE:-0}" == 1 && -d "$out/before/$name/jobs" ]]; then
      continue
    fi
    rm -rf "$out/$side/$name"
    echo "compare_runs.sh: $side: $bin sweep run $sweep"
    "$bin" sweep run "$sweep" --out "$out/$side/$name" --executor local --max-attempts 1 \
      >"$out/$side.$name.log" 2>&1 || true
  done
done

/usr/bin/python3 - "$out" "${sweeps[@]}" <<'EOF'
import json, os, sys
out, sweeps = sys.argv[1], sys.argv[2:]
files = ["events.jsonl", "table1.md", "table1.csv", "audio_directions.csv", "knowledge.yaml"]
wall_clock = {"wall_time_s", "real_time_factor", "time_share"}
compared, differ = 0, []
for sweep in sweeps:
    name = os.path.splitext(os.path.basename(sweep))[0]
    a_jobs = os.path.join(out, "before", name, "jobs")
    b_jobs = os.path.join(out, "after", name, "jobs")
    jobs = sorted(d for d in os.listdir(a_jobs) if os.path.isdir(os.path.join(a_jobs, d)))
    if not jobs:
        differ.append(f"{name}: the baseline ran no job (see {out}/before.{name}.log)")
    for job in jobs:
        for f in files + ["summary.json"]:
            pa, pb = os.path.join(a_jobs, job, f), os.path.join(b_jobs, job, f)
            if not os.path.exists(pa) and not os.path.exists(pb):
                continue
            if not os.path.exists(pa) or not os.path.exists(pb):
                differ.append(f"{name}/{job}/{f}: written by one build only")
                continue
            with open(pa, "rb") as fa, open(pb, "rb") as fb:
                da, db = fa.read(), fb.read()
            if f == "summary.json":
                ja, jb = json.loads(da), json.loads(db)
                for k in wall_clock:
                    ja.pop(k, None)
                    jb.pop(k, None)
                same = json.dumps(ja, sort_keys=True) == json.dumps(jb, sort_keys=True)
            else:
                same = da == db
            compared += 1
            if not same:
                differ.append(f"{name}/{job}/{f}")
for d in differ:
    print("compare_runs.sh: differs:", d)
print(f"compare_runs.sh: {compared} files compared, {len(differ)} differ ({out})")
sys.exit(2 if differ else 0)
EOF
