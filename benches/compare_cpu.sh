#!/usr/bin/env bash
# Interleaved one-thread CPU comparison of sweep_frames builds, for changes too small to see
# through a shared machine's noise in wall time. Each round runs every binary once in turn
# (DM_BENCH_THREADS=1 DM_BENCH_CPU=1 DM_BENCH_RUNS=1) and the medians per binary and frame are
# printed at the end.
#
#   cargo build --release --bench sweep_frames      # once per build to compare, then copy
#   cp target/release/deps/sweep_frames-<hash> /tmp/base     # (the hash cargo prints)
#   bash benches/compare_cpu.sh 20 /tmp/base /tmp/new        # ROUNDS BINARY...
#
# DM_BENCH_TIMES picks the frames (default 9,7: the fists and the hug). Check an exact change
# with DM_BENCH_STATS=1 first: the digests must be equal.
set -euo pipefail
rounds=$1
shift
times=${DM_BENCH_TIMES:-9,7}
out=$(mktemp)
for _ in $(seq 1 "$rounds"); do
  for binary in "$@"; do
    DM_BENCH_THREADS=1 DM_BENCH_CPU=1 DM_BENCH_TIMES="$times" DM_BENCH_RUNS=1 "$binary" --bench 2>&1 |
      grep "CPU time" | sed "s|^|$binary |"
  done
done >"$out"
python3 - "$out" <<'PY'
import collections, re, statistics, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    m = re.match(r"(\S+) t=([\d.]+): resolve CPU time of the calling thread ([\d.]+) ms", line)
    if m:
        runs[(m[1], m[2])].append(float(m[3]))
print("| binary | t | median CPU ms | runs | min | max |")
print("|---|---|---|---|---|---|")
for (binary, t), values in sorted(runs.items(), key=lambda kv: (float(kv[0][1]), kv[0][0])):
    print(f"| {binary} | {t} | {statistics.median(values):.1f} | {len(values)} | {min(values):.1f} | {max(values):.1f} |")
PY
rm -f "$out"
