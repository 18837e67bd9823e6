#!/usr/bin/env bash
# Installs the Debian packages balins needs to build, test and benchmark.
# The engine needs only the first line; the rest serve tests and tools (the
# aarch64 cross compiler and qemu serve tests/embedded_checks.sh).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
packages=(
  build-essential cmake ninja-build libeigen3-dev libsuitesparse-dev libnanoflann-dev libyaml-cpp-dev
  catch2 libbz2-dev liblz4-dev
  python3-rosbag python3-sensor-msgs python3-genpy python3-roslz4
  g++-aarch64-linux-gnu qemu-user-static
)
if [ "${BALINS_WITH_CERES:-0}" = "1" ]; then packages+=(libceres-dev); fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${packages[@]}" >/dev/null
echo "install_deps: installed ${packages[*]}"
