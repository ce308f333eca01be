import sqlite3, math, statistics as S
db=sqlite3.connect('/tmp/p3/p3.db')
rows=db.execute("select generation, object, grasps, success_rate, mean_epsilon_cm, std_epsilon_cm, mean_time_s from evaluations where heuristic='forest' order by object, generation").fetchall()
by={}
for g,o,n,sr,m,sd,t in rows: by.setdefault(o,[]).append((g,n,sr,m,sd,t))
def pooled(rs):
    # mean of grasp-level eps and its standard error, pooling generations (each gen n grasps, mean m, std sd)
    N=sum(n*sr for g,n,sr,m,sd,t in rs if m==m)
    mean=sum(n*sr*m for g,n,sr,m,sd,t in rs if m==m)/N
    # total variance = within + between
    var=sum(n*sr*(sd**2+(m-mean)**2) for g,n,sr,m,sd,t in rs if m==m)/N
    return mean, math.sqrt(var/N), N
print("| object | gens 21-30 (before; 100 grasps each) | 31-38 (+ rivellabig; 20 each) | 39-41 (+ disk) | change 31-41 vs 21-30 |")
print("|---|---|---|---|---|")
for o in ['rivella','box','pen','jug','ball','key','rivellabig','disk']:
    rs=by[o]
    a=[r for r in rs if 21<=r[0]<=30]; b=[r for r in rs if 31<=r[0]<=38]; c=[r for r in rs if 39<=r[0]<=41]; bc=b+c
    fa=pooled(a) if a else None; fb=pooled(b); fc=pooled(c); fbc=pooled(bc)
    fmt=lambda f: f"{f[0]:.3f} ± {f[1]:.3f}" if f else "–"
    ch=f"{100*(fbc[0]/fa[0]-1):+.0f}% ({(fbc[0]-fa[0])/math.hypot(fa[1],fbc[1]):+.1f} se)" if fa else ""
    print(f"| {o} | {fmt(fa)} | {fmt(fb)} | {fmt(fc)} | {ch} |")
print()
print("success within 1 s, rivellabig:", ' '.join(f"{g}:{sr:.2f}" for g,n,sr,m,sd,t in by['rivellabig'] if g>=30))
print("success within 1 s, disk:", ' '.join(f"{g}:{sr:.2f}" for g,n,sr,m,sd,t in by['disk'] if g>=30))
print("success, old objects (min over gens 31-41):", {o: min(r[2] for r in by[o] if r[0]>=31) for o in ['rivella','box','pen','jug','ball','key']})
