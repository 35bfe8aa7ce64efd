#!/usr/bin/env bash
# Runs every test of the project: formatting, lints and doc links, the Rust tests (unit,
# integration on the shared characters and CCD queries), the C API tests under ctest (plain
# and with AddressSanitizer + UBSan, against the static and the shared library, header
# drift), the OpenMesh C++ example's parity checks, and the USD adapter's pytest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
export PATH="$HOME/.cargo/bin:$PATH"
jobs=$(nproc)

scripts/setup.sh

step() { printf '\n==== %s ====\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy -D warnings"
cargo clippy --locked --all-targets -- -D warnings

step "cargo doc -D warnings (intra-doc links resolve)"
RUSTDOCFLAGS="-D warnings" cargo doc --locked --no-deps --lib

step "Rust tests"
# The property tests draw their cases from a fixed seed, so a run is reproducible and a
# failure is not left to chance; PROPTEST_RNG_SEED=<another number> explores other cases.
PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-20261218}" cargo test --locked

step "C API tests (release)"
cmake -S capi_tests -B build/capi_tests -DCMAKE_BUILD_TYPE=Release -DDM_CARGO_TARGET_DIR="$root/target" >/dev/null
cmake --build build/capi_tests -j"$jobs"
ctest --test-dir build/capi_tests --output-on-failure

step "C API tests (AddressSanitizer + UBSan)"
cmake -S capi_tests -B build/capi_tests_sanitize -DCMAKE_BUILD_TYPE=Debug -DDM_SANITIZE=ON \
  -DDM_CARGO_TARGET_DIR="$root/target" >/dev/null
cmake --build build/capi_tests_sanitize -j"$jobs"
ctest --test-dir build/capi_tests_sanitize --output-on-failure

if [ -f examples_cpp/CMakeLists.txt ]; then
  step "examples_cpp (OpenMesh parity)"
  cmake -S examples_cpp -B build/examples_cpp -DCMAKE_BUILD_TYPE=Release -DDM_CARGO_TARGET_DIR="$root/target" >/dev/null
  cmake --build build/examples_cpp -j"$jobs"
  ctest --test-dir build/examples_cpp --output-on-failure
fi

if [ -d usd/tests ]; then
  step "usd adapter (pytest)"
  cargo build --locked --release --lib --no-default-features
  DELTAMUSH_LIBRARY="$root/target/release/libdeltamush.so" .venv/bin/python -m pytest usd/tests -q
fi

step "all tests passed"
