#!/usr/bin/env bash
# Set up (with the Ray extra, so the sweep tests run), then lint and run the test suite.
# `--slow` runs only the slow end-to-end tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --ray
export MUJOCO_GL=${MUJOCO_GL:-egl}
if [ "${1:-}" = "--slow" ]; then
  exec .venv/bin/python -m pytest -q -m slow
fi
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/python -m pytest -q -m "not slow"
