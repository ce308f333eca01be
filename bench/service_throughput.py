#!/usr/bin/python3
"""The grasp service's figures (issue 31): per paper object, the wall time of single-plan requests (median
over 20 seeds, target <= 10 ms) and of `"grasps": 100` requests (valid grasps per second, target >= 500 on
2 cores), each through HTTP from this client, against a `tipgrasp serve` started here.

  /usr/bin/python3 bench/service_throughput.py [--requests 20] [--grasps 100] [--memory DB --heuristic H]

With --memory, the service loads R (forest) and R* from that memory (`tipgrasp evolve --train-rstar`) and
every request asks for --heuristic (kdtree, forest or rstar; default kdtree).
"""
import argparse
import http.client
import json
import os
import re
import statistics
import subprocess
import time

HERE = os.path.dirname(os.path.abspath(__file__))
CLI = os.path.join(HERE, "..", "build", "release", "apps", "tipgrasp")
OBJECTS = ["rivella", "box", "pen", "jug", "ball", "key"]


def post(conn, body):
    t = time.perf_counter()
    # bytes, so that http.client sends the headers and the body in one write (two writes would wait for
    # the server's delayed ACK: Nagle's algorithm, ~40 ms)
    conn.request("POST", "/plan", json.dumps(body).encode(), {"Content-Type": "application/json"})
    r = conn.getresponse()
    data = json.loads(r.read())
    return time.perf_counter() - t, r.status, data


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--requests", type=int, default=20)
    ap.add_argument("--grasps", type=int, default=100)
    ap.add_argument("--memory", help="memory database with R and R* (tipgrasp evolve --train-rstar)")
    ap.add_argument("--heuristic", default="kdtree", choices=["kdtree", "forest", "rstar"])
    a = ap.parse_args()
    cmd = [CLI, "serve", "--listen", "127.0.0.1:0"] + (["--memory", a.memory] if a.memory else [])
    serve = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    port = None
    for line in serve.stderr:
        m = re.search(r"listening on http://127\.0\.0\.1:(\d+)", line)
        if m:
            port = int(m.group(1))
            break
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
    print(f"| object | single plan: median ms | p90 ms | found | grasps {a.grasps}: wall s | valid grasps | "
          f"grasps/s | plans |")
    print("|---|---|---|---|---|---|---|---|")
    for obj in OBJECTS:
        h = {"heuristic": a.heuristic}
        post(conn, {"object": obj, "seed": 1, **h})  # warm: the session's first request of this object
        singles = [post(conn, {"object": obj, "seed": s, **h}) for s in range(1, a.requests + 1)]
        walls = sorted(w for w, _, _ in singles)
        found = sum(1 for _, st, d in singles if st == 200 and d["status"] == "found")
        wall, status, many = post(conn, {"object": obj, "seed": 1, "grasps": a.grasps, **h})
        valid = len(many["grasps"]) if status == 200 else 0
        print(f"| {obj} | {1e3 * statistics.median(walls):.1f} | {1e3 * walls[int(0.9 * len(walls)) - 1]:.1f} | "
              f"{found}/{len(singles)} | {wall:.3f} | {valid} | {valid / wall:.0f} | {many.get('plans')} |")
    serve.terminate()
    serve.wait(timeout=30)


if __name__ == "__main__":
    main()
