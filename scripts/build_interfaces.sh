#!/usr/bin/env bash
# Build the interface packages in interfaces/ (tf2_msgs, control_msgs' FollowJointTrajectory,
# flexarm_interfaces) against the ROS 2 Jazzy pip wheels and install them into the venv prefix,
# where `import tf2_msgs.msg` etc. then work with no extra environment.
# Usage: scripts/build_interfaces.sh [VENV]   (default: .venv of the checkout)
# Needs cmake (>= 3.8), make and a C++ compiler; as root it apt-get installs the missing ones.
# Cached: skipped when the hash of interfaces/, requirements-interfaces.txt and this script
# matches the last successful build. A package already importable from outside the venv (a
# full ROS install, e.g. /opt/ros/jazzy sourced) is not built: the system's one is used.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$(cd "${1:-$here/.venv}" && pwd)"
py="$venv/bin/python3"
[ -x "$py" ] || { echo "build_interfaces: no python at $py (run scripts/setup.sh)" >&2; exit 2; }
packages=(tf2_msgs control_msgs flexarm_interfaces)

hash="$(cd "$here" && find interfaces requirements-interfaces.txt scripts/build_interfaces.sh \
  -type f -print0 | sort -z | xargs -0 sha1sum | sha1sum | cut -c1-12)"
stamp="$venv/.flexarm-interfaces-$hash"
if [ -f "$stamp" ]; then
  exit 0
fi

need_tools=()
command -v cmake >/dev/null || need_tools+=(cmake)
command -v make >/dev/null || need_tools+=(make)
command -v c++ >/dev/null || need_tools+=(g++)
if [ "${#need_tools[@]}" -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "build_interfaces: installing ${need_tools[*]} (apt-get)" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_tools[@]}" >/dev/null
  else
    echo "build_interfaces: missing ${need_tools[*]}: install them (e.g. apt-get install cmake make g++) and re-run" >&2
    exit 2
  fi
fi

"$py" -m pip install --quiet --disable-pip-version-check -r "$here/requirements-interfaces.txt"

# About 20 rosidl_generator_py export files of the wheels carry the wheel build machine's Python
# and numpy include directories (/opt/python/cp3XX-cp3XX/...); point them at this venv's (idempotent).
pyinc="$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
npinc="$("$py" -c 'import numpy; print(numpy.get_include())')"
shopt -s nullglob
for f in "$venv"/share/*/cmake/*rosidl_generator_pyExport.cmake; do
  sed -i -E \
    -e "s#/opt/python/cp3[0-9]+-cp3[0-9]+t?/include/python3\.[0-9]+t?#${pyinc}#g" \
    -e "s#/opt/python/cp3[0-9]+-cp3[0-9]+t?/lib/python3\.[0-9]+t?/site-packages/numpy/_core/include#${npinc}#g" \
    "$f"
done
shopt -u nullglob

# shellcheck disable=SC2016
sys_prefix_of() {  # where outside the venv a package is already installed, if anywhere
  "$py" - "$1" "$venv" <<'PY'
import importlib.util, os, sys
name, venv = sys.argv[1], os.path.realpath(sys.argv[2])
spec = importlib.util.find_spec(name)
if spec and spec.origin and not os.path.realpath(spec.origin).startswith(venv + os.sep):
    print(os.path.dirname(spec.origin))
PY
}

build="$(mktemp -d "${TMPDIR:-/tmp}/flexarm-interfaces.XXXXXX")"
trap 'rm -rf "$build"' EXIT
export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$venv${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export PATH="$venv/bin:$PATH"
jobs="$(nproc 2>/dev/null || echo 2)"
for pkg in "${packages[@]}"; do
  sys="$(sys_prefix_of "$pkg")"
  if [ -n "$sys" ]; then
    echo "build_interfaces: $pkg: using the installed one ($sys)" >&2
    continue
  fi
  echo "build_interfaces: building $pkg" >&2
  log="$build/$pkg.log"
  if ! { cmake -S "$here/interfaces/$pkg" -B "$build/$pkg" \
           -DCMAKE_INSTALL_PREFIX="$venv" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
           -DPython3_EXECUTABLE="$py" \
         && cmake --build "$build/$pkg" -j "$jobs" \
         && cmake --install "$build/$pkg"; } >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "build_interfaces: building $pkg failed (log above)" >&2
    exit 1
  fi
done
"$py" -c 'import tf2_msgs.msg, control_msgs.action, flexarm_interfaces.action' \
  || { echo "build_interfaces: the built interfaces do not import" >&2; exit 1; }
rm -f "$venv"/.flexarm-interfaces-*
touch "$stamp"
