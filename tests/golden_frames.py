#!/usr/bin/env python3
"""Computes the hashes of tests/golden_frames_test.cc with a given pcube program.

usage: tests/golden_frames.py PCUBE_PROGRAM
Prints one line per scene: the hash and the scene's arguments (same order as the test).
"""
import json
import os
import subprocess
import sys
import tempfile

SCENES = [
    "ml --size 96 --leaf 1",
    "ml:33 --size 80x64 --rays quantized --roots sampled --crossing polynomial --dir 1,2,3 --leaf 1",
    "blocks --size 72 --filter trilinear --dir 0.3,1,0.2 --threads 2 --tile 16 --leaf 1",
    "sphere --size 64 --precision double --leaf 4 --prefilter",
    "blocks:40 --size 64 --roots sampled --bound-skip on --no-occlusion --dir -1,0.5,0.25 --leaf 1",
    "ml:33 --size 72x56 --camera perspective --dir 1,2,-1 --fov 40 --clip-plane 1,0.5,0,-14 --leaf 1",
    "blocks:40 --size 64 --camera perspective --eye 20,20,20 --dir 1,0.2,0.3 --fov 90 --near 1 --clip-box 0,0,0,39,39,26 --leaf 4",
]


def fnv1a(data: bytes, h: int) -> int:
    for c in data:
        h = ((h ^ c) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def counters(stats: dict) -> str:
    text = "".join(f"{k}={stats[k]};" for k in ("relevant_rays", "ray_cube_pairs", "pairs_bounded"))
    return text + "".join(f"{k}={v};" for k, v in sorted(stats["work"].items()))


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as d:
        png, aov, st = (os.path.join(d, n) for n in ("g.png", "g.nrrd", "g.json"))
        for scene in SCENES:
            args = [sys.argv[1], "render", *scene.split(), "--kernel", "scalar", "--out", png, "--aov", aov, "--stats", st]
            subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
            h = 0xCBF29CE484222325
            for path in (png, aov):
                with open(path, "rb") as f:
                    h = fnv1a(f.read(), h)
            with open(st) as f:
                h = fnv1a(counters(json.load(f)).encode(), h)
            print(f"0x{h:016x}ULL  {scene}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
