#!/usr/bin/env bash
# The quick start's main job: install, build, and run the built-in default preset on the
# built-in default scenario.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
exec "$root/build/bin/decotune" simulate --preset paper --scenario gps-large-error
