#!/usr/bin/env bash
# Sets up miso_cpp on a fresh Debian 12 machine: Debian's packages (as root, or through sudo), then a
# project virtual environment in .venv (Debian's python3 refuses system-wide pip installs, PEP 668)
# holding the package, built as a wheel into dist/ and installed with its test and docs extras. The
# wheel is kept: a test installs it into a fresh virtual environment with the declared dependencies only.
#   PYTHON=...     the interpreter the environment is made from (default: python3 on PATH)
#   MISO_VENV=...  where the environment lives (default: .venv in the checkout)
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake ninja-build pkg-config git \
  libeigen3-dev libnlopt-cxx-dev libnlopt-dev doctest-dev \
  python3 python3-dev python3-pip python3-venv >/dev/null

VENV=${MISO_VENV:-.venv}
if [ ! -x "$VENV/bin/python" ]; then
  "${PYTHON:-python3}" -m venv "$VENV"
fi
PY="$VENV/bin/python"
$PY -m pip install --quiet --upgrade pip
$PY -m pip install --quiet "scikit-build-core>=0.10" "pybind11>=2.12" "cmake>=3.18" ninja numpy scipy
rm -f dist/miso_cpp-*.whl
$PY -m pip wheel --quiet --no-deps --wheel-dir dist .
wheel=$(ls dist/miso_cpp-*.whl)
$PY -m pip install --quiet --force-reinstall --no-deps "$wheel"
$PY -m pip install --quiet "${wheel}[test,docs]"
# Cross-validation references (tests only). mealpy 3.0.3 pins numpy<=1.26 in its metadata but runs on
# current numpy, so it is installed without its dependency pins.
$PY -m pip install --quiet --no-deps mealpy==3.0.3 opfunu==1.0.4
echo "miso_cpp $($PY -c 'import miso_cpp; print(miso_cpp.__version__)') installed in $VENV" \
     "(run it as $VENV/bin/miso-cpp, or activate: . $VENV/bin/activate)"
