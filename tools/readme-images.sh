#!/usr/bin/env bash
# Renders the pictures shown in README.md into tools/images/ (needs the release build and
# ../shared/data for the CT head).
set -euo pipefail
cd "$(dirname "$0")/.."
pcube=build/release/bin/pcube
data=${PCUBE_DATA:-../shared/data}
out=tools/images
view=(--size 384 --elevation 35 --azimuth 20 --zoom 1.3)
$pcube render ml "${view[@]}" --filter quadratic --out $out/ml-quadratic.png
$pcube render ml "${view[@]}" --filter trilinear --out $out/ml-trilinear.png
$pcube render ml "${view[@]}" --prefilter --out $out/ml-prefiltered.png
$pcube render "$data/unc-cthead-paperlike/unc-cthead-paperlike.nrrd" --iso 40 --dir 0,1,0 --up 0,0,-1 \
  --azimuth -25 --size 384 --zoom 1.4 --out $out/cthead-face.png
$pcube render "$data/unc-cthead/unc-cthead.nrrd" --iso 1150 --dir 0,1,0 --up 0,0,-1 \
  --azimuth 30 --size 384 --zoom 1.4 --out $out/cthead-skull.png
head="$data/unc-cthead-paperlike/unc-cthead-paperlike.nrrd"
$pcube render "$head" --iso 40 --dir 0,1,0 --up 0,0,-1 --azimuth -25 --size 384 --camera perspective --fov 45 --zoom 1.5 \
  --out $out/cthead-perspective.png
$pcube render "$head" --iso 90 --up 0,0,-1 --camera perspective --eye 128,175,65 --dir 0,-1,0.3 --fov 75 --size 384 \
  --out $out/cthead-inside.png
$pcube render "$head" --iso 90 --dir -1,0.7,0.25 --up 0,0,-1 --clip-plane -1,0,0,128 --size 384 --zoom 1.4 \
  --out $out/cthead-clipped.png
# The viewer's page, as its browser test leaves it after a drag (tools/view/tests).
PCUBE_BIN=$pcube PCUBE_VIEW_VOLUME="$head" PCUBE_VIEW_ARGS="--iso 40 --dir 0,1,0 --up 0,0,-1 --size 512" \
  PCUBE_VIEW_SCREENSHOT=$PWD/$out/view.png /usr/bin/python3 -m pytest -q -p no:cacheprovider tools/view/tests
