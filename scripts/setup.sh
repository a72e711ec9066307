#!/usr/bin/env bash
# Create or update the virtual environment .venv/ in the checkout and install flexarm into it.
# Idempotent: re-running only installs what changed. Usage: scripts/setup.sh [--test]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
py="${FLEXARM_PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$py" -m venv .venv
fi
req=requirements.txt
[ "${1:-}" = "--test" ] && req=requirements-test.txt
stamp=".venv/.flexarm-$(cat requirements.txt requirements-test.txt setup.py | sha1sum | cut -c1-12)-$(basename "$req")"
if [ ! -f "$stamp" ]; then
  .venv/bin/python -m pip install --quiet --disable-pip-version-check --upgrade pip 'setuptools<80' wheel
  .venv/bin/python -m pip install --quiet --disable-pip-version-check -r "$req"
  .venv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
  touch "$stamp"
fi
# tf2_msgs, control_msgs (FollowJointTrajectory) and flexarm_interfaces: no pip wheels exist, so
# they are generated and compiled against the ROS wheels into .venv (cmake + C++ compiler; about
# 1.5 min of a free machine the first time, cached on the interface files' hash afterwards)
scripts/build_interfaces.sh .venv
# compile the MPC's QP kernel once (numba caches it beside the source; ~20 s cold, 0.5 s after)
.venv/bin/python -m flexarm_nodes.planning.banded_ipm
