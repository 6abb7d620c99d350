#!/usr/bin/env bash
# Runs the libFuzzer programs (tests/fuzz) and keeps what they find.
#   tools/fuzz.sh [SECONDS] [TARGET...]     default: 120 s each, all of nrrd metaimage raw nifti dicom command_line render
# Installs clang and its fuzzer runtime (Debian: clang, libclang-rt-14-dev), builds the preset
# `fuzz` (clang, -fsanitize=fuzzer,address,undefined), fuzzes each target from a copy of its
# kept corpus, merges new coverage into tests/fuzz/corpus/<target> (libFuzzer -merge=1) and
# copies any crasher into tests/fuzz/crashers/<target>, where ctest replays it from then on.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-120}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(nrrd metaimage raw nifti dicom command_line render)
bash tools/setup.sh --fuzz
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
work=$(mktemp -d "${TMPDIR:-/tmp}/pcube-fuzz-run-XXXXXX")
trap 'rm -rf "$work"' EXIT
status=0
for t in "${targets[@]}"; do
  bin=build/fuzz/bin/pcube_fuzz_$t
  [ -x "$bin" ] || { echo "fuzz: unknown target $t" >&2; exit 2; }
  mkdir -p "$work/$t" "$work/artifacts-$t"
  cp tests/fuzz/corpus/"$t"/* "$work/$t/"
  echo "== $t: ${seconds} s"
  # stderr of the target is closed (-close_fd_mask=2): the command line prints a message per
  # refused input; libFuzzer's own report and sanitizer reports still come through.
  if ! "$bin" -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 -close_fd_mask=2 \
       -artifact_prefix="$work/artifacts-$t/" "$work/$t" > "$work/log-$t" 2>&1; then
    status=1
  fi
  tail -n 3 "$work/log-$t"
  "$bin" -merge=1 -close_fd_mask=2 tests/fuzz/corpus/"$t" "$work/$t" 2>&1 | grep -E "MERGE-OUTER: [0-9]+ new files" || true
  if compgen -G "$work/artifacts-$t/*" >/dev/null; then
    mkdir -p tests/fuzz/crashers/"$t"
    cp "$work/artifacts-$t"/* tests/fuzz/crashers/"$t"/
    echo "fuzz: $t found crashers, kept in tests/fuzz/crashers/$t (re-run cmake to replay them in ctest)"
    status=1
  fi
done
exit $status
