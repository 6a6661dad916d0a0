#!/usr/bin/env bash
# Configures (Release by default) and builds decotune into build/ with two jobs.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
cmake -S . -B build -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" \
  -DDECOTUNE_WERROR="${DECOTUNE_WERROR:-OFF}" >/dev/null
cmake --build build -j"${JOBS:-2}"
