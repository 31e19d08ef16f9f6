#!/usr/bin/env bash
# A bounded libFuzzer run of one target (CTest, `fuzz` preset): new inputs go to a scratch
# corpus, the committed seeds are read only; a crash leaves its input under ARTIFACTS (commit
# it to tests/fuzz/corpus/TARGET so that the normal suite replays it).
#   smoke.sh FUZZER SEEDS ARTIFACTS SECONDS
set -euo pipefail
fuzzer="$1"; seeds="$2"; artifacts="$3"; seconds="$4"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$artifacts"
"$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$work" "$seeds"
