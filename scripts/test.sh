#!/usr/bin/env bash
# Sets up and runs every test: the Rust workspace and the Python package.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --upgrade pip >/dev/null
python3 -m pip install ".[test]"
cargo test --workspace
python3 -m pytest -q
