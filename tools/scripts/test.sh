#!/usr/bin/env bash
# Sets up, builds with warnings as errors and runs every test (ctest), including the
# glTF-Validator checks and the fuzz corpus replays.
set -euo pipefail
cd "$(dirname "$0")/../.."
tools/scripts/setup.sh
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci -j2
