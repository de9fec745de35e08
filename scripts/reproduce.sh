#!/usr/bin/env bash
# Installs what is missing, builds, and runs the paper reproduction into results/paper.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DDCSERVO_BUILD_TESTS=OFF > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j"$(nproc)" --target dcservo_cli >> build.log 2>&1 || { tail -50 build.log; exit 1; }
./build/dcservo paper --out results/paper "$@"
