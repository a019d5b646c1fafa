#!/usr/bin/env bash
# The project's test command: lint, format check, type check, the layers (import-linter's
# contracts in pyproject.toml, docs/architecture.md §1), then the test suite.
# Run from the repository root after the README's set-up command.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
"$PY" -m ruff check .
"$PY" -m ruff format --check .
"$PY" -m mypy
"$PY" -c "from importlinter.cli import lint_imports_command; lint_imports_command()" --no-logo
# Two workers, each file whole on one (its module fixtures computed once), the files that read
# the shipped runs together, the costliest queued first (tests/conftest.py): docs/testing.md.
# One BLAS thread each: two workers already fill the two cores, and OpenBLAS threads on top
# of them only spin (a user's own setting is kept).
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
"$PY" -m pytest -n 2 --dist loadgroup --no-loadscope-reorder "$@"
