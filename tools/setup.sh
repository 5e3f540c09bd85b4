#!/usr/bin/env bash
# Set up everything uavplan needs on a fresh Debian machine: system libraries (as root,
# with apt-get), a project-local virtual environment in .venv, and the package with all
# its extras from PyPI. Safe to run again: it only installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

# System packages: GL for offscreen 3D rendering (VTK segfaults without one) and
# Chromium for the browser tests. Installed only when missing.
APT_PACKAGES="libegl1 libgl1-mesa-dri"
if [ "${UAVPLAN_BROWSER_TESTS:-1}" = "1" ]; then APT_PACKAGES="$APT_PACKAGES chromium"; fi
missing=""
for p in $APT_PACKAGES; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
if [ -n "$missing" ]; then
  if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
    echo "setup: apt-get install$missing"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing >/dev/null
  else
    echo "setup: please install these Debian packages:$missing (not root, skipped)" >&2
  fi
fi

# pip prints a harmless warning per package about a local mirror folder on some machines;
# hide those lines but keep pip's exit status.
pip_quiet() { "$@" 2>&1 | { grep -v "is ignored: it is neither" || true; }; return "${PIPESTATUS[0]}"; }

PYTHON=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
pip_quiet .venv/bin/python -m pip install -q --upgrade pip
pip_quiet .venv/bin/python -m pip install -q -e ".[dev]"
# djitellopy is only an independent check in the tests; its video dependencies are not needed.
pip_quiet .venv/bin/python -m pip install -q --no-deps "djitellopy==2.5.0" av "cbs-mapf==0.5" "space-time-astar==0.8"
.venv/bin/python -c "import uavplan, numba, vedo, jupytext, nbclient, hypothesis" \
  || { echo "setup: the environment is incomplete" >&2; exit 1; }
echo "setup: ready ($(.venv/bin/python --version), uavplan $(.venv/bin/python -c 'import uavplan; print(uavplan.__version__)'))"
