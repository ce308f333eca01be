#!/usr/bin/python3
"""Runs every libFuzzer target (fuzz/, built by the fuzz preset: cmake --preset fuzz && cmake --build --preset fuzz) for a fixed number of executions from its
seed corpus, two at a time (one per core), and reports per target: executions, executions per second,
coverage (libFuzzer's cov and ft), corpus size, and any finding (crash, leak, timeout, sanitizer report)
with the file libFuzzer saved. Issue 31's target: >= 10^6 executions per target with no finding.

  /usr/bin/python3 bench/fuzz.py [--runs 1000000] [--jobs 2] [--only cloud_file,mesh_file] [--out DIR] [--build DIR]

Each run starts from fuzz/corpus/<target> plus what earlier runs of this script found (DIR/corpus/<target>),
with seed 1; a finding's input is left in DIR/findings/<target>/ (make it a regression test: docs/fuzzing.md).
"""
import argparse
import concurrent.futures
import json
import os
import pathlib
import re
import shutil
import subprocess
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
BUILD = ROOT / "build" / "fuzz" / "fuzz"
TARGETS = ["cloud_file", "mesh_file", "hand_urdf", "contacts_json", "cell_file", "recording", "model_blob",
           "memory_database", "service_request"]


def run(target, runs, out, build):
    corpus = out / "corpus" / target
    findings = out / "findings" / target
    corpus.mkdir(parents=True, exist_ok=True)
    shutil.rmtree(findings, ignore_errors=True)
    findings.mkdir(parents=True)
    log = out / "logs" / (target + ".log")
    log.parent.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=1",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1",
               LSAN_OPTIONS="suppressions=%s" % (ROOT / "tests" / "lsan.supp"))
    t0 = time.monotonic()
    with open(log, "w") as f:
        code = subprocess.call([str(build / ("fuzz_" + target)), "-runs=%d" % runs, "-seed=1", "-timeout=20",
                                "-rss_limit_mb=4096", "-print_final_stats=1", "-artifact_prefix=%s/" % findings,
                                str(corpus), str(ROOT / "fuzz" / "corpus" / target)],
                               stdout=f, stderr=subprocess.STDOUT, env=env)
    wall = time.monotonic() - t0
    text = log.read_text(errors="replace")
    stat = {k: int(v) for k, v in re.findall(r"stat::(\w+):\s+(\d+)", text)}
    last = re.findall(r"#(\d+)\s+(?:DONE|pulse|NEW|REDUCE)\s+cov: (\d+) ft: (\d+) corp: (\d+)", text)
    found = sorted(p.name for p in findings.iterdir())
    return {"target": target, "exit": code, "runs": stat.get("number_of_executed_units", 0),
            "execs_per_s": stat.get("average_exec_per_sec", 0), "wall_s": round(wall, 1),
            "cov": int(last[-1][1]) if last else None, "ft": int(last[-1][2]) if last else None,
            "corpus": len(list(corpus.iterdir())), "findings": found, "log": str(log)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=1000000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default="")
    ap.add_argument("--out", type=pathlib.Path, default=ROOT / "build" / "fuzz-runs")
    ap.add_argument("--build", type=pathlib.Path, default=BUILD, help="folder of the fuzz_<target> programs")
    a = ap.parse_args()
    targets = [t for t in TARGETS if not a.only or t in a.only.split(",")]
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        results = list(pool.map(lambda t: run(t, a.runs, a.out, a.build), targets))
    print("%-16s %5s %9s %8s %8s %6s %6s %6s  %s" % ("target", "exit", "runs", "exec/s", "wall s", "cov", "ft",
                                                     "corpus", "findings"))
    for r in results:
        print("%-16s %5d %9d %8d %8.1f %6s %6s %6d  %s" % (r["target"], r["exit"], r["runs"], r["execs_per_s"],
                                                          r["wall_s"], r["cov"], r["ft"], r["corpus"],
                                                          " ".join(r["findings"]) or "-"))
    (a.out / "summary.json").write_text(json.dumps(results, indent=1))
    return 1 if any(r["exit"] or r["findings"] for r in results) else 0


if __name__ == "__main__":
    raise SystemExit(main())
