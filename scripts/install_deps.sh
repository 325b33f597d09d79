#!/usr/bin/env bash
# Installs drl's Debian build and test dependencies when any is missing (idempotent: does
# nothing, and touches no network, when everything is already installed).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  clang libclang-rt-14-dev  # the sanitizer build of the test command (compiles ~1.7x faster)
  libeigen3-dev        # core
  libpcl-dev           # PCL adapters, PCD/PLY IO, PCL baselines in benchmarks
  liboctomap-dev       # OctoMap component
  catch2               # tests (Catch2 v2)
  libbenchmark-dev     # microbenchmarks
  libyaml-cpp-dev      # map yaml and parameter files (drl::io)
  libcli11-dev         # command-line options of the example programs and tools
  libpng-dev           # PNG images written by the tools (evaluation plots, depth images)
  python3-matplotlib   # scripts/plot_evaluation.py: evaluation plots from drl_evaluate's CSV
  python3-numpy        # (matplotlib's array input)
  python3-rosbag       # tools/rosbag_to_dataset (ROS 1 bag reader, no ROS install needed)
  python3-dev pybind11-dev  # the Python module drl (tools/python)
  python3-pytest       # its tests (tests/python)
  cpplint              # the std includes each header needs (tests/headers: drl_header_includes)
  # drl_node (ROS 1 from Debian, no ROS repository): roscpp, tf2 and the message headers, and
  # for its test graph roscore (python3-roslaunch) and the Python message classes.
  libroscpp-dev libtf2-ros-dev libtf2-msgs-dev libsensor-msgs-dev libnav-msgs-dev
  libgeometry-msgs-dev libdiagnostic-msgs-dev
  python3-roslaunch python3-geometry-msgs python3-tf2-msgs python3-sensor-msgs
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "drl: all Debian dependencies are installed"
  exit 0
fi

echo "drl: installing missing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "drl: need root (or sudo) to install ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
