#!/usr/bin/env python3
"""Lower bound on m(Tr) for the initial deployments of a campaign's runs.

Robot 1 is the static anchor (MODEL.md), so every other robot must come
within delta of it: Tr >= (max_i |u_i(0) - u_1(0)| - delta) / Ms, up to the
process noise. This replays tick 0 of each recorded seed with `swarm run`
(the positions depend only on the seed; delta, Ms and the anchor are read
from the replay's resolved scenario) and prints the mean bound per N.
scripts/results.py makes RESULTS.md's table from the same functions.

usage: scripts/tr_lower_bound.py RUNS.jsonl [--swarm target/release/swarm]
"""
import concurrent.futures
import json
import math
import os
import subprocess
import sys
import tempfile
import tomllib


def tick0_bound(swarm, robots, seed):
    """The bound for one deployment: N robots placed from `seed`."""
    with tempfile.TemporaryDirectory(prefix="swarm-tr-bound-") as out:
        subprocess.run([swarm, "run", "--set", f"robots={robots}", "--set", "max_time_s=1",
                        "--seed", str(seed), "--out", out], check=True,
                       stdout=subprocess.DEVNULL)
        with open(f"{out}/scenario.toml", "rb") as f:
            scenario = tomllib.load(f)
        pos = {}
        with open(f"{out}/trajectory.csv") as f:
            for row in f.readlines()[1:]:
                tick, robot, x, y, z = row.split(",")[:5]
                if tick == "0":
                    pos[int(robot)] = (float(x), float(y), float(z))
    anchor = scenario["dynamics"]["anchor"]
    far = max(math.dist(pos[i], pos[anchor]) for i in pos if i != anchor)
    return max(0.0, far - scenario["rendezvous_km"]) / scenario["dynamics"]["max_speed_km_s"]


def bounds(records, swarm, jobs=None):
    """{N: [(bound, Tr), ...]} over the completed [P] runs of `records`
    (a run that did not meet counting as its horizon), one replay per
    deployment, `jobs` at once (default: the cores)."""
    seen = {}
    for r in records:
        if r.get("status", "completed") == "completed" and r.get("controller") == "P":
            tr = r["rendezvous_time_s"] if r["success"] else r["horizon_s"]
            seen[(r["robots"], r["seed"])] = tr
    keys = sorted(seen)
    with concurrent.futures.ThreadPoolExecutor(jobs or os.cpu_count()) as pool:
        found = pool.map(lambda key: tick0_bound(swarm, *key), keys)
    by_n = {}
    for (n, seed), bound in zip(keys, found):
        by_n.setdefault(n, []).append((bound, seen[(n, seed)]))
    return by_n


def below(pairs, margin=1.0):
    """Runs that met more than `margin` seconds before their bound (noise)."""
    return sum(1 for b, t in pairs if t < b - margin)


def main():
    runs = sys.argv[1]
    swarm = sys.argv[sys.argv.index("--swarm") + 1] if "--swarm" in sys.argv else "target/release/swarm"
    with open(runs) as f:
        records = [json.loads(line) for line in f]
    print("| N | runs | mean lower bound on Tr (s) | mean Tr (s) | runs with Tr < bound |")
    print("|---:|---:|---:|---:|---:|")
    for n, pairs in sorted(bounds(records, swarm).items()):
        mb = sum(b for b, _ in pairs) / len(pairs)
        mt = sum(t for _, t in pairs) / len(pairs)
        print(f"| {n} | {len(pairs)} | {mb:.1f} | {mt:.1f} | {below(pairs)} |")


if __name__ == "__main__":
    main()
