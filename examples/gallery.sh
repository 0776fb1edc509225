#!/bin/sh
# The gallery: renders every example and writes examples/README.md.
#
# Usage: examples/gallery.sh SDFC [SOURCE_DIR]     (the build runs it as the
# `gallery` target: cmake --build build --target gallery)
#
# Each example is rendered once with the arguments of its "// gallery:" line
# (default: --size 640x360), and once more for each further "// gallery:"
# line, named after its --view. The first comment paragraph of the example is
# its caption. Images go to docs/gallery/; the time of each render, from the
# renderer's own --verbose line, goes into the table.
set -eu
SDFC=$1
SRC=${2:-$(dirname "$0")/..}
OUT=$SRC/docs/gallery
README=$SRC/examples/README.md
mkdir -p "$OUT"
tmp=$(mktemp)
trap 'rm -f "$tmp" "$tmp.err"' EXIT
{
  echo "# Examples"
  echo
  echo "Every image below was rendered by \`examples/gallery.sh\` (the build's"
  echo "\`gallery\` target: \`cmake --build build --target gallery\`) with the"
  echo "arguments shown, on the GL backend the machine has (llvmpipe here). Do not edit"
  echo "this file by hand: edit an example's \`// gallery:\` line and rerun the target."
  echo
} > "$tmp"
for scene in "$SRC"/examples/*.sdf; do
  name=$(basename "$scene" .sdf)
  caption=$(sed -n '1,/^$/s|^// \{0,1\}||p' "$scene" | grep -v '^gallery:' | tr '\n' ' ' | sed 's/  */ /g; s/ $//')
  lines=$(grep '^// gallery:' "$scene" | sed 's|^// gallery: *||' || true)
  [ -n "$lines" ] || lines="--size 640x360"
  echo "## \`$name.sdf\`" >> "$tmp"
  echo >> "$tmp"
  echo "$caption" >> "$tmp"
  echo >> "$tmp"
  echo "$lines" | while IFS= read -r args; do
    view=$(echo "$args" | sed -n 's/.*--view \([a-z]*\).*/\1/p')
    png=$name${view:+_$view}.png
    # shellcheck disable=SC2086
    "$SDFC" render "$scene" -o "$OUT/$png" $args --verbose 2> "$tmp.err" || { cat "$tmp.err" >&2; exit 1; }
    ms=$(sed -n 's/.* in \([0-9.]*\) ms.*/\1/p' "$tmp.err" | tail -1)
    echo "![$name${view:+ ($view view)}](../docs/gallery/$png)" >> "$tmp"
    echo >> "$tmp"
    echo "\`sdfc render examples/$name.sdf $args\`${ms:+ — ${ms} ms}" >> "$tmp"
    echo >> "$tmp"
    echo "gallery: $png${ms:+ ($ms ms)}" >&2
  done
done
mv "$tmp" "$README"
trap - EXIT
rm -f "$tmp.err"
