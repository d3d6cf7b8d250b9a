#!/bin/sh
# Installs client/python into a fresh virtual environment exactly as README.md says (Debian 12:
# system python3-grpcio, python3-protobuf and pip through --system-site-packages, no download).
# Usage: install.sh VENV_DIR CLIENT_PYTHON_DIR
set -eu
venv=$1
src=$2
rm -rf "$venv"
/usr/bin/python3 -m venv --system-site-packages --without-pip "$venv"
"$venv/bin/python" -m pip install --no-deps --no-build-isolation --no-index --quiet "$src"
"$venv/bin/python" -c "import mspddp_planner; print('installed', mspddp_planner.__file__)"
