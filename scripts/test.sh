#!/usr/bin/env bash
# Set up, then lint and run the test suite. `--slow` runs only the slow end-to-end tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export MUJOCO_GL=${MUJOCO_GL:-egl}
if [ "${1:-}" = "--slow" ]; then
  exec .venv/bin/python -m pytest -q -m slow
fi
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/python -m pytest -q -m "not slow"
