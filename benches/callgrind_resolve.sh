#!/usr/bin/env bash
# Instructions executed by collision resolution, counted by valgrind's callgrind: a figure
# that other processes on a shared machine cannot disturb, for comparing builds whose wall
# times differ by less than the noise. One thread; one sweep_frames run per binary and frame
# (its two resolutions: the bench's own and the one inside the deformer's evaluation);
# binaries are counted two at a time, each on its own core.
#
#   cargo bench --bench sweep_frames --no-run          # once per build, then copy the binary
#   cp target/release/deps/sweep_frames-<hash> /tmp/base      # (the path cargo prints)
#   bash benches/callgrind_resolve.sh /tmp/base /tmp/new      # BINARY...
#
# DM_BENCH_TIMES picks the frames (default 9: the fists; about two minutes each). Needs
# valgrind (`apt-get install valgrind`). Prints, per binary and frame, the instructions of
# the whole resolution and of its main parts (inclusive counts, millions). Instructions are
# not time (cache misses and parallel speed-up do not show), so check a gain in wall time too.
# Three runs of one binary agreed within 0.1% in the total.
set -euo pipefail
command -v valgrind >/dev/null || { echo "callgrind_resolve.sh: needs valgrind (apt-get install valgrind)" >&2; exit 1; }
[ $# -gt 0 ] || { echo "usage: bash benches/callgrind_resolve.sh BINARY..." >&2; exit 1; }
# Counts are filed and tabulated by file name: two binaries of one name would overwrite.
if [ "$(for b in "$@"; do basename "$b"; done | sort | uniq -d)" ]; then
  echo "callgrind_resolve.sh: give the binaries distinct file names" >&2
  exit 1
fi
times=${DM_BENCH_TIMES:-9}
out=$(mktemp -d)
count() {
  local binary=$1 time=$2 file
  file="$out/$(basename "$binary").t$time"
  DM_BENCH_THREADS=1 DM_BENCH_TIMES="$time" DM_BENCH_RUNS=1 valgrind --tool=callgrind \
    --callgrind-out-file="$file" --collect-atstart=no \
    --toggle-collect='deltamush::sweep::CollisionResolver::resolve' \
    "$binary" --bench >"$file.log" 2>&1 || { echo "$binary at t=$time failed: see $file.log" >&2; return 1; }
  rm -f "$file.log"
}
for time in ${times//,/ }; do
  running=0
  for binary in "$@"; do
    count "$binary" "$time" &
    running=$((running + 1))
    if [ "$running" -ge 2 ]; then
      wait -n
      running=$((running - 1))
    fi
  done
  wait
done
if ls "$out"/*.log >/dev/null 2>&1; then
  echo "some runs failed; their logs are in $out" >&2
  exit 1
fi
python3 - "$out" <<'PY'
import os, re, subprocess, sys
out = sys.argv[1]
parts = [
    ("resolve", "deltamush::sweep::CollisionResolver::resolve"),
    ("static checks", "deltamush::intersections::checker::SelfIntersectionChecker::intersecting_pairs"),
    ("near checks", "deltamush::intersections::checker::SelfIntersectionChecker::intersecting_pairs_near"),
    ("broad phase", "deltamush::sweep::pairs::candidate_pairs"),
    ("sweeps", "deltamush::sweep::events::sweep_pairs"),
    ("event loops", "deltamush::sweep::events::GroupMotion::run"),
    ("replans", "deltamush::sweep::events::EventLoop::replan"),
]
print("| binary | t | " + " | ".join(name for name, _ in parts) + " |")
print("|---|---|" + "---|" * len(parts))
names = [n for n in os.listdir(out) if not n.endswith(".log")]
for name in sorted(names, key=lambda n: (float(n.rsplit(".t", 1)[1]), n)):
    binary, t = name.rsplit(".t", 1)
    report = subprocess.run(
        ["callgrind_annotate", "--inclusive=yes", os.path.join(out, name)],
        capture_output=True, text=True, check=True).stdout
    # A function's lines inlined elsewhere are listed under their own files as well (with
    # smaller counts), and the object name in brackets is not always printed: take the
    # largest inclusive count listed for each function.
    counts = {}
    for line in report.splitlines():
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+[^:\s]+:(\S+)", line)
        if m:
            counts[m[2]] = max(counts.get(m[2], 0), int(m[1].replace(",", "")))
    # A part inlined into its caller (as LTO does to some) has no entry of its own.
    cells = [f"{counts[f] / 1e6:.1f}" if f in counts else "inlined" for _, f in parts]
    print(f"| {binary} | {t} | " + " | ".join(cells) + " |")
PY
rm -rf "$out"
