#!/usr/bin/env bash
# Installs the Debian packages the project builds, tests and runs with (as root, or via sudo).
# Skips apt entirely when everything is already there. FFVO_WITH_TORCH=1 adds PyTorch for the
# reference, conversion checks and training (not needed to build, test or run).
set -euo pipefail
pkgs=(cmake g++ make pkg-config git
      libeigen3-dev libceres-dev libopen3d-dev libglfw3-dev libosmesa6-dev
      libpng-dev libjpeg-dev libopencv-dev
      libgtest-dev libgmock-dev libbenchmark-dev libdnnl-dev libopenblas-dev
      xvfb xauth libgl1-mesa-dri unzip colmap python3 python3-venv python3-numpy
      python3-opencv   # python3-opencv: the ORB VO anchor of tools/eval_real.py
      python3-dev python3-pybind11 python3-pytest)  # the Python package's module and its tests
if [ "${FFVO_WITH_TORCH:-0}" = 1 ]; then pkgs+=(python3-torch python3-numpy); fi
source "$(dirname "$0")/ci/apt_ensure.sh"
apt_ensure install_deps "${pkgs[@]}"
