#!/bin/sh
# The tour's images: renders docs/tour/NAME.sdf to docs/tour/NAME.png for the
# tour of the language (docs/tour.md), each at 320x180 on the GL backend.
#
# Usage: sh docs/tour/render.sh SDFC [NAME...]   (no NAME: every scene here)
set -eu
SDFC=$1
shift
DIR=$(dirname "$0")
if [ $# -eq 0 ]; then
  set --
  for f in "$DIR"/*.sdf; do set -- "$@" "$(basename "$f" .sdf)"; done
fi
for name in "$@"; do
  "$SDFC" render "$DIR/$name.sdf" --size 320x180 -o "$DIR/$name.png"
done
