#!/usr/bin/env bash
# Set up admitgym in ./.venv: the CPU build of torch first (a plain torch requirement would pull a CUDA
# build of several GB), then the package with its dev tools. Safe to run again; it only adds what is missing.
# `--ray` also installs the optional Ray extra (admitgym sweep, evaluate --ray).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
if ! .venv/bin/python -c "import torch" 2>/dev/null; then
  echo "setup: installing the CPU build of torch"
  .venv/bin/python -m pip install --quiet "torch==2.13.0" \
    || .venv/bin/python -m pip install --quiet torch --index-url https://download.pytorch.org/whl/cpu
fi
extras="dev"
[ "${1:-}" = "--ray" ] && extras="dev,ray"
echo "setup: installing admitgym and its dependencies ([$extras])"
.venv/bin/python -m pip install --quiet -e ".[$extras]"
echo "setup: done (.venv/bin/admitgym --help)"
