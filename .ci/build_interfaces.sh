#!/usr/bin/env bash
# Build the rocket_sim_msgs interface package (msg_defs/) into the virtual environment from the ROS 2
# Jazzy wheels, as a real install's `colcon build` would. Skipped when the built package is newer than
# every interface file.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="$PWD/.venv"
PY="$VENV/bin/python"
# Touched after a successful build (an installed file keeps its source's time, so it cannot serve).
stamp="$VENV/share/rocket_sim_msgs/.built"
if [ -f "$stamp" ] && [ -z "$(find msg_defs -newer "$stamp" -type f)" ]; then
  exit 0
fi
# The wheels' exported CMake files name the wheel build container's Python; point them at this one
# (on a second build they already do, and there is nothing to patch).
PYINC=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
NPINC=$("$PY" -c 'import numpy; print(numpy.get_include())')
unpatched=$(grep -rl '/opt/python/cp311-cp311' "$VENV/share" --include='*.cmake' 2>/dev/null || true)
if [ -n "$unpatched" ]; then
  echo "$unpatched" | xargs sed -i \
    -e "s#/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include#${NPINC}#g" \
    -e "s#/opt/python/cp311-cp311/include/python3.11#${PYINC}#g"
fi
rm -rf build/msg_defs && mkdir -p build
PATH="$VENV/bin:$PATH" cmake -S msg_defs -B build/msg_defs -DCMAKE_INSTALL_PREFIX="$VENV" -DCMAKE_PREFIX_PATH="$VENV" \
  -DPython3_EXECUTABLE="$PY" -DBUILD_TESTING=OFF > build/msg_defs.log 2>&1 || { cat build/msg_defs.log; exit 1; }
PATH="$VENV/bin:$PATH" cmake --build build/msg_defs -j2 >> build/msg_defs.log 2>&1 || { tail -50 build/msg_defs.log; exit 1; }
cmake --install build/msg_defs >> build/msg_defs.log 2>&1 || { tail -50 build/msg_defs.log; exit 1; }
touch "$stamp"
