#!/usr/bin/env python3
"""Instructions per steady frame, function by function, counted by Valgrind's callgrind.

usage: bench/instruction_counts.py [--program PATH] [--frames K] [--cache] [--top N]
                                   INPUT ISO SIZE [DIR [UP]]

Frame times on a shared machine move with its load; instruction counts do not.
The program (build/release/bin/pcube_frame_instructions: core alone, the scalar reference
kernels, one thread) renders 1 frame, then 1 + K frames, each under callgrind; the difference
over K is what one steady frame costs (the octree, the first frame's verdicts and the reading
are in both runs). Each function's own instructions (not its callees'), the largest first; with
--cache also callgrind's simulated first-level and last-level data-cache misses and mispredicted
conditional branches (a model, not this CPU's counters). The kernels are the scalar reference's,
not Highway's: Highway's library does not start under this Valgrind (its timer uses RDTSCP).

Needs `valgrind` (Debian package valgrind) and a release build with the bench programs.
Example, the head face at 512²:
  bench/instruction_counts.py ../shared/data/unc-cthead-paperlike/unc-cthead-paperlike.nrrd \\
      40 512 0,1,0 0,0,-1
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_PROGRAM = os.path.join(HERE, "..", "build", "release", "bin", "pcube_frame_instructions")
EVENTS_PLAIN = ["Ir"]
EVENTS_CACHE = ["Ir", "D1mr", "DLmr", "Bcm"]
ROW = re.compile(r"^\s*((?:[0-9][0-9,]*|\.)\s+(?:\([ 0-9.]+%\)\s+)?)+(\S.*)$")
COUNT = re.compile(r"([0-9][0-9,]*|\.)(?:\s+\([ 0-9.]+%\))?")


def fail(message):
    print(f"instruction_counts.py: {message}", file=sys.stderr)
    sys.exit(2)


def function_name(location):
    """'file:function(args) [binary]' → 'function', arguments and binary dropped."""
    name = location.split(" [")[0].replace("(anonymous namespace)", "{anonymous}")
    if ":" in name and not name.startswith("pcube::"):
        name = name.split(":", 1)[1]
    depth, out = 0, []
    for ch in name:  # drop every parenthesised argument list, keep the rest
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth = max(0, depth - 1)
        elif depth == 0:
            out.append(ch)
    return re.sub(r"'[0-9]+$", "", "".join(out).strip()) or name  # callgrind's recursion depth: Visit'2


def parse_annotate(text, events):
    """callgrind_annotate's per-function rows (exclusive costs) → {function: [counts]}."""
    totals = {}
    for line in text.splitlines():
        if "PROGRAM TOTALS" in line or "=>" in line:
            continue
        m = ROW.match(line)
        if not m:
            continue
        numbers = [n for n in COUNT.findall(line[: m.start(2)])]
        if len(numbers) != len(events):
            continue
        counts = [0 if n == "." else int(n.replace(",", "")) for n in numbers]
        name = function_name(m.group(2))
        row = totals.setdefault(name, [0] * len(events))
        for i, c in enumerate(counts):
            row[i] += c
    return totals


def profile(program, args, frames, events, folder):
    out = os.path.join(folder, f"callgrind.{frames}")
    command = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"]
    if len(events) > 1:
        command += ["--cache-sim=yes", "--branch-sim=yes"]
    run = subprocess.run(command + [program, *args[:3], str(frames), *args[3:]], capture_output=True, text=True)
    if run.returncode != 0:
        fail(f"{program} under valgrind failed: {run.stderr.strip().splitlines()[-1] if run.stderr.strip() else run.returncode}")
    annotate = subprocess.run(["callgrind_annotate", "--threshold=100", "--inclusive=no", "--show=" + ",".join(events), out],
                              capture_output=True, text=True)
    if annotate.returncode != 0:
        fail(f"callgrind_annotate failed on {out}")
    return parse_annotate(annotate.stdout, events)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("input")
    parser.add_argument("iso")
    parser.add_argument("size")
    parser.add_argument("dir", nargs="?", default="0,1,0")
    parser.add_argument("up", nargs="?", default="0,0,1")
    parser.add_argument("--program", default=DEFAULT_PROGRAM)
    parser.add_argument("--frames", type=int, default=2, help="steady frames K (default 2)")
    parser.add_argument("--cache", action="store_true", help="also simulated cache misses and branch mispredictions")
    parser.add_argument("--top", type=int, default=30, help="rows printed (default 30)")
    a = parser.parse_args()
    if a.frames < 1:
        fail("--frames: at least 1")
    for tool in ("valgrind", "callgrind_annotate"):
        if shutil.which(tool) is None:
            fail(f"{tool} not found (Debian package valgrind)")
    if not os.access(a.program, os.X_OK):
        fail(f"{a.program}: not built (cmake --build --preset release)")
    events = EVENTS_CACHE if a.cache else EVENTS_PLAIN
    args = [a.input, a.iso, a.size, a.dir, a.up]
    with tempfile.TemporaryDirectory() as folder:
        one = profile(a.program, args, 1, events, folder)
        more = profile(a.program, args, 1 + a.frames, events, folder)
    steady = {}
    for name in set(one) | set(more):
        b, o = more.get(name, [0] * len(events)), one.get(name, [0] * len(events))
        steady[name] = [(x - y) / a.frames for x, y in zip(b, o)]
    total = [sum(v[i] for v in steady.values()) for i in range(len(events))]
    after = "the frame" if a.frames == 1 else f"{a.frames} frames"
    print(f"{a.input}, iso {a.iso}, {a.size}², dir {a.dir}, up {a.up}: per steady frame ({after} after the first)")
    print()
    header = ["function", "instructions (M)", "share"] + (["D1 misses (K)", "LL misses (K)", "mispredicted (K)"] if a.cache else [])
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    rows = sorted(steady.items(), key=lambda kv: -kv[1][0])[: a.top]
    for name, v in rows:
        cells = [name.replace("|", "\\|"), f"{v[0] / 1e6:.2f}", f"{100 * v[0] / total[0]:.1f}%" if total[0] else "-"]
        cells += [f"{x / 1e3:.1f}" for x in v[1:]]
        print("| " + " | ".join(cells) + " |")
    print(f"| all | {total[0] / 1e6:.2f} | 100% |" + "".join(f" {x / 1e3:.1f} |" for x in total[1:]))


if __name__ == "__main__":
    main()
