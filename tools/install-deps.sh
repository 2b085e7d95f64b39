#!/usr/bin/env bash
# Debian bookworm packages samrvis builds and tests with: cmake and g++, VTK 9.1 for C++ and
# Python (libvtk9-dev, python3-vtk9), pytest, and xvfb with Mesa for offscreen rendering.
# libvulkan1 + mesa-vulkan-drivers give the lavapipe Vulkan adapter the GPU raycaster tests
# (cargo feature `gpu`) use on machines without a GPU; valgrind runs the C++ tests' memory
# checks.
# paraview + paraview-dev (5.11, its own VTK as libvtk*-pv5.11.so) build and test the ParaView
# plugin (SAMRVIS_PARAVIEW_PLUGIN). --no-install-recommends matters: the recommended
# python3-paraview conflicts with python3-vtk9 and would remove it (and libvtk9-dev).
# openmpi-bin (mpirun) and python3-mpi4py run the MPI tests (tests/mpi); Debian's VTK is
# built with OpenMPI.
# The fuzzing smoke (tools/fuzz.sh) needs nothing more: libfuzzer-sys (fetched by cargo)
# compiles libFuzzer with g++.
# Installs only what is missing, so repeated runs are quick.
set -euo pipefail
pkgs=(cmake g++ libvtk9-dev python3-vtk9 python3-pytest xvfb xauth libgl1-mesa-dri
      libvulkan1 mesa-vulkan-drivers valgrind paraview paraview-dev openmpi-bin python3-mpi4py)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
command -v cargo >/dev/null || { echo "samrvis needs a Rust toolchain (cargo) on PATH" >&2; exit 1; }
