#!/usr/bin/env python3
"""A score command's cost per run in a campaign (BENCHMARKS.md, "Tasks").

Runs the same small campaign (N robots of the paper's [P], J runs, one
job) three ways, alternated R times: without a score; with a score that
does nothing (`sh -c 'echo {}'`: the cost of a process, its pipes and
the run's folder in runs/); with a Python score that reads the run's
trajectory.csv (`python3`, the csv module: what a user's score costs at
least). Prints the median campaign wall time of each, and the median cost
per run of each score over the campaign without one.

    python3 scripts/score_cost_bench.py --swarm target/release/swarm
"""

import argparse
import os
import statistics
import subprocess
import tempfile
import time

PYTHON_SCORE = """import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/trajectory.csv")))
print(json.dumps({"rows": len(rows)}))
"""


def campaign(folder, name, robots, runs, score):
    scenario = f"robots = {robots}\n"
    if score:
        scenario += f"[task]\nscore = {score}\n"
    with open(os.path.join(folder, f"{name}.toml"), "w") as f:
        f.write(scenario)
    path = os.path.join(folder, f"{name}-campaign.toml")
    with open(path, "w") as f:
        f.write(f'runs = {runs}\nseed = 1\nscenario = "{name}.toml"\n')
    return path


def timed(swarm, path, out):
    start = time.monotonic()
    subprocess.run(
        [swarm, "campaign", path, "--jobs", "1", "--out", out],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return time.monotonic() - start


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--swarm", default="target/release/swarm")
    p.add_argument("--robots", type=int, default=10)
    p.add_argument("--runs", type=int, default=40, help="J, runs per campaign")
    p.add_argument("--repeats", type=int, default=5, help="R")
    a = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="swarm-score-bench-") as folder:
        with open(os.path.join(folder, "score.py"), "w") as f:
            f.write(PYTHON_SCORE)
        kinds = {
            "none": None,
            "echo": '["sh", "-c", "echo {}", "score"]',
            "python": '["python3", "score.py"]',
        }
        paths = {k: campaign(folder, k, a.robots, a.runs, s) for k, s in kinds.items()}
        walls = {k: [] for k in kinds}
        for r in range(a.repeats):
            for k, path in paths.items():
                walls[k].append(timed(a.swarm, path, os.path.join(folder, f"out-{k}-{r}")))
        print(f"N = {a.robots}, J = {a.runs} runs per campaign, {a.repeats} repeats, 1 job")
        for k in kinds:
            m = statistics.median(walls[k])
            line = f"  score {k:7} campaign {m:.2f} s median ({m / a.runs * 1e3:.1f} ms a run)"
            if k != "none":
                # Paired with the campaign without a score of the same repeat.
                more = [(w - n) / a.runs * 1e3 for w, n in zip(walls[k], walls["none"])]
                line += f", {statistics.median(more):.1f} ms a run more than without"
            print(line)

if __name__ == "__main__":
    main()
