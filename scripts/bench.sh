#!/usr/bin/env bash
# One command for the whole speed comparison on a fresh Debian machine (Python >= 3.10, Rust):
# opspace (Rust core and Python API) side by side with Pinocchio 4.1 (C++ and its Python
# bindings) and MuJoCo (C), same models, same states, one run, ratios. It
#   1. installs Debian's Eigen headers and a C++ compiler when they are missing (as root, with
#      apt-get; otherwise it says what to install),
#   2. makes (or reuses) the venv benchmarks/.venv (BENCH_VENV=DIR to use another one) and
#      installs opspace into it in release mode (maturin develop --release, incremental in
#      target/) with the `bench` extra: pin, example-robot-data, mujoco, and
#      cmeel-urdfdom-headers (urdfdom's headers, which the C++ build needs and `pin` lacks),
#   3. runs benchmarks/run_all.py, which builds benchmarks/pinocchio_cpp, benchmarks/mujoco_c
#      and the opspace bench binary, and writes benchmarks/RESULTS.md.
# Arguments go to run_all.py (e.g. --rounds 3, --robots panda, --instructions, --skip-cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"

need_apt=()
[ -f /usr/include/eigen3/Eigen/Core ] || need_apt+=(libeigen3-dev)
command -v g++ >/dev/null 2>&1 || need_apt+=(g++)
if [ "${#need_apt[@]}" -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "scripts/bench.sh: apt-get install ${need_apt[*]}" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null
  else
    echo "scripts/bench.sh: needs ${need_apt[*]} (apt-get install ${need_apt[*]}, or EIGEN_INCLUDE=DIR)" >&2
    [ -n "${EIGEN_INCLUDE:-}" ] || exit 1
  fi
fi

venv="${BENCH_VENV:-$root/benchmarks/.venv}"
if [ ! -x "$venv/bin/python" ]; then
  echo "scripts/bench.sh: creating the venv $venv" >&2
  python3 -m venv "$venv"
fi
py="$venv/bin/python"
"$py" -m pip install -q --upgrade pip
"$py" -m pip install -q "maturin>=1.9.4,<2"
echo "scripts/bench.sh: building opspace (release) into $venv" >&2
# Builds run under `nice` (BENCH_NICE, default 10: the machine may be shared; the timed runs are not
# niced); run_all.py nices its C++ and cargo builds the same way.
export BENCH_NICE="${BENCH_NICE:-10}"
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" nice -n "$BENCH_NICE" "$py" -m maturin develop --release -q -E bench >&2

# One BLAS thread (run_all.py sets it too): a control tick is single-threaded.
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
exec "$py" benchmarks/run_all.py "$@"
