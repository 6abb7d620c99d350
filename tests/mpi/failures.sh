#!/usr/bin/env bash
# ctest: pcube_mpi's refusals. Every case: exit 2 from every rank (mpirun passes it on), one
# message naming the file or option (the failing rank's, printed once), no output written and
# an existing output left as it was, and no hang (each run under a timeout).
#   failures.sh PCUBE_MPI WORK_DIR
set -uo pipefail
pcube_mpi=$1 work=$2
# Containers often forbid the cross-process reads (CMA) OpenMPI's shared-memory transport uses
# for large messages; copying through shared memory instead works everywhere.
export OMPI_MCA_btl_vader_single_copy_mechanism=${OMPI_MCA_btl_vader_single_copy_mechanism:-none}
mpirun=(mpirun --oversubscribe -np 3)
[ "$(id -u)" -eq 0 ] && mpirun+=(--allow-run-as-root)
rm -rf "$work" && mkdir -p "$work"
cd "$work"
# A float32 NRRD, 16x16x32, with one NaN at z = 30: only the rank whose brick holds that layer
# reads it (the bricks split z first, the longest axis).
/usr/bin/env python3 - <<'PY'
import struct
n = 16 * 16 * 32
values = [float((i % 16) + (i // 256) % 16) for i in range(n)]
values[16 * 16 * 30 + 5] = float("nan")
head = b"NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 32\nendian: little\nencoding: raw\n\n"
open("nan.nrrd", "wb").write(head + struct.pack("<%df" % n, *values))
# The same header with too few samples.
open("short.nrrd", "wb").write(head + struct.pack("<%df" % (n // 2), *values[: n // 2]))
PY
printf 'keep' >kept.png
status=0
expect() {  # expect NAME "message part" command...
  local name=$1 part=$2
  shift 2
  timeout 60 "${mpirun[@]}" "$@" >out.log 2>err.log
  local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL $name: exit $rc, not 2"; cat err.log; status=1; return; fi
  if ! grep -q -- "$part" err.log; then echo "FAIL $name: no '$part' in:"; cat err.log; status=1; return; fi
  local lines
  lines=$(grep -c "^pcube_mpi" err.log)
  if [ "$lines" -ne 1 ]; then echo "FAIL $name: $lines messages, not one:"; cat err.log; status=1; return; fi
  if [ "$(cat kept.png)" != keep ] || [ -e new.png ] || [ -e new.nrrd ]; then echo "FAIL $name: an output was written"; status=1; return; fi
  echo "ok    $name: $(head -c 300 err.log)"
}
expect nan-in-one-brick "rank 2: nan.nrrd: NaN sample at voxel (5, 0, 30)" "$pcube_mpi" render nan.nrrd --iso 4 --out kept.png
expect truncated "short.nrrd: truncated data" "$pcube_mpi" render short.nrrd --iso 4 --out new.png --aov new.nrrd
expect missing-file "absent.nrrd: file not found" "$pcube_mpi" render absent.nrrd --iso 4 --out new.png
expect prefilter "--prefilter: not under MPI" "$pcube_mpi" render ml:20 --prefilter --out new.png
expect no-iso "--iso: pcube_mpi needs the isovalue of a file" "$pcube_mpi" render nan.nrrd --out new.png
expect bad-option "--size" "$pcube_mpi" render ml:20 --size 0 --out new.png
expect unknown-option "--frobnicate" "$pcube_mpi" render ml:20 --frobnicate --out new.png
expect too-many-ranks "cannot be cut into 3 bricks" "$pcube_mpi" render ml:2 --filter trilinear --out new.png
exit $status
