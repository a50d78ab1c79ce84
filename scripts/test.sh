#!/usr/bin/env bash
# Sets up and runs every test: the Rust workspace and the Python package.
# As root on Debian it installs Chromium for the browser test of the viewer.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  else
    echo "scripts/test.sh: the browser test needs Debian's chromium (apt-get install chromium)" >&2
  fi
fi
python3 -m pip install --upgrade pip >/dev/null
python3 -m pip install ".[test]"
cargo test --workspace
python3 -m pytest -q
