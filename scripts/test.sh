#!/usr/bin/env bash
# The whole test suite, on a fresh machine that has only the Rust toolchain and Python 3:
#   ./scripts/test.sh
# It makes its own virtual environment (.venv), installs maturin, numpy, scipy, pytest and mypy
# (and the optional extras pandas, dask[distributed] and pyarrow) into it, lints, runs the Rust tests, builds and installs the Python wheel, and runs pytest:
# python/tests (the package) and tests/ (across the interfaces: the docs' commands and
# snippets, the CLI's JSON against Python's dicts, the golden vectors against scipy).
set -euo pipefail
cd "$(dirname "$0")/.."

venv=${GAITCAL_VENV:-.venv}
step() { printf '\n==> %s\n' "$*"; }

step "Python environment ($venv)"
python3 -m venv "$venv"
py="$venv/bin/python"
"$py" -m pip install --quiet --disable-pip-version-check "maturin>=1.9.4,<2" "numpy>=1.21" scipy pytest mypy pandas "dask[distributed]" pyarrow

step "cargo fmt --check and clippy -D warnings"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --locked --quiet -- -D warnings
# The core without its simulators (the default feature `simulate`) still builds.
cargo check -p gaitcal --no-default-features --tests --examples --locked --quiet
# The crate's documentation has no broken or private link.
RUSTDOCFLAGS="-D warnings" cargo doc -p gaitcal --no-deps --locked --quiet

step "Rust tests (core, CLI)"
cargo test --workspace --exclude gaitcal-python --locked

step "Python wheel (pip install ./python)"
"$py" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./python

step "pytest"
GAITCAL_CLI="$PWD/target/debug/gaitcal" "$py" -m pytest -q python/tests tests

echo
echo "all tests passed"
