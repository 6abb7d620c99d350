#!/usr/bin/env python3
"""Mutation check of the test suite: does a realistic bug make some test fail?

Each mutant in tools/mutants.txt replaces one exact piece of one source line. The tool copies the
working tree to build/mutants/tree (only files that changed since the last run, so the build there
stays incremental), builds it once with the `test` preset's settings and checks that the suite
passes, then for each mutant: applies it to the copy, rebuilds, runs ctest (stopping at the first
failure), restores the file. A mutant is

  killed     some test failed (the first failing test is named),
  survived   the whole suite passed: a bug the suite cannot see,
  stillborn  the mutated tree does not build (a bad mutant: fix the entry),
  stale      its text is no longer in the file, or more than once (fix the entry).

Entries marked `equivalent:` change no observable behaviour (the reason is in the entry); they
are run and reported apart. The working tree itself is never modified. Not part of CI (about a
minute per mutant on a 2-core machine); run it before resolving an issue and record the summary
in bench/notes/. Usage:

  python3 tools/mutants.py                 # every mutant
  python3 tools/mutants.py --only octree-low-code,shade-world-normal
  python3 tools/mutants.py --list          # what the list holds
  python3 tools/mutants.py --check         # entries' text still found exactly once

Debian's python3 (standard library only); needs cmake, ninja and the project's dependencies.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIST = os.path.join(ROOT, "tools", "mutants.txt")
WORK = os.path.join(ROOT, "build", "mutants")
TREE = os.path.join(WORK, "tree")
BUILD = os.path.join(WORK, "build")


class Mutant:
    def __init__(self, ident, stage, what, line):
        self.id, self.stage, self.what, self.line = ident, stage, what, line
        self.file = None
        self.old = None
        self.new = None
        self.equivalent = None  # the reason, for mutants that cannot change behaviour


def parse_list(path):
    """Blocks of
         ## id | stage | what the bug breaks
         file: path/from/the/root
         - exact text on one line
         + its replacement
         equivalent: why no test can see it   (optional)
    """
    mutants, current = [], None
    with open(path, encoding="utf-8") as f:
        for number, raw in enumerate(f, 1):
            line = raw.rstrip("\n")
            if line.startswith("## "):
                parts = [p.strip() for p in line[3:].split("|")]
                if len(parts) != 3 or not re.fullmatch(r"[a-z0-9-]+", parts[0]):
                    sys.exit(f"{path}:{number}: expected '## id | stage | what'")
                current = Mutant(parts[0], parts[1], parts[2], number)
                mutants.append(current)
            elif not line.strip() or line.startswith("#"):
                continue
            elif current is None:
                sys.exit(f"{path}:{number}: text before the first '## id | stage | what'")
            elif line.startswith("file: "):
                current.file = line[6:].strip()
            elif line.startswith("- "):
                current.old = line[2:]
            elif line.startswith("+ ") or line == "+":
                current.new = line[2:]
            elif line.startswith("equivalent: "):
                current.equivalent = line[12:].strip()
            else:
                sys.exit(f"{path}:{number}: unknown line: {line}")
    seen = set()
    for m in mutants:
        if m.file is None or m.old is None or m.new is None:
            sys.exit(f"{path}:{m.line}: mutant {m.id} needs file:, - and + lines")
        if m.old == m.new:
            sys.exit(f"{path}:{m.line}: mutant {m.id} changes nothing")
        if m.id in seen:
            sys.exit(f"{path}:{m.line}: mutant {m.id} listed twice")
        seen.add(m.id)
    return mutants


def occurrences(m, root):
    path = os.path.join(root, m.file)
    if not os.path.isfile(path):
        return -1
    with open(path, encoding="utf-8") as f:
        return f.read().count(m.old)


def sync_tree():
    """Copies the tracked and untracked-but-not-ignored files into TREE, rewriting only files
    whose bytes differ (so ninja rebuilds only what changed) and removing files that went away."""
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            check=True, capture_output=True).stdout.decode().split("\0")
    wanted = {p for p in listed if p and os.path.isfile(os.path.join(ROOT, p))}
    for rel in wanted:
        src, dst = os.path.join(ROOT, rel), os.path.join(TREE, rel)
        with open(src, "rb") as f:
            data = f.read()
        if os.path.isfile(dst):
            with open(dst, "rb") as f:
                if f.read() == data:
                    continue
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        with open(dst, "wb") as f:
            f.write(data)
        shutil.copymode(src, dst)
    for dirpath, _, files in os.walk(TREE):
        for name in files:
            rel = os.path.relpath(os.path.join(dirpath, name), TREE)
            if rel not in wanted:
                os.remove(os.path.join(dirpath, name))


def run(cmd, log, timeout=None, env=None):
    with open(log, "w") as out:
        try:
            return subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT, timeout=timeout, env=env).returncode
        except subprocess.TimeoutExpired:
            return 124


def configured():
    """Whether BUILD holds a configuration with the test preset's settings (debug checks on)."""
    cache = os.path.join(BUILD, "CMakeCache.txt")
    if not os.path.isfile(os.path.join(BUILD, "build.ninja")) or not os.path.isfile(cache):
        return False
    with open(cache) as f:
        return "PCUBE_DCHECKS:BOOL=ON" in f.read()


