#!/usr/bin/env bash
# Installs what is missing, builds, and runs the paper reproduction into results/paper.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
mkdir -p build
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DDCSERVO_BUILD_TESTS=OFF > build/reproduce.log 2>&1 || { cat build/reproduce.log; exit 1; }
cmake --build build -j"$(nproc)" --target dcservo_cli >> build/reproduce.log 2>&1 || { tail -50 build/reproduce.log; exit 1; }
./build/dcservo paper --out results/paper "$@"
