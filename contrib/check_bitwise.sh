#!/bin/sh
# Proves that a change moved no bit: builds a base commit and a candidate,
# runs every scene test of tests/scenes (and the default shipped scene) on 1,
# 2 and 3 MPI ranks with each, and compares what the runs wrote byte for
# byte: every *_series.csv and load_*.csv, and summary.json key by key (the
# state checksums among them), leaving out timing keys and keys that only
# the candidate writes.
#
#   contrib/check_bitwise.sh <base commit> [candidate commit, default HEAD]
#
# Environment: WORK (default /tmp/ifed-bitwise) holds the two builds and the
# runs (a build and the base's runs are reused while their commit is the
# same); RANKS (default "1 2 3"); SCENES, a grep -E pattern on the scene
# names (default: all); JOBS (default 2) for the builds. On a 2-core machine
# the 3-rank runs are oversubscribed and slow: RANKS="1 2" for every scene,
# then RANKS=3 with SCENES naming those where the routing between ranks
# matters, keeps a check under an hour.
# Prints one line per scene and rank count, and exits 1 if any differs.
set -e
base=${1:?usage: check_bitwise.sh <base commit> [candidate commit]}
candidate=${2:-HEAD}
source_dir=$(cd "$(dirname "$0")/.." && pwd)
work=${WORK:-/tmp/ifed-bitwise}
ranks=${RANKS:-1 2 3}
pattern=${SCENES:-.}
jobs=${JOBS:-2}
mkdir -p "$work"

build() { # build <commit> <name>: a Release build of ifed from a clean export
  tree="$work/$2"
  sha=$(git -C "$source_dir" rev-parse "$1")
  if [ -x "$tree/build/ifed" ] && [ "$(cat "$tree/commit" 2>/dev/null)" = "$sha" ]; then
    return # built before from the same commit
  fi
  rm -rf "$tree" "$work/runs/$2"
  mkdir -p "$tree"
  git -C "$source_dir" archive "$1" | tar -x -C "$tree"
  cmake -S "$tree" -B "$tree/build" -DCMAKE_BUILD_TYPE=Release > "$tree/cmake.log" 2>&1
  cmake --build "$tree/build" -j"$jobs" --target ifed > "$tree/build.log" 2>&1 ||
    { echo "check_bitwise: the build of $1 failed, see $tree/build.log"; exit 1; }
  echo "$sha" > "$tree/commit"
}

run() { # run <name> <scene file> <ranks> <run dir>
  tree="$work/$1"
  mkdir -p "$4"
  sed "s#@SOURCE_DIR@#$tree/tests/scenes#g" "$2" > "$4/scene.prm"
  if [ "$3" -gt 1 ]; then
    launcher="mpirun --allow-run-as-root --oversubscribe -np $3"
  else
    launcher=""
  fi
  (cd "$4" && $launcher "$tree/build/ifed" scene.prm > run.log 2>&1) || true
  touch "$4/.finished"
}

build "$base" base
build "$candidate" candidate

scenes=$(cd "$source_dir" && git show "$candidate:tests/scenes" | grep '\.prm\.in$' | sed 's/\.prm\.in$//' |
  grep -E "$pattern" || true)
status=0
for scene in $scenes shipped_land_beam; do
  for n in $ranks; do
    rm -rf "$work/runs/candidate/$scene.$n"
    for name in base candidate; do
      # the base's runs are kept for the next candidate of the same base
      [ -f "$work/runs/$name/$scene.$n/.finished" ] && continue
      if [ "$scene" = shipped_land_beam ]; then
        file="$work/$name/parameters/land_beam.prm"
      else
        file="$work/$name/tests/scenes/$scene.prm.in"
      fi
      [ -f "$file" ] || continue
      if [ "$n" -eq 1 ]; then # the two 1-rank runs side by side
        run "$name" "$file" "$n" "$work/runs/$name/$scene.$n" &
      else
        run "$name" "$file" "$n" "$work/runs/$name/$scene.$n"
      fi
    done
    wait
    if [ ! -d "$work/runs/base/$scene.$n" ]; then
      echo "new     $scene on $n rank(s): not in $base"
      continue
    fi
    python3 "$source_dir/contrib/compare_runs.py" "$work/runs/base/$scene.$n" \
      "$work/runs/candidate/$scene.$n" "$scene on $n rank(s)" "$work/base" "$work/candidate" || status=1
  done
done
[ $status -eq 0 ] && echo "check_bitwise: every run of $candidate equals $base bit for bit"
exit $status
