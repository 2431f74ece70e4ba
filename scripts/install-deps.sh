#!/usr/bin/env bash
# Installs the Debian 12 packages this project builds against.
# As root it runs apt-get; as a normal user it checks the packages and, if some are missing,
# prints the apt-get command to run and exits 1.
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
  libmujoco-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  gnuplot-nox
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  slurm-wlm munge
)

if [ "$(id -u)" -ne 0 ]; then
  missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    exit 0
  fi
  echo "Missing packages. Run as root (or with sudo):" >&2
  echo "  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}"
