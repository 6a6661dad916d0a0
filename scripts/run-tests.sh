#!/usr/bin/env bash
# Installs, builds and runs the whole test suite with CTest, in the checking build: clang with
# AddressSanitizer and UndefinedBehaviorSanitizer on every target, and the libFuzzer targets
# with their short runs over the committed corpora (docs/reliability.md). It builds into
# build-check/, beside the Release build of scripts/build.sh in build/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
cd "$root"
cmake -S . -B build-check -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DDECOTUNE_SANITIZE=ON -DDECOTUNE_FUZZ=ON -DDECOTUNE_BUILD_BENCH=OFF \
  -DDECOTUNE_WERROR=ON >/dev/null
cmake --build build-check -j"${JOBS:-2}"
cd build-check
ctest --output-on-failure -j"${JOBS:-2}"
