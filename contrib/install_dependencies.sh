#!/bin/sh
# Installs everything ifed-heart needs from Debian 12's repository (as root).
# cmake and numdiff are only "recommended" by libdeal.ii-dev, so they are
# named here; gmsh meshes the .geo geometries; matplotlib (with numpy) redraws
# the plots of doc/ (contrib/benchmarks/plot_*.py, contrib/plot_circulation.py);
# clang-format 14 checks the formatting (.clang-format).
set -e
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends \
  libdeal.ii-dev cmake numdiff g++ make ccache gmsh openmpi-bin perl \
  python3 python3-matplotlib python3-numpy clang-format-14
