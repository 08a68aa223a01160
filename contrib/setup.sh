#!/bin/sh
# One command on a fresh Debian 12 machine (as root): install the
# dependencies, build ifed-heart (Release) in build/, and run the default
# scene (Land et al. 2015 problem 1, the beam) into build/output-land-beam/.
set -e
cd "$(dirname "$0")/.."
sh contrib/install_dependencies.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
cd build && ./ifed ../parameters/land_beam.prm
