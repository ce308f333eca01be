# Offline replay of R*'s validation policies on the candidates of 60 plans per object, each run to 32
# restarts without stopping at the first valid grasp (rstar-candidates-32-restarts.txt.gz, from a temporary
# build; validation consumes no random numbers, so the restarts' sequence does not depend on the policy).
# Run: /usr/bin/python3 validation_policies.py   (from this folder)
import collections, gzip, statistics as stt
plans=collections.defaultdict(list)  # obj -> plans; plan = {restart: [(gamma, valid)]}
last={}
for l in gzip.open('rstar-candidates-32-restarts.txt.gz','rt'):
    if l.startswith('#'): continue
    obj, r, _, g, fail = l.split(); r=int(r); g=float(g); ok = fail=='none'
    if obj not in last or r < last[obj][0] or (r==1 and last[obj][0]==1 and last[obj][1]>=2):
        plans[obj].append({}); last[obj]=[r,0]
    if r!=last[obj][0]: last[obj]=[r,0]
    last[obj][1]+=1
    plans[obj][-1].setdefault(r,[]).append((g,ok))
def p0(plan):
    R=V=0
    for r in sorted(plan):
        R+=1
        for g,ok in plan[r]:
            V+=1
            if ok: return R,V,True
    return R,V,False
def records(plan,K):
    R=V=0; best=-1e9; pool=[]; skipped=0
    def flush():
        nonlocal V,pool
        pool.sort(key=lambda x:-x[0])
        for g,ok in pool:
            V+=1
            if ok: return True
        pool=[]; return False
    for r in sorted(plan):
        R+=1
        cands=plan[r]; top=max(g for g,_ in cands)
        if top>best:
            best=top; skipped=0
            for g,ok in sorted(cands,key=lambda x:-x[0]):
                V+=1
                if ok: return R,V,True
        else:
            pool+=cands; skipped+=1
            if skipped>=K:
                if flush(): return R,V,True
                skipped=0
    if flush(): return R,V,True
    return R,V,False
for obj in plans:
    ps=plans[obj]
    out=[]
    for name,f in [('current',p0)]+[('records K=%d'%K,(lambda K: lambda p: records(p,K))(K)) for K in (1,2,3,5,32)]:
        res=[f(p) for p in ps]
        out.append('%s: R=%.2f V=%.2f found=%d'%(name,stt.mean(x[0] for x in res),stt.mean(x[1] for x in res),sum(x[2] for x in res)))
    print(obj,len(ps)); print('   '+'\n   '.join(out))
print('--- success rate by score quintile (first candidate of each restart)')
import numpy as np
for obj in plans:
    G=[];O=[]
    for p in plans[obj]:
        for r in p:
            g,ok=p[r][0]; G.append(g); O.append(ok)
    G=np.array(G);O=np.array(O)
    qs=np.quantile(G,[0,.2,.4,.6,.8,1])
    s=[]
    for a,b in zip(qs[:-1],qs[1:]):
        m=(G>=a)&(G<=b); s.append('[%.1f,%.1f]:%.2f'%(a,b,O[m].mean()))
    print(obj, 'overall %.2f'%O.mean(), ' '.join(s))
print('--- below coverage -31.06')
T=-31.06
def skipbelow(plan):
    R=V=0
    for r in sorted(plan):
        R+=1
        for g,ok in plan[r]:
            if g < T: continue
            V+=1
            if ok: return R,V,True
    return R,V,False
for obj in plans:
    G=[p[r][0][0] for p in plans[obj] for r in p]
    below=sum(g<T for g in G)/len(G)
    a=[p0(p) for p in plans[obj]]; b=[skipbelow(p) for p in plans[obj]]
    # current: found but below -> fallback
    def foundg(p):
        for r in sorted(p):
            for g,ok in p[r]:
                if ok: return g
        return None
    fb=sum(1 for p in plans[obj] if foundg(p) is not None and foundg(p)<T)
    print(obj,'below frac %.2f'%below,'current R=%.2f V=%.2f fallbacks(below)=%d'%(stt.mean(x[0] for x in a),stt.mean(x[1] for x in a),fb),
          ' skip: R=%.2f V=%.2f found=%d'%(stt.mean(x[0] for x in b),stt.mean(x[1] for x in b),sum(x[2] for x in b)))
print('--- skip below, stop after K below-coverage restarts')
def skipK(plan,K):
    R=V=0; nb=0
    for r in sorted(plan):
        R+=1
        anyabove=False
        for g,ok in plan[r]:
            if g < T: continue
            anyabove=True
            V+=1
            if ok: return R,V,True
        if not anyabove:
            nb+=1
            if nb>=K: return R,V,False
    return R,V,False
for obj in plans:
    s=[]
    for K in (1,2,3,4,6,32):
        b=[skipK(p,K) for p in plans[obj]]
        s.append('K=%d R=%.2f V=%.2f found=%d'%(K,stt.mean(x[0] for x in b),stt.mean(x[1] for x in b),sum(x[2] for x in b)))
    print(obj,' | '.join(s))
