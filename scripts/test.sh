#!/usr/bin/env bash
# The test command: set up .venv/ with the test tools, lint, then run the whole suite.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
scripts/setup.sh --test
.venv/bin/ruff check flexarm_msgs_py flexarm_nodes flexarm_studies test bench
.venv/bin/python -m pytest "$@"
