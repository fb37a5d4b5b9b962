#!/usr/bin/env bash
# The README's main-job command: install dependencies, build, and run the most complete
# pipeline that exists on the embedded default. It grows with the product; it never prints
# made-up results.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
bash tools/build.sh
out="${FFVO_DEMO_OUT:-out/demo}"
mkdir -p "$out"
./build/tools/ffvo --help
echo "run_demo: the model, synthetic data and renderer are not landed yet; nothing more to run."
