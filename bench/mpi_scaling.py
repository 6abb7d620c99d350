#!/usr/bin/env python3
"""pcube_mpi against pcube render, rank count by rank count: writes bench/MPI.md.

For each scene, `pcube render` (one process) and then `mpirun -np N pcube_mpi render` for each
N, all with the same options, --threads 1 (one core per rank) and --frames F; the table gives the
frame median, the slowest rank's render time, rank 0's composite (gather, composite, shading),
the bytes each rank sends and the peak memory per rank, from the --stats JSON (pcube_mpi's "mpi"
section). Ranks beyond the machine's cores share them: their times say what the composite costs,
not how the render scales.

    /usr/bin/python3 bench/mpi_scaling.py [--bin build/test/bin] [--ranks 1,2,4,8] [--frames 5] [--rounds 3]
        [--memory ml:512 --memory-ranks 4]

Then the peak resident memory of `pcube render` on --memory against each of --memory-ranks ranks.
"""
import argparse
import json
import os
import subprocess
import sys
import statistics
import tempfile

from machine import cpu_name

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "..", "shared", "data")
SCENES = [
    ("CT head face", os.path.join(DATA, "unc-cthead-paperlike", "unc-cthead-paperlike.nrrd"),
     ["--iso", "40", "--dir", "0,1,0", "--up", "0,0,-1"]),
    ("MR brain", os.path.join(DATA, "unc-mrbrain", "unc-mrbrain.nrrd"), ["--iso", "1400", "--dir", "1,0,0", "--up", "0,-1,0"]),
    ("Marschner-Lobb 256³", "ml:256", ["--dir", "1,2,3"]),
]


def run(command):
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(command), done.stderr))


def peak_resident(command):
    """Runs a command; its peak resident memory in bytes (wait4's ru_maxrss, KiB on Linux)."""
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(child.pid, 0)
    if status != 0:
        sys.exit("failed: %s\n%s" % (" ".join(command), child.stderr.read().decode()))
    return usage.ru_maxrss * 1024


def mib(b):
    return "%.0f MiB" % (b / 2**20)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bin", default=os.path.join(HERE, "..", "build", "test", "bin"))
    parser.add_argument("--ranks", default="1,2,4,8")
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--size", default="512")
    parser.add_argument("--out", default=os.path.join(HERE, "MPI.md"))
    parser.add_argument("--memory", default="ml:512", help="volume of the memory rows (empty: none)")
    parser.add_argument("--memory-ranks", type=int, default=4)
    args = parser.parse_args()
    mpirun = ["mpirun", "--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    rows = []
    kernel = "?"
    with tempfile.TemporaryDirectory() as tmp:
        stats = os.path.join(tmp, "stats.json")
        for name, volume, view in SCENES:
            if "/" in volume and not os.path.exists(volume):
                print("dataset missing: %s (skipped)" % volume)
                continue
            options = [volume] + view + ["--size", args.size, "--threads", "1", "--frames", str(args.frames), "--stats", stats]
            runs = [("pcube render", [os.path.join(args.bin, "pcube"), "render"])]
            for n in [int(r) for r in args.ranks.split(",")]:
                runs.append(("%d rank%s" % (n, "" if n == 1 else "s"),
                             mpirun + ["-np", str(n), os.path.join(args.bin, "pcube_mpi"), "render"]))
            # Round after round, every run once a round (the machine's neighbours slow whatever
            # runs beside them: taking turns spreads that over all), then each row's medians.
            seen = {label: [] for label, _ in runs}
            for _ in range(args.rounds):
                for label, command in runs:
                    run(command + options)
                    seen[label].append(json.load(open(stats)))
            for label, _ in runs:
                all_stats = seen[label]
                s = all_stats[-1]
                kernel = s["kernel"]
                frame = "%.1f" % statistics.median(x["median_ms"] for x in all_stats)
                if "mpi" not in s:
                    rows.append((name, label, frame, "", "", "", ""))
                    continue
                ranks = s["mpi"]["per_rank"]
                sent = [r["bytes_sent"] for r in ranks]
                rows.append((name, label, frame, "%.1f" % statistics.median(max(r["render_ms"] for r in x["mpi"]["per_rank"]) for x in all_stats),
                             "%.1f" % statistics.median(x["mpi"]["composite_ms"] for x in all_stats),
                             "%.0f / %.0f" % (max(sent), sum(sent)), mib(max(r["peak_resident_bytes"] for r in ranks))))
                print(" | ".join(rows[-1]), flush=True)
    memory = None
    if args.memory:
        with tempfile.TemporaryDirectory() as tmp:
            stats = os.path.join(tmp, "stats.json")
            common = [args.memory, "--size", args.size, "--threads", "1"]
            single = peak_resident([os.path.join(args.bin, "pcube"), "render"] + common)
            run(mpirun + ["-np", str(args.memory_ranks), os.path.join(args.bin, "pcube_mpi"), "render"] + common + ["--stats", stats])
            per_rank = [r["peak_resident_bytes"] for r in json.load(open(stats))["mpi"]["per_rank"]]
            memory = (single, per_rank)
            print("memory: one process %s, ranks %s" % (mib(single), ", ".join(mib(b) for b in per_rank)), flush=True)
    with open(args.out, "w") as f:
        f.write("# pcube_mpi: render and composite time per rank count\n\n")
        f.write("Written by `bench/mpi_scaling.py --bin %s --ranks %s --frames %d --rounds %d --size %s` on %s, %d cores, kernel %s; "
                "every rank and `pcube render` on one thread (`--threads 1`), %s² images. Ranks beyond the cores share "
                "them (`--oversubscribe`), so those rows measure the composite's cost more than the render's "
                "scaling.\n\n" % (os.path.relpath(args.bin, os.path.join(HERE, "..")), args.ranks, args.frames, args.rounds, args.size,
                                  cpu_name(), os.cpu_count(), kernel, args.size))
        f.write("Runs take turns, one of each a round; each cell is the median over the rounds. Frame: the run's "
                "median over its frames (pcube_mpi: from the barrier before the render to the shaded composite). Render: "
                "the slowest rank's last frame. Composite: rank 0's gather of the ranks' hit rectangles, their "
                "composite and the shading. Sent: bytes per frame, the largest rank's / all ranks' (29 bytes per pixel "
                "of the bounding rectangle of a rank's hits). Peak: the largest rank's resident memory.\n\n")
        f.write("| scene | run | frame ms | render ms | composite ms | sent (max / total) | peak memory |\n")
        f.write("|---|---|---:|---:|---:|---:|---:|\n")
        for r in rows:
            f.write("| " + " | ".join(r) + " |\n")
        if memory:
            single, per_rank = memory
            f.write("\n## Memory per rank\n\n`%s`, %s² image, one thread: the peak resident memory of `pcube render` "
                    "(wait4's ru_maxrss) and of each of %d `pcube_mpi` ranks (getrusage, in `--stats`).\n\n"
                    % (args.memory, args.size, len(per_rank)))
            f.write("| process | peak memory | of one process |\n|---|---:|---:|\n")
            f.write("| pcube render | %s | 100%% |\n" % mib(single))
            for i, b in enumerate(per_rank):
                f.write("| rank %d of %d | %s | %.1f%% |\n" % (i, len(per_rank), mib(b), 100.0 * b / single))
    print("wrote", args.out)


if __name__ == "__main__":
    main()
