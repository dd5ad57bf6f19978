#!/bin/sh
# setup-mpi.sh -- the distributed build (umbra-mpi, docs/NOTES.md
# "Distributed rendering"): installs OpenMPI and IceT (Debian's
# libopenmpi-dev, openmpi-bin and paraview-dev, whose IceT the find module
# cmake/FindIceT.cmake locates) as root, or prints the apt-get line and
# stops; configures with -DUMBRA_MPI=ON into build-mpi (after
# scripts/setup.sh's packages), builds, and runs the MPI tests (ctest -L
# mpi; mpirun runs as root with OMPI_ALLOW_RUN_AS_ROOT).
#   BUILD_DIR=dir   build somewhere else (default build-mpi)
set -eu
cd "$(dirname "$0")/.."
missing=""
for p in libopenmpi-dev openmpi-bin paraview-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  if [ "$(id -u)" = 0 ]; then
    echo "setup-mpi: installing$missing" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends $missing >/dev/null
  else
    echo "setup-mpi: missing Debian packages; run as root:" >&2
    echo "  apt-get update && apt-get install -y$missing" >&2
    exit 1
  fi
fi
build="${BUILD_DIR:-build-mpi}"
BUILD_DIR="$build" CMAKE_ARGS="-DUMBRA_MPI=ON ${CMAKE_ARGS:-}" sh scripts/setup.sh
echo "setup-mpi: built $build/umbra-mpi; running the MPI tests" >&2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
ctest --test-dir "$build" -L mpi -j "$(nproc)" --output-on-failure
