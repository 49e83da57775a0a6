#!/bin/sh
# Draw the pictures of a scenario and convert each SVG to PNG, to look at them as a
# reader would (docs/plots.md). Needs `rsvg-convert` (Debian/Ubuntu: librsvg2-bin).
#
#   scripts/plots-to-png.sh scenarios/cliff_walking.rlgrid out/
#
# RLSCRIPT names the binary to use (default: `cargo run --quiet --release --`).
set -eu
if [ $# -ne 2 ]; then
  echo "usage: $0 FILE.rlgrid DIR" >&2
  exit 2
fi
command -v rsvg-convert >/dev/null || { echo "error: rsvg-convert not found (apt-get install librsvg2-bin)" >&2; exit 2; }
${RLSCRIPT:-cargo run --quiet --release --} plot "$1" --out "$2"
for svg in "$2"/*.svg; do
  rsvg-convert --background-color=white "$svg" -o "${svg%.svg}.png"
  echo "${svg%.svg}.png"
done
