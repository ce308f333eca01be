#!/bin/bash
# The R vs R* table (P.4, Fig. 9) over several training seeds of R*: R* is retrained on the same experiences
# with each seed (on a copy of the memory, which is left untouched), then the table is aggregated as mean and
# range over the seeds. One seed's table is one draw: R*'s coverage of an object depends on its training seed.
# Usage (from the repository root, after a Release build):
#   bash bench/rstar_seeds.sh MEMORY OUT_DIR [SEEDS (default "1 2 3")] [TABLE_GRASPS (default 100)]
# Writes OUT_DIR/seed<S>/rstar_table.csv per seed and OUT_DIR/rstar_table_seeds.csv (the aggregate; its
# modeled_ratio_mean is R*/R in grasping::modeledCost, which repeats exactly for the same plans).
# Env EVOLVE_ARGS: more options for tipgrasp evolve (e.g. "--rstar-adapt 0"). With adaptation (evolve's
# default), the aggregate has an "R* adapted" row per object beside the "R*" one.
set -euo pipefail
T=$(realpath "${TIPGRASP:-build/release/apps/tipgrasp}")
MEMORY=$(realpath "$1")
OUT=$2
SEEDS=${3:-1 2 3}
GRASPS=${4:-100}
GENERATIONS=$(/usr/bin/python3 -c 'import sqlite3, sys; print(sqlite3.connect(sys.argv[1]).execute("select max(generation) from generations").fetchone()[0])' "$MEMORY")
mkdir -p "$OUT"
for S in $SEEDS; do
  cp "$MEMORY" "$OUT/seed$S.db"
  "$T" evolve --memory "$OUT/seed$S.db" --generations "$GENERATIONS" --eval-grasps 1 --no-baseline \
    --train-rstar --table-grasps "$GRASPS" --seed "$S" --out "$OUT/seed$S" ${EVOLVE_ARGS:-} > "$OUT/seed$S.log" 2>&1
  rm -f "$OUT/seed$S.db"
done
/usr/bin/python3 - "$OUT" $SEEDS <<'EOF'
import csv, sys, statistics
out, seeds = sys.argv[1], sys.argv[2:]
rows = {}
for s in seeds:
    for r in csv.DictReader(open(f"{out}/seed{s}/rstar_table.csv")):
        rows.setdefault((r["object"], r["heuristic"]), []).append(r)
objects = list(dict.fromkeys(o for o, _ in rows))
with open(f"{out}/rstar_table_seeds.csv", "w") as f:
    w = csv.writer(f)
    w.writerow(["object", "heuristic", "seeds", "time_ratio_mean", "time_ratio_min", "time_ratio_max",
                "q1_ratio_mean", "err_cm_R", "err_cm_Rstar_mean", "fell_back_mean", "fell_back_min",
                "fell_back_max", "modeled_ratio_mean"])
    for h in ("R*", "R* adapted"):  # the second only with evolve --rstar-adapt
        for o in objects:
            if (o, h) not in rows:
                continue
            r, rs = rows[(o, "R")], rows[(o, h)]
            ratio = [float(b["time_s_mean"]) / float(a["time_s_mean"]) for a, b in zip(r, rs)]
            q = [float(b["q1_mean"]) / float(a["q1_mean"]) for a, b in zip(r, rs)]
            fb = [int(b["fell_back"]) for b in rs]
            # grasping::modeledCost's ratio: the same for the same plans, whatever the machine's load
            modeled = (f"{statistics.mean(float(b['modeled_ms_mean']) / float(a['modeled_ms_mean']) for a, b in zip(r, rs)):.3f}"
                       if "modeled_ms_mean" in r[0] else "")
            w.writerow([o, h, len(rs), f"{statistics.mean(ratio):.3f}", f"{min(ratio):.3f}", f"{max(ratio):.3f}",
                        f"{statistics.mean(q):.3f}", f"{statistics.mean(float(a['err_cm_mean']) for a in r):.3f}",
                        f"{statistics.mean(float(b['err_cm_mean']) for b in rs):.3f}",
                        f"{statistics.mean(fb):.1f}", min(fb), max(fb), modeled])
print(open(f"{out}/rstar_table_seeds.csv").read())
EOF
