#!/usr/bin/python3
"""Plots pcube_sweep's CSV: median frame time against the hit position error (99th percentile,
voxels, against the converged reference), one panel per scene, the Pareto front drawn, and
writes the sweep as a Markdown table for bench/RESULTS.md. Debian's python3-matplotlib.

    build/release/bin/pcube_sweep --out bench/sweep.csv
    /usr/bin/python3 tools/plot_sweep.py bench/sweep.csv bench/sweep.png bench/sweep.md
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: plot_sweep.py SWEEP.csv PLOT.png TABLE.md")
    rows = list(csv.DictReader(open(sys.argv[1])))
    scenes = []
    for r in rows:
        if r["scene"] not in scenes:
            scenes.append(r["scene"])
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.2 * len(scenes), 4.4), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        for filt, marker in (("quadratic", "o"), ("trilinear", "s"), ("quadratic+prefilter", "^")):
            pts = [r for r in rows if r["scene"] == scene and r["filter"] == filt]
            xs = [float(r["median_ms"]) for r in pts]
            ys = [max(float(r["pos_p99"]), 1e-7) for r in pts]
            ax.scatter(xs, ys, marker=marker, label=filt)
            for r, x, y in zip(pts, xs, ys):
                tag = f"{r['steps']}st {r['rays']} {r['precision'][0]} {r['roots'][0]}"
                ax.annotate(tag, (x, y), fontsize=5, xytext=(2, 2), textcoords="offset points")
            # Pareto front: no other setting of this filter is both faster and more accurate.
            front = sorted(zip(xs, ys))
            best, fx, fy = float("inf"), [], []
            for x, y in front:
                if y < best:
                    best = y
                    fx.append(x)
                    fy.append(y)
            ax.step(fx, fy, where="post", linewidth=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(scene)
        ax.set_xlabel("median frame time (ms)")
        ax.set_ylabel("hit position error, p99 (voxels)")
        ax.grid(True, which="both", linewidth=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    with open(sys.argv[3], "w") as out:
        out.write("| scene | filter | steps | rays | precision | roots | median ms | coverage differs | "
                  "position RMS / p99 / max (voxels) | normal p99 (°) | PSNR (dB) | vs analytic ML: mismatch, median, p99 (voxels), normal median (°) |\n")
        out.write("|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            analytic = "—"
            if r["analytic_median"]:
                analytic = (f"{100 * float(r['analytic_mismatch']):.2f}%, {float(r['analytic_median']):.3f}, "
                            f"{float(r['analytic_p99']):.2f}, {float(r['analytic_normal_median_deg']):.2f}°")
            out.write(f"| {r['scene']} | {r['filter']} | {r['steps']} | {r['rays']} | {r['precision']} | {r['roots']} | "
                      f"{float(r['median_ms']):.1f} | {100 * float(r['mismatch']):.3f}% | "
                      f"{float(r['pos_rms']):.3g} / {float(r['pos_p99']):.3g} / {float(r['pos_max']):.3g} | "
                      f"{float(r['normal_p99_deg']):.2f} | {float(r['psnr_db']):.1f} | {analytic} |\n")


if __name__ == "__main__":
    main()
