#!/usr/bin/env bash
# The quick start's main job: install, build, and tune the built-in default preset on the
# built-in default scenario; the tuned preset and its report go to build/tuned-paper/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
exec "$root/build/bin/decotune" tune --preset paper --scenario gps-large-error \
  --out "$root/build/tuned-paper"
