#!/usr/bin/env bash
# Installs, builds and runs the whole test suite with CTest.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
DECOTUNE_WERROR=ON "$root/scripts/build.sh"
cd "$root/build"
ctest --output-on-failure -j"${JOBS:-2}"
