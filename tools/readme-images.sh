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
