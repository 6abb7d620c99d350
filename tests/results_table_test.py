#!/usr/bin/env python3
"""ctest case for tools/results_table.py: builds a small pcube_bench JSON with known numbers, runs
the script and checks the Table 1 and Table 2 rows it writes (speedup, the 250x verdict, the
ratio of pairs to relevant rays, stand-in labels), and that bad input is refused. Stdlib only."""
import json
import os
import subprocess
import sys
import tempfile

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "results_table.py")


def row(name, mean, label, **extra):
    b = {"name": name + "/iterations:1/real_time", "run_type": "iteration", "threads": 1.0, "mean_s": mean,
         "min_s": mean * 0.8, "max_s": mean * 1.3, "paper_mean_s": 0.61, "paper_min_s": 0.51, "paper_max_s": 0.76,
         "zoom": 1.62, "label": label, "relevant_rays": 158000.0, "ray_cube_pairs": 632000.0,
         "paper_relevant_rays": 158000.0, "paper_ray_cube_pairs": 728000.0}
    b.update(extra)
    return b


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


def main():
    failures = []

    def check(cond, what):
        if not cond:
            failures.append(what)

    with tempfile.TemporaryDirectory() as tmp:
        bench = {"context": {"num_cpus": 2, "mhz_per_cpu": 2096, "fma_peak_gflops": "220.5", "date": "today"},
                 "benchmarks": [
                     row("Table1/head-face/512/paper/1thread", 0.05, "scalar | head.nrrd"),
                     row("Table1/head-face/512/pcube/1thread", 0.004, "simd:AVX3 | head.nrrd"),
                     row("Table1/head-face/512/pcube/allthreads", 0.002, "simd:AVX3 | head.nrrd", threads=2.0),
                     row("Table1/brain/512/pcube/allthreads", 0.0061, "simd:AVX3 | synthetic stand-in", threads=2.0),
                     dict(row("Table1/head-face/512/pcube/allthreads", 9.0, "x"), run_type="aggregate"),
                 ]}
        src = os.path.join(tmp, "bench.json")
        out = os.path.join(tmp, "RESULTS.md")
        with open(src, "w") as f:
            json.dump(bench, f)
        r = run(src, out)
        check(r.returncode == 0, "script failed: " + r.stderr)
        text = open(out).read() if os.path.exists(out) else ""
        lines = text.splitlines()
        head = [l for l in lines if l.startswith("| head-face | 512²")]
        check(len(head) == 1, "one Table 1 row for head-face 512²: %r" % head)
        if head:
            cells = [c.strip() for c in head[0].split("|")[1:-1]]
            check(cells[2].startswith("0.61 (0.51 – 0.76)"), "paper column: " + cells[2])
            check(cells[5].startswith("0.0020 (0.0016 – 0.0026)"), "all-threads column: " + cells[5])
            check(cells[6] == "305×", "speedup 0.61 / 0.002 = 305×: " + cells[6])
            check(cells[7] == "yes", "305× meets the 250× goal")
        brain = [l for l in lines if l.startswith("| brain (synthetic stand-in) | 512²")]
        check(len(brain) == 1, "stand-in rows are labelled: %r" % brain)
        if brain:
            cells = [c.strip() for c in brain[0].split("|")[1:-1]]
            check(cells[6] == "100×" and cells[7] == "no", "0.61 / 0.0061 = 100×, below the goal: %r" % cells)
        t2 = [l for l in lines if l.startswith("| head-face | 158 K")]
        check(len(t2) == 1 and t2[0].rstrip().endswith("| 4.00 |"), "Table 2 ratio 632 K / 158 K = 4.00: %r" % t2)
        check("220 GFLOP/s" in text or "221 GFLOP/s" in text, "FMA peak from the context")
        # Refusals: no Table1 rows; wrong arguments.
        with open(src, "w") as f:
            json.dump({"context": {}, "benchmarks": [{"name": "Frame/x", "run_type": "iteration"}]}, f)
        r = run(src, os.path.join(tmp, "none.md"))
        check(r.returncode != 0 and "no Table1/ rows" in r.stderr, "refuses input without Table1 rows")
        check(not os.path.exists(os.path.join(tmp, "none.md")), "no output on refusal")
        check(run(src).returncode != 0, "usage error without an output path")
    for f in failures:
        print("FAIL:", f)
    print("results_table_test: %d failure(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
