#!/usr/bin/env bash
# The whole test suite, on a fresh machine that has only the Rust toolchain and Python 3:
#   ./scripts/test.sh
# It makes its own virtual environment (.venv), installs maturin, numpy, scipy, pytest and mypy
# into it, lints, runs the Rust tests, checks the golden vectors against scipy, builds and
# installs the Python wheel, and runs pytest.
set -euo pipefail
cd "$(dirname "$0")/.."

venv=${GAITCAL_VENV:-.venv}
step() { printf '\n==> %s\n' "$*"; }

step "Python environment ($venv)"
python3 -m venv "$venv"
py="$venv/bin/python"
"$py" -m pip install --quiet --disable-pip-version-check "maturin>=1.9.4,<2" "numpy>=1.21" scipy pytest mypy

step "cargo fmt --check and clippy -D warnings"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --locked --quiet -- -D warnings

step "Rust tests (core, CLI)"
cargo test --workspace --exclude gaitcal-python --locked

step "golden vectors are what make_golden.py gives with this scipy"
"$py" fixtures/golden/make_golden.py --check

step "Python wheel (pip install ./python)"
"$py" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./python

step "pytest"
GAITCAL_CLI="$PWD/target/debug/gaitcal" "$py" -m pytest -q python/tests

echo
echo "all tests passed"
