#!/usr/bin/env bash
# Ours against Tight-Inclusion (PyPI ipctk) on ../shared/data/ccd-queries, in one run, one
# table: bash benches/ipctk_compare.sh [--tolerance X] [--max-iterations N] [--repeat R]
# Makes a venv under target/ipctk-venv with ipctk and numpy on first use.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/ipctk-venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import ipctk" 2>/dev/null; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet ipctk numpy
fi
cargo build --release --quiet --example ccd_throughput
"$venv/bin/python" benches/ipctk_compare.py --ours target/release/examples/ccd_throughput "$@"
