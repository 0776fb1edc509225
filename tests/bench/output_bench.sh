#!/bin/sh
# Outputs and signals, timed (BENCHMARKS.md quotes it):
#  - how long `sdfc render` takes to refuse an output it cannot write, at
#    4096x4096 (found before any GL work, or only after the whole render);
#  - how long after SIGINT, SIGTERM or SIGHUP, sent 2 s into a 4096x4096
#    render, sdfc exits, with which status, whether the old PNG is intact and
#    whether a temporary file is left.
# Usage: tests/bench/output_bench.sh [path/to/sdfc]
sdfc=${1:-build/sdfc}
scene=$(dirname "$0")/../../examples/columns_detail.sdf
dir=$(mktemp -d)
now() { date +%s.%N; }
: > "$dir/file"
t0=$(now); "$sdfc" render "$scene" -o "$dir/file/out.png" --size 4096x4096 2>/dev/null; rc=$?
echo "unwritable output (a path under a file): exit $rc after $(awk "BEGIN { print $(now) - $t0 }") s"
"$sdfc" render "$scene" -o "$dir/old.png" --size 64x64 || exit 1
cp "$dir/old.png" "$dir/keep.png"
for sig in INT TERM HUP; do
  "$sdfc" render "$scene" -o "$dir/old.png" --size 4096x4096 2>/dev/null &
  pid=$!
  sleep 2
  t0=$(now); kill -s "$sig" "$pid"; wait "$pid"; rc=$?; t1=$(now)
  cmp -s "$dir/old.png" "$dir/keep.png" && kept=kept || kept=CHANGED
  left=$(find "$dir" -name '.*.sdfc-*.tmp' | wc -l)
  echo "SIG$sig 2 s in: exit $rc after $(awk "BEGIN { print $t1 - $t0 }") s, old PNG $kept, $left temporary files left"
done
rm -rf "$dir"
