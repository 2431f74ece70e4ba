#!/usr/bin/env bash
# Installs the Debian 12 packages this project builds against.
# As root it runs apt-get; as a normal user it prints the command to run.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev
  libglpk-dev
  libqhull-dev
  libyaml-cpp-dev
  libompl-dev
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libboost-program-options-dev
  libfcl-dev libccd-dev
  libnlopt-dev libnlopt-cxx-dev
  libassimp-dev
  liburdfdom-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  gnuplot-nox
)

if [ "$(id -u)" -ne 0 ]; then
  echo "Run as root (or with sudo):"
  echo "  apt-get update && apt-get install -y --no-install-recommends ${PACKAGES[*]}"
  exit 0
fi

export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}"
