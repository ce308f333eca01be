#!/usr/bin/python3
"""Per object, from bench/rstar_seeds.sh runs (each DIR/seed<S>/rstar_table.csv): R's and R* adapted's plan
time, their ratio, R's time outside its search's Q1 (the floor of a planner that skips Q1 but otherwise
searches as R does), and the per-plan searches and failed validations. Means over the seeds.
Usage: summary.py LABEL=DIR [LABEL=DIR ...]"""
import csv, glob, statistics, sys

cols = ["searches_mean", "failed_validations_mean", "q1_ms_mean", "heuristic_ms_mean", "screen_ms_mean",
        "post_optimization_ms_mean", "validation_ms_mean"]
for arg in sys.argv[1:]:
    label, d = arg.split("=", 1)
    rows = {}
    for f in sorted(glob.glob(f"{d}/seed*/rstar_table.csv") + glob.glob(f"{d}/table_seed*.csv")):
        for r in csv.DictReader(open(f)):
            rows.setdefault((r["object"], r["heuristic"]), []).append(r)
    objects = list(dict.fromkeys(o for o, _ in rows))
    m = lambda o, h, k: statistics.mean(float(r[k]) for r in rows[(o, h)])
    print(f"== {label} ({d}, {len(rows[(objects[0], 'R')])} seeds)")
    print(f"{'object':8} {'R ms':>6} {'R* ms':>6} {'R*/R':>5} {'R-Q1':>5} | {'R: srch':>7} {'fail':>5} {'Q1':>5} "
          f"{'heur':>5} {'post':>5} {'val':>5} | {'R*: srch':>8} {'fail':>5} {'heur':>5} {'scrn':>5} {'post':>5} "
          f"{'val':>5} {'fb':>4} | {'modeled R*/R':>12}")
    for o in objects:
        h = "R* adapted" if (o, "R* adapted") in rows else "R*"
        tr, ts = 1e3 * m(o, "R", "time_s_mean"), 1e3 * m(o, h, "time_s_mean")
        ratio = statistics.mean(float(b["time_s_mean"]) / float(a["time_s_mean"])
                                for a, b in zip(rows[(o, "R")], rows[(o, h)]))
        floor = statistics.mean(1 - float(a["q1_ms_mean"]) / (1e3 * float(a["time_s_mean"])) for a in rows[(o, "R")])
        print(f"{o:8} {tr:6.2f} {ts:6.2f} {ratio:5.2f} {floor:5.2f} | {m(o,'R','searches_mean'):7.2f} "
              f"{m(o,'R','failed_validations_mean'):5.2f} {m(o,'R','q1_ms_mean'):5.2f} {m(o,'R','heuristic_ms_mean'):5.2f} "
              f"{m(o,'R','post_optimization_ms_mean'):5.2f} {m(o,'R','validation_ms_mean'):5.2f} | "
              f"{m(o,h,'searches_mean'):8.2f} {m(o,h,'failed_validations_mean'):5.2f} {m(o,h,'heuristic_ms_mean'):5.2f} "
              f"{m(o,h,'screen_ms_mean'):5.2f} {m(o,h,'post_optimization_ms_mean'):5.2f} {m(o,h,'validation_ms_mean'):5.2f} "
              f"{m(o,h,'fell_back'):4.1f} | " +
              (f"{statistics.mean(float(b['modeled_ms_mean']) / float(a['modeled_ms_mean']) for a, b in zip(rows[(o, 'R')], rows[(o, h)])):12.2f}"
               if "modeled_ms_mean" in rows[(o, "R")][0] else f"{'':12}"))
