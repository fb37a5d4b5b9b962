#!/usr/bin/env bash
# The training code's own checks (tools/train/check_train.py, ~40 s): loader, losses, the speed-warp
# and photometric augmentations, a few steps of both stages with resume and export, the --device
# flag's error. Needs PyTorch under /usr/bin/python3 (Debian python3-torch, FFVO_WITH_TORCH=1
# tools/install_deps.sh); without it the test is skipped (77) with one line saying so.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
if ! "$py" -c "import torch, numpy, PIL" 2> /dev/null; then
  echo "SKIPPED: $py has no torch / numpy / PIL (FFVO_WITH_TORCH=1 bash tools/install_deps.sh)"
  exit 77
fi
PYTHONDONTWRITEBYTECODE=1 "$py" "$src/tools/train/check_train.py"
