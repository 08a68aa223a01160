#!/bin/sh
# Installs everything ifed-heart needs from Debian 12's repository (as root).
# cmake and numdiff are only "recommended" by libdeal.ii-dev, so they are
# named here; gmsh meshes the .geo geometries.
set -e
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends \
  libdeal.ii-dev cmake numdiff g++ make ccache gmsh openmpi-bin perl \
  python3
