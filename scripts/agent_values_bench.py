#!/usr/bin/env python3
"""The cost of an agent's own values (BENCHMARKS.md "Agent values"): N = 30
lockstep runs of [P] where every robot but the anchor is a Python agent
that logs 0, 1 or 16 values a tick (`context.log`), one kind right after
the other on the same machine, with `--out` (so that agent_values.csv is
written as a run's would be).

Prints, per kind, the median over repeats of: the tick (median interval
between ticks); each agent's wake-to-command time (SWARM_AGENT_TIMES, p50
and p99 over the robot-ticks of every agent but the anchor: it includes
deciding, logging and publishing the values, and sending the command); the
rows of agent_values.csv; and each as a ratio to the agents that log
nothing, with the cost of one value (the wake-to-command difference over
the values a tick).

    python3 scripts/agent_values_bench.py --python .venv/bin/python3 [--ticks 500] [--repeats 5]
"""

import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
KINDS = (0, 1, 16)

AGENT = """
import sys
from swarm_agent import controllers, run_agent

VALUES = int(sys.argv[1])
NAMES = [f"v{i}" for i in range(VALUES)]

def decide(detections, range_km, context):
    command = controllers.p(detections, range_km, context)
    for i, name in enumerate(NAMES):
        context.log(name, range_km + i)
    return command

run_agent(decide, sys.argv[2:])
"""


def scenario(robots, ticks, python, agent, values):
    # A rendezvous threshold no run meets, so every run lasts `ticks`.
    s = f"robots = {robots}\nmax_time_s = {float(ticks)}\nrendezvous_km = 0.000001\n"
    for i in range(2, robots + 1):
        s += f'[[agent]]\nid = {i}\ncommand = ["{python}", "{agent}", "{values}"]\n'
    return s


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


def one_run(swarm, folder, text, robots):
    folder.mkdir(parents=True)
    file = folder / "scenario.toml"
    file.write_text(text)
    out = folder / "out"
    times = folder / "times"
    times.mkdir()
    subprocess.run(
        [swarm, "run", str(file), "--out", str(out), "--json"],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "SWARM_AGENT_TIMES": str(times)},
    )
    wake = []
    for i in range(2, robots + 1):
        # The first tick pays for start-up (imports, first pages): left out.
        wake += [int(line) / 1000.0 for line in (times / f"{i}.txt").read_text().split()][1:]
    with open(out / "timing.csv") as f:
        due = [float(row["due_ms"]) for row in csv.DictReader(f)]
    intervals = [b - a for a, b in zip(due[1:], due[2:])]
    with open(out / "agent_values.csv") as f:
        rows = sum(1 for _ in f) - 1
    return (
        statistics.median(intervals) * 1000.0,
        percentile(wake, 0.5),
        percentile(wake, 0.99),
        rows,
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--python", required=True, help="a python3 that has the swarm_agent package")
    parser.add_argument("--swarm", default=str(REPO / "target/release/swarm"))
    parser.add_argument("--robots", type=int, default=30)
    parser.add_argument("--ticks", type=int, default=500)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    python = str(Path(args.python).absolute())
    results = {k: [] for k in KINDS}
    with tempfile.TemporaryDirectory() as tmp:
        agent = Path(tmp) / "logging_agent.py"
        agent.write_text(AGENT)
        for r in range(args.repeats):
            # Alternated, so that every kind sees the same machine.
            for k in KINDS:
                text = scenario(args.robots, args.ticks, python, agent, k)
                results[k].append(one_run(args.swarm, Path(tmp) / f"v{k}-{r}", text, args.robots))
    print(
        f"N = {args.robots}, {args.ticks} ticks, [P] in Python for robots 2-{args.robots}, lockstep, --out; "
        f"medians of {args.repeats} runs"
    )
    print("| values a tick | tick µs | wake to command p50 µs | p99 µs | agent_values.csv rows | tick / none | p50 / none |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    med = {k: [statistics.median(col) for col in zip(*rows)] for k, rows in results.items()}
    base = med[0]
    for k in KINDS:
        m = med[k]
        print(
            f"| {k} | {m[0]:.0f} | {m[1]:.0f} | {m[2]:.0f} | {m[3]:.0f} | "
            f"{m[0] / base[0]:.2f}x | {m[1] / base[1]:.2f}x |"
        )
    per_value = (med[16][1] - med[0][1]) / 16
    first = med[1][1] - med[0][1]
    print(f"\none value costs an agent {first:.1f} µs a tick (the publisher's sample included);")
    print(f"each of 16 costs {per_value:.1f} µs (wake to command, p50)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
