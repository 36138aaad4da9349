#!/usr/bin/env python3
"""A whole lockstep tick under each task (BENCHMARKS.md, "Tasks").

For each N, `swarm run` of the default scenario (the uniform cube) for T
ticks under the rendezvous ([R], the paper's fixed range), flocking and
dispersion, each with its robot-agent law and the orchestrator's per-tick
metrics (task.csv written with --out), every radar at 10 km, the tasks
alternated R times. [R] does not meet, so its runs last T too. Prints the median tick (the
summary's ticking wall time over its ticks) of each task and its ratio
to the rendezvous's.

    python3 scripts/task_tick_bench.py --swarm target/release/swarm [--robots 20,100,1000]
"""

import argparse
import json
import statistics
import subprocess
import tempfile

# Every radar at 10 km, so that the radar and the robots see alike and the
# difference is each task's law and metrics: [R] (a fixed range) for the
# rendezvous, flocking's interaction range r = 1.2 d, dispersion's range.
TASKS = {
    "rendezvous": ["controller.kind=R", "radar.initial_range_km=10"],
    "flocking": ["task.kind=flocking", "task.spacing_km=8.333333333333334", "task.hold_s=1"],
    "dispersion": ["task.kind=dispersion", "task.range_km=10", "task.plateau_s=1"],
}


def tick_ms(swarm, robots, ticks, sets, out, extra):
    args = [swarm, "run", "--json", "--out", out, "--set", f"robots={robots}",
            "--set", f"max_time_s={ticks}"]
    for s in sets + extra:
        args += ["--set", s]
    done = subprocess.run(args, check=True, capture_output=True, text=True)
    summary = json.loads(done.stdout)
    return summary["wall_s"] / summary["ticks"] * 1e3


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--swarm", default="target/release/swarm")
    p.add_argument("--robots", default="20,100,1000")
    p.add_argument("--ticks", type=int, default=60,
                   help="T, ticks per run (dt = 1 s; over 100 at N = 1,000 dispersion's λ₂ is spaced by 100)")
    p.add_argument("--repeats", type=int, default=3, help="R")
    p.add_argument("--set", action="append", default=[], help="another scenario key for every run")
    a = p.parse_args()
    print(f"T = {a.ticks} ticks, {a.repeats} repeats, medians; {' '.join(a.set) or 'defaults'}")
    print(f"{'N':>5} | " + " | ".join(f"{t:>10} ms" for t in TASKS) + " | flocking / r | dispersion / r")
    with tempfile.TemporaryDirectory(prefix="swarm-task-bench-") as folder:
        for robots in [int(n) for n in a.robots.split(",")]:
            ticks = a.ticks
            walls = {t: [] for t in TASKS}
            for r in range(a.repeats):
                for task, sets in TASKS.items():
                    out = f"{folder}/{task}-{robots}-{r}"
                    walls[task].append(tick_ms(a.swarm, robots, ticks, sets, out, a.set))
            m = {t: statistics.median(w) for t, w in walls.items()}
            print(f"{robots:>5} | " + " | ".join(f"{m[t]:>13.2f}" for t in TASKS)
                  + f" | {m['flocking'] / m['rendezvous']:>11.2f}x | {m['dispersion'] / m['rendezvous']:>13.2f}x")


if __name__ == "__main__":
    main()
