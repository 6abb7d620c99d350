#!/usr/bin/env python3
"""Two pcube programs side by side: frame times and the first frame of a session.

usage: bench/ab_programs.py A_PCUBE B_PCUBE [--rounds N] [--frames N] [--data DIR]

A and B are two builds of `pcube` (for instance the commit before a change, built in a git
worktree, and the tree after it). For each scene and size both render in turn, `rounds` times,
one thread, `frames` frames each: the table gives the range of their median frame times and
the median over the turns of B's over A's. Then the whole first frame of a session (read, octree, one frame):
wall time and peak resident memory (wait4), in turn `rounds` times. Turns alternate A and B so
that a machine slowing down slows both, on one CPU (--cpu). Scenes missing from DIR are left out with a line saying so.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import time


def scenes(data):
    head = os.path.join(data, "unc-cthead-paperlike", "unc-cthead-paperlike.nrrd")
    brain = os.path.join(data, "unc-mrbrain", "unc-mrbrain.nrrd")
    return [
        ("head face", head, ["--iso", "40", "--dir", "0,1,0", "--up", "0,0,-1"]),
        ("head skull", head, ["--iso", "90", "--dir", "0,1,0", "--up", "0,0,-1"]),
        ("MR brain", brain, ["--iso", "1400", "--dir", "1,0,0", "--up", "0,-1,0"]),
        ("ML 41³", "ml", []),
    ]


def median_ms(program, args):
    out = subprocess.run([program, "render", *args], capture_output=True, text=True, check=True).stdout
    m = re.search(r"median ([0-9.]+) ms", out)
    if not m:
        sys.exit(f"{program}: no 'median ... ms' in its output")
    return float(m.group(1))


def first_frame(program, args):
    start = time.monotonic()
    p = subprocess.Popen([program, "render", *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    if status != 0:
        sys.exit(f"{program}: exit status {status}")
    return time.monotonic() - start, usage.ru_maxrss / 1024.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
    ap.add_argument("--cpu", type=int, default=max(os.sched_getaffinity(0)),
                    help="the CPU both programs run on (default: the highest this process may use)")
    o = ap.parse_args()
    # Both sides on one CPU: a shared VM's CPUs need not run at the same speed (on the 2-core VM
    # of bench/notes/2026-12-17-kept-verdicts.md one ran 40% slower), and a turn landing on the
    # other one would decide the ratio.
    os.sched_setaffinity(0, {o.cpu})
    print(f"both programs on CPU {o.cpu}")
    present = []
    for name, path, extra in scenes(o.data):
        if path != "ml" and not os.path.exists(path):
            print(f"{name}: {path} is missing, left out")
            continue
        present.append((name, [path, *extra]))
    print("| scene | size | A median ms | B median ms | B / A |")
    print("|---|---|---|---|---|")
    for name, args in present:
        for size in ("512", "128"):
            run = [*args, "--size", size, "--threads", "1", "--frames", str(o.frames)]
            a, b = [], []
            for _ in range(o.rounds):
                a.append(median_ms(o.a, run))
                b.append(median_ms(o.b, run))
            ratio = statistics.median(y / x for x, y in zip(a, b))  # each turn's pair, as the bench's Alternating rows
            print(f"| {name} | {size}² | {min(a):.2f} – {max(a):.2f} | {min(b):.2f} – {max(b):.2f} | {ratio:.2f} |")
    print()
    print("| scene | A first frame s / MiB | B first frame s / MiB |")
    print("|---|---|---|")
    # One view per volume, and a large built-in one.
    for name, args in [p for p in present if p[0] != "head skull"] + [("ml:256", ["ml:256"])]:
        run = [*args, "--threads", "1", "--frames", "1"]
        a, b = [], []
        for _ in range(o.rounds):
            a.append(first_frame(o.a, run))
            b.append(first_frame(o.b, run))
        text = lambda rs: f"{min(r[0] for r in rs):.2f} – {max(r[0] for r in rs):.2f} s / {max(r[1] for r in rs):.0f} MiB"
        print(f"| {name} | {text(a)} | {text(b)} |")


if __name__ == "__main__":
    main()
