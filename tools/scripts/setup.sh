#!/usr/bin/env bash
# Installs everything keyrig needs on a fresh Debian 12 machine (as root, or with sudo), then
# the JS test tools from the committed lock file. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/../.."

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

PACKAGES=(
  build-essential cmake ninja-build g++ clang libclang-rt-14-dev
  libeigen3-dev libtinygltf-dev nlohmann-json3-dev libsimdjson-dev libstb-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libosmesa6-dev pkg-config
)
# Node.js may come from the base image rather than from Debian: only ask apt when it is absent.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ ! -d node_modules/gltf-validator ]; then
  echo "setup: installing JS test tools (npm ci)"
  npm ci --no-audit --no-fund --loglevel=error
fi
