#!/usr/bin/env bash
# Sets up, builds (Release) and runs `keyrig demo`: a built-in character posed from a built-in
# MediaPipe-33 clip, written as a GLB. Extra arguments go to `keyrig demo`.
set -euo pipefail
cd "$(dirname "$0")/../.."
tools/scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target keyrig
./build/release/tools/cli/keyrig demo "$@"
