#!/usr/bin/env python3
"""What a call of the Python module's render() costs beyond the frame itself.

usage: PYTHONPATH=build/release/python /usr/bin/python3 bench/python_overhead.py [--rounds N]

Each round renders one frame through `renderer.render()` and takes, side by side, the call's wall
time (time.perf_counter around it) and the frame's own time (stats["frames_ms"], measured inside
Renderer::Render); the overhead is their difference: option parsing, the setup checks, the
Python objects. The previous frame is released outside the timed call. Prints the medians per
scene at 512², one thread, with the CPU and the kernel.
"""
import argparse
import os
import statistics
import time

import pcube
from machine import cpu_name

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data")
SCENES = [
    ("ml", "ml", 0.5, dict(dir=(0, 1, 0), up=(0, 0, 1))),
    ("head-face", os.path.join(DATA, "unc-cthead-paperlike", "unc-cthead-paperlike.nrrd"), 40, dict(dir=(0, 1, 0), up=(0, 0, -1))),
    ("ml, perspective", "ml", 0.5, dict(dir=(0, 1, 0), up=(0, 0, 1), camera="perspective")),
]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=40)
    args = parser.parse_args()
    print(f"CPU: {cpu_name()}; 512x512, one thread, {args.rounds} rounds")
    print("| scene | call ms | frame ms | overhead ms (median) | overhead ms (min) | kernel |")
    print("|---|---|---|---|---|---|")
    for name, path, iso, view in SCENES:
        if path != "ml" and not os.path.exists(path):
            print(f"| {name} | (missing: {path}) | | | | |")
            continue
        renderer = pcube.Renderer(pcube.read(path))
        renderer.render(iso, size=512, threads=1, **view)  # the octree and the kernels, once
        calls, frames = [], []
        for _ in range(args.rounds):
            t0 = time.perf_counter()
            frame = renderer.render(iso, size=512, threads=1, **view)
            t1 = time.perf_counter()
            calls.append((t1 - t0) * 1e3)
            frames.append(frame.stats["frames_ms"][0])
            kernel = frame.stats["kernel"]
            del frame
        over = [c - f for c, f in zip(calls, frames)]
        print(f"| {name} | {statistics.median(calls):.2f} | {statistics.median(frames):.2f} | {statistics.median(over):.3f} | "
              f"{min(over):.3f} | {kernel} |")


if __name__ == "__main__":
    main()
