#!/usr/bin/env python3
"""Python agents against robot-agent, one right after the other on the same
machine (BENCHMARKS.md "Python agents"): N = 10 lockstep runs of [P] where
every robot but the anchor is the Python agent, and the same runs in Rust.

Prints, per kind, the median over repeats of: the tick (median interval
between ticks); each agent's wake-to-command time (from the wake-up that
brought its detections to its command sent, measured inside the agent:
SWARM_AGENT_TIMES, p50 and p99 over the robot-ticks of every agent but the
anchor); the command latency the radar sees (its detections published to
its command in, which adds the waiting for a core); and the Python/Rust
ratios.

    python3 scripts/python_agents_bench.py --python .venv/bin/python3 [--ticks 1000] [--repeats 5]
"""

import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def scenario(robots, ticks, python):
    # A rendezvous threshold no run meets, so every run lasts `ticks`.
    s = f"robots = {robots}\nmax_time_s = {float(ticks)}\nrendezvous_km = 0.000001\n"
    if python:
        agent = REPO / "examples/python/paper_p.py"
        for i in range(2, robots + 1):
            s += f'[[agent]]\nid = {i}\ncommand = [{json.dumps(python)}, {json.dumps(str(agent))}]\n'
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
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "timing.csv") as f:
        due = [float(row["due_ms"]) for row in csv.DictReader(f)]
    intervals = [b - a for a, b in zip(due[1:], due[2:])]
    latency = summary["timing"]["command_latency_us"]
    return (
        statistics.median(intervals) * 1000.0,
        percentile(wake, 0.5),
        percentile(wake, 0.99),
        latency["p50"],
        latency["p99"],
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--python", required=True, help="a python3 that has the swarm_agent package")
    parser.add_argument("--swarm", default=str(REPO / "target/release/swarm"))
    parser.add_argument("--robots", type=int, default=10)
    parser.add_argument("--ticks", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    results = {"rust": [], "python": []}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            # Alternated, so both kinds see the same machine.
            for kind in ("rust", "python"):
                text = scenario(args.robots, args.ticks, args.python if kind == "python" else None)
                results[kind].append(one_run(args.swarm, Path(tmp) / f"{kind}{r}", text, args.robots))
    print(f"N = {args.robots}, {args.ticks} ticks, [P], lockstep; medians of {args.repeats} runs")
    print("| agents | tick µs | wake to command p50 µs | p99 µs | command latency p50 µs | p99 µs |")
    print("|---|---:|---:|---:|---:|---:|")
    med = {}
    for kind, rows in results.items():
        med[kind] = [statistics.median(col) for col in zip(*rows)]
        name = "robot-agent (Rust)" if kind == "rust" else "Python (all but the anchor)"
        print("| " + name + " | " + " | ".join(f"{v:.0f}" for v in med[kind]) + " |")
    ratios = [p / r if r else float("nan") for p, r in zip(med["python"], med["rust"])]
    print("| Python / Rust | " + " | ".join(f"{x:.1f}x" for x in ratios) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
