#!/usr/bin/env bash
# ctest: pcube_mpi's image and AOV for -np 1, 2, 3, 4 and 8 (oversubscribed) against pcube
# render's, byte for byte, for each view given.
#   same_image.sh PCUBE PCUBE_MPI WORK_DIR INPUT "VIEW OPTIONS" ["VIEW OPTIONS" ...] -- [OPTIONS FOR ALL]
# Exit 77 (ctest: skipped) when INPUT is a file that is not there (../shared/data is optional).
set -euo pipefail
pcube=$1 pcube_mpi=$2 work=$3 input=$4
shift 4
views=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do views+=("$1"); shift; done
[ $# -gt 0 ] && shift
common=("$@")
# raw:FILE — FILE (a gzip NRRD) copied as a raw NRRD first, so that the ranks read their bricks
# from it by offset.
raw=""
if [[ "$input" == raw:* ]]; then raw=${input#raw:} input=$raw; fi
if [[ "$input" == */* ]] && [ ! -e "$input" ]; then
  echo "dataset missing: $input (skipped)"
  exit 77
fi
# Containers often forbid the cross-process reads (CMA) OpenMPI's shared-memory transport uses
# for large messages; copying through shared memory instead works everywhere.
export OMPI_MCA_btl_vader_single_copy_mechanism=${OMPI_MCA_btl_vader_single_copy_mechanism:-none}
mpirun=(mpirun --oversubscribe)
[ "$(id -u)" -eq 0 ] && mpirun+=(--allow-run-as-root)  # CI runs as root; OpenMPI refuses it otherwise
rm -rf "$work" && mkdir -p "$work"
if [ -n "$raw" ]; then
  /usr/bin/env python3 - "$raw" "$work/raw.nrrd" <<'PY'
import gzip, sys
data = open(sys.argv[1], "rb").read()
head, body = data.split(b"\n\n", 1)
lines = [l for l in head.split(b"\n") if not l.startswith(b"encoding:")]
assert b"encoding: gzip" in head, "expected a gzip NRRD"
open(sys.argv[2], "wb").write(b"\n".join(lines) + b"\nencoding: raw\n\n" + gzip.decompress(body))
PY
  input="$work/raw.nrrd"
fi
status=0
for view in "${views[@]}"; do
  read -r -a v <<<"$view"
  "$pcube" render "$input" "${v[@]}" "${common[@]}" --threads 1 --out "$work/one.png" --aov "$work/one.nrrd" >/dev/null
  for np in 1 2 3 4 8; do
    rm -f "$work/mpi.png" "$work/mpi.nrrd"
    if ! timeout 120 "${mpirun[@]}" -np "$np" "$pcube_mpi" render "$input" "${v[@]}" "${common[@]}" --threads 1 \
        --out "$work/mpi.png" --aov "$work/mpi.nrrd" >"$work/mpi.log" 2>&1; then
      echo "FAIL -np $np $view: pcube_mpi failed"; cat "$work/mpi.log"; status=1; continue
    fi
    if cmp -s "$work/one.png" "$work/mpi.png" && cmp -s "$work/one.nrrd" "$work/mpi.nrrd"; then
      echo "same  -np $np $view"
    else
      echo "FAIL -np $np $view: the image or the AOV differs from pcube render's"; status=1
    fi
  done
done
exit $status
