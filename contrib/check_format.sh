#!/bin/sh
# Checks (or, with -i, applies) the formatting of .clang-format (deal.II's
# style) on every C++ file of the repository, with clang-format 14.
# Exits 1 and names the files that differ.
cd "$(dirname "$0")/.."
# other versions format differently: version 14 (Debian 12's) only
format=$(command -v clang-format-14) ||
  { echo "check_format: clang-format-14 is not installed"; exit 1; }
files=$(git ls-files '*.cc' '*.h')
[ -n "$files" ] || { echo "check_format: no C++ files (not a git checkout?)"; exit 1; }
if [ "$1" = "-i" ]; then
  $format -i --style=file $files
  exit 0
fi
bad=0
for f in $files; do
  $format --style=file "$f" | cmp -s - "$f" || { echo "not formatted: $f"; bad=1; }
done
[ $bad -eq 0 ] && echo "check_format: every C++ file is formatted"
exit $bad