def build(log):
    if not configured():
        flags = "-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion"
        rc = run(["cmake", "-S", TREE, "-B", BUILD, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=RelWithDebInfo",
                  "-DPCUBE_BUILD_BENCH=OFF", "-DPCUBE_BUILD_TESTS=ON", "-DPCUBE_DCHECKS=ON", f"-DCMAKE_CXX_FLAGS={flags}"], log)
        if rc != 0:
            return rc
    return run(["cmake", "--build", BUILD], log + ".build", timeout=1800)


def failing_test(log):
    with open(log, errors="replace") as f:
        text = f.read()
    m = re.search(r"\d+/\d+ Test\s+#\d+: (\S+) .*?\*\*\*(Failed|Timeout|Exception)", text)
    if m:
        return m.group(1)
    m = re.search(r"The following tests FAILED:\s*\n\s*\d+ - (\S+)", text)
    return m.group(1) if m else "?"


def suite(log, data, stop_on_failure=True):
    env = dict(os.environ, PCUBE_DATA=data)
    cmd = ["ctest", "--test-dir", BUILD, "-j2", "--timeout", "240", "--output-on-failure"]
    if stop_on_failure:
        cmd.append("--stop-on-failure")
    return run(cmd, log, timeout=3600, env=env)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", help="comma-separated mutant ids")
    ap.add_argument("--list", action="store_true", help="print the mutants and exit")
    ap.add_argument("--check", action="store_true", help="check that every entry applies and exit")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(ROOT), "shared", "data"),
                    help="real volumes for the data tests (default ../shared/data)")
    args = ap.parse_args()
    mutants = parse_list(LIST)
    if args.only:
        wanted = args.only.split(",")
        unknown = [w for w in wanted if w not in {m.id for m in mutants}]
        if unknown:
            sys.exit("unknown mutant ids: " + ", ".join(unknown))
        mutants = [m for m in mutants if m.id in wanted]
    if args.list:
        for m in mutants:
            print(f"{m.id:34} {m.stage:14} {m.file}: {m.what}" + (" [equivalent]" if m.equivalent else ""))
        print(f"{len(mutants)} mutants")
        return 0
    stale = [m for m in mutants if occurrences(m, ROOT) != 1]
    for m in stale:
        n = occurrences(m, ROOT)
        print(f"stale: {m.id}: text found {'no file' if n < 0 else n} time(s) in {m.file}")
    if args.check:
        print(f"{len(mutants) - len(stale)} of {len(mutants)} entries apply")
        return 1 if stale else 0
    if not os.path.isdir(args.data):
        print(f"note: {args.data} not found: the real-data tests skip, so their mutants may survive")

    os.makedirs(TREE, exist_ok=True)
    sync_tree()
    logs = os.path.join(WORK, "logs")
    os.makedirs(logs, exist_ok=True)
    start = time.time()
    if build(os.path.join(logs, "baseline")) != 0:
        sys.exit(f"the unmutated tree does not build: see {logs}/baseline*")
    if suite(os.path.join(logs, "baseline.ctest"), args.data, stop_on_failure=False) != 0:
        sys.exit(f"the unmutated suite fails: see {logs}/baseline.ctest")
    print(f"baseline: builds and passes ({time.time() - start:.0f} s)", flush=True)

    results = []
    for index, m in enumerate(m for m in mutants if m not in stale):
        path = os.path.join(TREE, m.file)
        with open(path, encoding="utf-8") as f:
            original = f.read()
        t0 = time.time()
        try:
            with open(path, "w", encoding="utf-8") as f:
                f.write(original.replace(m.old, m.new, 1))
            log = os.path.join(logs, m.id)
            if build(log) != 0:
                outcome, detail = "stillborn", f"does not build ({log}.build)"
            elif suite(log + ".ctest", args.data) == 0:
                outcome, detail = "survived", ""
            else:
                outcome, detail = "killed", failing_test(log + ".ctest")
        finally:
            with open(path, "w", encoding="utf-8") as f:
                f.write(original)
        if m.equivalent:
            detail = (detail + "; " if detail else "") + "equivalent: " + m.equivalent
        results.append((m, outcome, detail))
        print(f"[{index + 1}/{len(mutants) - len(stale)}] {m.id}: {outcome} {detail} ({time.time() - t0:.0f} s)", flush=True)
    build(os.path.join(logs, "restored"))  # leave the copy built as the tree is

    counted = [r for r in results if not r[0].equivalent]
    killed = sum(1 for r in counted if r[1] == "killed")
    survivors = [r for r in counted if r[1] == "survived"]
    print(f"\n{killed} of {len(counted)} mutants killed, {len(survivors)} survived, "
          f"{sum(1 for r in counted if r[1] == 'stillborn')} stillborn, {len(stale)} stale; "
          f"{len(results) - len(counted)} marked equivalent; {time.time() - start:.0f} s")
    for m, outcome, detail in results:
        if outcome == "survived" and not m.equivalent:
            print(f"SURVIVED {m.id} ({m.stage}, {m.file}): {m.what}")
    return 1 if survivors or stale or any(r[1] == "stillborn" for r in counted) else 0


if __name__ == "__main__":
    sys.exit(main())
