#!/usr/bin/env python3
"""Lower bound on m(Tr) for the initial deployments of a campaign's runs.

Robot 1 is the static anchor (MODEL.md), so every other robot must come
within delta of it: Tr >= (max_i |u_i(0) - u_1(0)| - delta) / Ms, up to the
process noise. This replays tick 0 of each recorded seed with `swarm run`
(the positions depend only on the seed) and prints the mean bound per N.

usage: scripts/tr_lower_bound.py RUNS.jsonl [--swarm target/release/swarm]
"""
import json
import math
import subprocess
import sys
import tempfile

def main():
    runs = sys.argv[1]
    swarm = sys.argv[sys.argv.index("--swarm") + 1] if "--swarm" in sys.argv else "target/release/swarm"
    seen = {}
    for line in open(runs):
        r = json.loads(line)
        if r.get("controller") == "P":
            seen[(r["robots"], r["seed"])] = r["rendezvous_time_s"] or r["horizon_s"]
    by_n = {}
    for (n, seed), tr in sorted(seen.items()):
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([swarm, "run", "--set", f"robots={n}", "--set", "max_time_s=1",
                            "--seed", str(seed), "--out", out], check=True,
                           stdout=subprocess.DEVNULL)
            pos = {}
            for row in open(f"{out}/trajectory.csv").readlines()[1:]:
                tick, robot, x, y, z = row.split(",")[:5]
                if tick == "0":
                    pos[int(robot)] = (float(x), float(y), float(z))
        far = max(math.dist(pos[i], pos[1]) for i in pos if i != 1)
        bound = max(0.0, far - 3.0) / 0.2
        by_n.setdefault(n, []).append((bound, tr))
    print("| N | runs | mean lower bound on Tr (s) | mean Tr (s) | runs with Tr < bound |")
    print("|---:|---:|---:|---:|---:|")
    for n, pairs in sorted(by_n.items()):
        mb = sum(b for b, _ in pairs) / len(pairs)
        mt = sum(t for _, t in pairs) / len(pairs)
        below = sum(1 for b, t in pairs if t < b - 1.0)
        print(f"| {n} | {len(pairs)} | {mb:.1f} | {mt:.1f} | {below} |")

if __name__ == "__main__":
    main()
