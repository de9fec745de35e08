#!/usr/bin/env bash
# Installs the Debian packages dcservo needs that are missing, and nothing else.
#   scripts/install-deps.sh          build + paper reproduction (plots)
#   scripts/install-deps.sh --all    everything the full test suite uses
set -euo pipefail

packages=(build-essential cmake libeigen3-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
          libgtest-dev libbenchmark-dev pybind11-dev python3-dev python3-numpy python3-matplotlib python3-scipy
          libnlopt-cxx-dev libsodium-dev pkg-config)
if [[ "${1:-}" == "--all" ]]; then
  packages+=(python3-pytest universal-ctags octave octave-control clang libclang-rt-14-dev
             gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm chromium
             simavr libsimavr-dev arduino-core-avr gcc-avr avr-libc
             python3-pandas python3-distributed python3-nbconvert python3-ipykernel python3-setuptools python3-pip
             python3-wheel dpkg-dev pkg-config lintian doxygen python3-sphinx python3-numba)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo=""
[[ $(id -u) -eq 0 ]] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
