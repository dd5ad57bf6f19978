#!/bin/sh
# setup.sh -- everything a fresh Debian 12 machine needs to build umbra:
# installs the missing Debian packages (as root; otherwise prints the exact
# apt-get line and stops), then configures and builds into build/.
#   BUILD_DIR=dir   build somewhere else (default build)
#   CMAKE_ARGS=...  extra arguments for cmake's configure step
set -eu
cd "$(dirname "$0")/.."

packages="build-essential cmake pkg-config python3 zlib1g-dev libbz2-dev libpng-dev libcjson-dev
  libteem-dev libnifti2-dev libexpat1-dev libgdcm-dev libtiff-dev libdeflate-dev libsdl2-dev xvfb xdotool imagemagick
  valgrind python3-dev python3-numpy python3-pytest"

missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  if [ "$(id -u)" = 0 ]; then
    echo "setup: installing$missing" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends $missing >/dev/null
  else
    echo "setup: missing Debian packages; run as root:" >&2
    echo "  apt-get update && apt-get install -y$missing" >&2
    exit 1
  fi
fi

build="${BUILD_DIR:-build}"
# The Python package is built for Debian's python3, whose numpy and pytest
# the packages above are (another python3 first on PATH has neither).
python=""
[ -x /usr/bin/python3 ] && python="-DPython3_EXECUTABLE=/usr/bin/python3"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release $python ${CMAKE_ARGS:-} >/dev/null
cmake --build "$build" -j "$(nproc)" >/dev/null
echo "setup: built $build/umbra" >&2
