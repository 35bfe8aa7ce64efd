#!/usr/bin/env bash
# Bakes every shared character with the `deltamush` command (whole animation; the 53k
# MakeHuman at 1 fps) and prints the README's bake table from the JSON reports.
# Usage: bash benches/bake_table.sh [OUT_DIR]   (needs ../shared/data/assets; takes minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
assets=../shared/data/assets
out=${1:-target/bake_table}
mkdir -p "$out"
rm -f "$out/wall.txt"
cargo build --release --quiet
bin=target/release/deltamush
for asset in huesitos.glb Fox.glb CesiumMan.glb BCN_Epileptic.glb MakeHuman_female_game_engine.glb \
    MakeHuman_female_game_engine_subdiv1.glb; do
    fps=()
    [[ $asset == *subdiv1* ]] && fps=(--fps 1)
    start=$(date +%s.%N)
    "$bin" bake "$assets/$asset" --out "$out/${asset%.glb}.glb" --report "$out/${asset%.glb}.json" \
        "${fps[@]}" > /dev/null
    end=$(date +%s.%N)
    echo "$asset $(echo "$end - $start" | bc)" >> "$out/wall.txt"
done
python3 - "$out" <<'PY'
import json, statistics, sys
out = sys.argv[1]
wall = dict(line.split() for line in open(f"{out}/wall.txt"))
print("| file | animation | frames | rest | skinning | mush | delta mush | result | new | beyond (frames) | events | ms | wall |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for asset, seconds in wall.items():
    r = json.load(open(f"{out}/{asset[:-4]}.json"))
    frames = r["frames"]
    def col(key):
        values = [f["intersections"][key] for f in frames]
        return f"{sum(values)} / {max(values)}"
    beyond = [f["intersections"]["result_beyond_mush"] for f in frames]
    new = sum(f["intersections"]["result_new"] for f in frames)
    events = sum(f["events"] for f in frames)
    ms = statistics.median(f["milliseconds"] for f in frames)
    animation = r["animation"].replace("|", "\\|")
    print(f"| {asset} | {animation} | {len(frames)} | {r['rest_intersections']} | {col('skinning')} | "
          f"{col('mush')} | {col('delta_mush')} | {col('result')} | {new} | {sum(beyond)} "
          f"({sum(1 for b in beyond if b)}) | {events} | {ms:.1f} | {float(seconds):.2f} s |")
PY
