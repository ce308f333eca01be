# The R vs R* table with the warm-start patch (../warm_start.patch), p = 0 once and p = 0.5 twice:
# TG_WARM=p bash bench/rstar_seeds.sh /tmp/ev/b30.db OUT "1 2 3" 100. Prints per run and heuristic the
# mean plan time (ms), Q1, err (cm) and fallbacks per object over the 3 seeds, and R*/R summed.
# Run: /usr/bin/python3 summary.py   (from this folder)
import csv, statistics as st
objs = ['rivella', 'box', 'pen', 'jug', 'ball', 'key']
for d in ['warm0-r0', 'warm0.5-r0', 'warm0.5-r1']:
    tables = [{(r['object'], r['heuristic']): r for r in csv.DictReader(open(f'{d}/seed{s}.csv'))} for s in (1, 2, 3)]
    mean = lambda o, h, k: st.mean(float(t[(o, h)][k]) for t in tables)
    for h in ['R', 'R*', 'R* adapted']:
        print(d, h.ljust(10), ' | '.join(f"{o} {1000 * mean(o, h, 'time_s_mean'):.2f} ms q{mean(o, h, 'q1_mean'):.3f} "
                                         f"e{mean(o, h, 'err_cm_mean'):.3f} fb{mean(o, h, 'fell_back'):.0f}" for o in objs))
    for h in ['R*', 'R* adapted']:
        ratio = [sum(float(t[(o, h)]['time_s_mean']) for o in objs) / sum(float(t[(o, 'R')]['time_s_mean']) for o in objs)
                 for t in tables]
        per = ', '.join(f"{o} {mean(o, h, 'time_s_mean') / mean(o, 'R', 'time_s_mean'):.2f}" for o in objs)
        print(d, h.ljust(10), 'R*/R summed by seed', ' '.join(f'{x:.3f}' for x in ratio), '| per object', per)
