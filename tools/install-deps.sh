#!/usr/bin/env bash
# Install the Debian 12 packages naowalk needs, and only those that are missing.
#   tools/install-deps.sh            build + run (compiler, CMake, Eigen, Boost, MuJoCo, gnuplot, ffmpeg, Mesa EGL)
#   tools/install-deps.sh --dev      also the sanitizer/fuzzing toolchain (clang and its runtime) and python3
# Uses sudo when not run as root. Safe to run repeatedly: it does nothing when all is installed.
set -euo pipefail

packages=(
  g++ make cmake pkg-config          # toolchain (CMake >= 3.25: Debian 12 ships 3.25.1)
  libeigen3-dev                      # the library's only dependency
  libboost-dev                       # Boost.Asio and Boost.PropertyTree (header-only) for the module
  libboost-program-options-dev       # command-line parsing of naowalk-module and naowalk-sim
  libmujoco-dev                      # the simulated Nao (physics only; no GL needed)
  gnuplot-nox                        # figures
  ffmpeg                             # naowalk-sim --video/--frames: encodes the rendered frames (issue 16)
  libegl-dev libgl-dev               # EGL headers for the headless renderer; libEGL.so/libGL.so that libmujoco opens
  libegl-mesa0 libgl1-mesa-dri       # Mesa's EGL (surfaceless platform) and llvmpipe: rendering without a display
)
if [[ "${1:-}" == "--dev" ]]; then
  packages+=(clang libclang-rt-14-dev)
  packages+=(python3-minimal)        # test: the independent PT2 fit of the joint identification (issue 12)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
