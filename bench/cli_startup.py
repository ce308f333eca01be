#!/usr/bin/python3
"""Wall time of one `tipgrasp plan` call per paper object with warm caches (issue 31's target: <= 100 ms),
the same call through `tipgrasp-cell` (every library linked: what `tipgrasp` was before the split), and,
given an earlier build's binary, that one too (its own cache folder: the cache formats differ).

  /usr/bin/python3 bench/cli_startup.py [--runs 7] [--old /path/to/old/apps/tipgrasp]

Prints one markdown row per object and binary: median and min wall ms over the runs (after one warm-up
run that fills the caches), the plan's own time_s, and the shared libraries the binary loads (ldd).
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
BUILD = os.path.join(HERE, "..", "build", "release", "apps")
OBJECTS = ["rivella", "box", "pen", "jug", "ball", "key"]


def libraries(binary):
    out = subprocess.run(["ldd", binary], capture_output=True, text=True).stdout
    return sum(1 for line in out.splitlines() if "=>" in line or line.strip().startswith("/"))


def timed(cmd):
    t = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if r.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr}")
    return wall, json.loads(r.stdout).get("time_s", float("nan"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--old", help="an earlier build's tipgrasp binary")
    a = ap.parse_args()
    binaries = [("tipgrasp", os.path.join(BUILD, "tipgrasp"), None),
                ("tipgrasp-cell", os.path.join(BUILD, "tipgrasp-cell"), None)]
    if a.old:
        binaries.append(("before (" + a.old + ")", a.old, tempfile.mkdtemp(prefix="tipgrasp-old-cache-")))
    print("| binary | libraries | object | median wall ms | min wall ms | plan time_s ms |")
    print("|---|---|---|---|---|---|")
    for name, binary, cache in binaries:
        libs = libraries(binary)
        for obj in OBJECTS:
            cmd = [binary, "plan", "--object", obj, "--seed", "1"] + (["--cache", cache] if cache else [])
            timed(cmd)  # warm-up: fills the caches
            runs = [timed(cmd) for _ in range(a.runs)]
            walls = [w for w, _ in runs]
            print(f"| {name} | {libs} | {obj} | {1e3 * statistics.median(walls):.1f} | {1e3 * min(walls):.1f} | "
                  f"{1e3 * statistics.median(t for _, t in runs):.1f} |")


if __name__ == "__main__":
    main()
