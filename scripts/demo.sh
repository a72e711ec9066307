#!/usr/bin/env bash
# The main job: set up .venv/ and run the flexarm demo.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
scripts/setup.sh
exec .venv/bin/flexarm demo "$@"
