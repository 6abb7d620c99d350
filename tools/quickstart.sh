#!/usr/bin/env bash
# The README's two commands.
#   tools/quickstart.sh render   install packages, build the release preset, render the default scene
#   tools/quickstart.sh test     install packages, build the test preset, run the whole test suite
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-render}
bash tools/setup.sh
case "$mode" in
  render)
    cmake --preset release >/dev/null
    cmake --build --preset release
    ./build/release/bin/pcube render ml --out build/release/ml.png
    ;;
  test)
    cmake --preset test >/dev/null
    cmake --build --preset test
    ctest --preset test
    ;;
  *)
    echo "usage: tools/quickstart.sh render|test" >&2
    exit 2
    ;;
esac
