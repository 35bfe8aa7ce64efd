#!/usr/bin/env bash
# Installs what the tests need on a fresh Debian machine, skipping what is already there:
# cmake, a C/C++ compiler, OpenMesh and valgrind (examples_cpp), cbindgen 0.29.4 (header drift test) and a
# Python virtual environment with usd-core and pytest (usd/). Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."

missing=()
for pkg in cmake g++ pkg-config libopenmesh-dev python3-venv valgrind; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

export PATH="$HOME/.cargo/bin:$PATH"
if [ "$(cbindgen --version 2>/dev/null)" != "cbindgen 0.29.4" ]; then
  echo "setup: installing cbindgen 0.29.4"
  cargo install --quiet cbindgen --version 0.29.4 --locked
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip >/dev/null
if [ -f usd/pyproject.toml ]; then
  .venv/bin/python -m pip install --quiet pytest ./usd
else
  .venv/bin/python -m pip install --quiet pytest usd-core
fi
echo "setup: done"
