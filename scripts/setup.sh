#!/usr/bin/env bash
# Installs every Debian package decotune needs to build, test and benchmark.
# Idempotent: when everything is present it only asks dpkg and returns within a second.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libeigen3-dev libnlopt-cxx-dev
  qt6-base-dev libqcustomplot-dev xvfb xauth
  clang libclang-rt-14-dev llvm  # the checking build: sanitizers, libFuzzer, llvm-symbolizer
  parallel  # GNU parallel: the sharded batch test (docs/cluster.md)
  gcc-avr avr-libc simavr  # the firmware on a simulated ATmega2560 (docs/firmware.md)
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm  # the firmware on a Cortex-M4F under QEMU (docs/firmware.md 6)
  arduino-core-avr  # the Arduino AVR core: the example sketch built for the Mega 2560 (docs/firmware.md 5)
  locales  # localedef and the de_DE sources: the export tests under a comma locale
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
