#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (unit, physics, end to end over DDS).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cd "${BUILD_DIR:-build}"
ctest --output-on-failure -j2 --timeout 300
