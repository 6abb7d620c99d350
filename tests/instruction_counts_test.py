#!/usr/bin/env python3
"""ctest case for bench/instruction_counts.py's reading of callgrind_annotate (no Valgrind
needed): the per-function rows of a canned report with one and with four events, functions
summed over their files and recursion levels, call lines and totals left out, names without
their arguments."""
import importlib.util
import os
import sys

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bench", "instruction_counts.py")
spec = importlib.util.spec_from_file_location("instruction_counts", SCRIPT)
counts = importlib.util.module_from_spec(spec)
spec.loader.exec_module(counts)

ONE = """--------------------------------------------------------------------------------
Ir
--------------------------------------------------------------------------------
13,562,509,544 (100.0%)  PROGRAM TOTALS

--------------------------------------------------------------------------------
Ir                      file:function
--------------------------------------------------------------------------------
5,355,652,996 (39.49%)  /w/core/src/brick_net_ranges.cc:void pcube::BrickNetRangesRef<float>(pcube::Filter, int, float const*) [/tmp/drv]
   85,304,946 ( 0.63%)  /w/core/src/pair_batching.cc:pcube::PairBatcher<float>::QueueExact(double, double, int) const [/tmp/drv]
   82,741,680 ( 0.61%)  /w/core/src/pair_segment.h:pcube::PairBatcher<float>::QueueExact(double, double, int) const [/tmp/drv]
  233,460,642 ( 1.72%)  /w/core/src/kernel_scalar.cc:pcube::(anonymous namespace)::ScalarKernel<float>::CubeCoefficientsInLanes(pcube::Filter) const [/tmp/drv]
  174,752,154 ( 1.66%)  => /w/core/src/pair_batching.cc:pcube::PairBatcher<float>::QueueExact(double, double, int) const (1x)
   20,759,145 ( 0.15%)  ./string/../sysdeps/x86_64/multiarch/memmove-vec-unaligned-erms.S:__memcpy_avx_unaligned_erms [/usr/lib/libc.so.6]
"""

FOUR = """Ir                 D1mr            DLmr      Bcm               file:function
1,000 (10.0%)      20 ( 1.0%)      .         7 ( 0.5%)         /w/core/src/frame_walk.cc:pcube::FrameWalk<float, false>::Visit(int, long) const [/tmp/drv]
  500 ( 5.0%)       .              3 ( 9.0%) .                 /w/core/src/frame_walk.cc:pcube::FrameWalk<float, false>::Visit(int, long) const'2 [/tmp/drv]
"""


def main():
    failures = []

    def check(cond, what):
        if not cond:
            failures.append(what)

    one = counts.parse_annotate(ONE, ["Ir"])
    check(one.get("void pcube::BrickNetRangesRef<float>") == [5355652996], f"BrickNetRangesRef: {one}")
    check(one.get("pcube::PairBatcher<float>::QueueExact const") == [85304946 + 82741680], f"QueueExact summed over files: {one}")
    check(one.get("pcube::{anonymous}::ScalarKernel<float>::CubeCoefficientsInLanes const") == [233460642], f"anonymous: {one}")
    check(one.get("__memcpy_avx_unaligned_erms") == [20759145], f"libc function: {one}")
    check(len(one) == 4, f"call lines and totals left out: {sorted(one)}")
    four = counts.parse_annotate(FOUR, ["Ir", "D1mr", "DLmr", "Bcm"])
    check(four.get("pcube::FrameWalk<float, false>::Visit const") == [1500, 20, 3, 7], f"four events, '.' as 0, recursion levels summed: {four}")
    check(counts.parse_annotate(FOUR, ["Ir"]) == {}, "rows with another number of events are not read as one")
    if failures:
        print("\n".join(failures))
        sys.exit(1)
    print("instruction_counts: parser ok")


if __name__ == "__main__":
    main()
