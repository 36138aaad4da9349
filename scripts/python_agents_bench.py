#!/usr/bin/env python3
"""Python agents against robot-agent, one right after the other on the same
machine (BENCHMARKS.md "Python agents").

Ticks (the default): N = 10 lockstep runs of [P] where every robot but the
anchor is the Python agent, and the same runs in Rust. Prints, per kind,
the median over repeats of: the tick (median interval between ticks); each
agent's wake-to-command time (from the wake-up that brought its detections
to its command sent, measured inside the agent: SWARM_AGENT_TIMES, p50 and
p99 over the robot-ticks of every agent but the anchor); the command
latency the radar sees (its detections published to its command in, which
adds the waiting for a core); and the Python/Rust ratios.

    python3 scripts/python_agents_bench.py --python .venv/bin/python3 [--ticks 1000] [--repeats 5]

Start-up and leaving (--lifecycle): short runs of N = 30 (--robots), all
robot-agent or robots 2..N the Python agent, alternated. Prints, per kind,
the medians over repeats of the start-up (`startup_s` of the summary: the
processes started until every one is ready), the time after the run (the
whole `swarm run` less its start-up and its ticking: the processes told
to leave until all are reaped, and the summary), and the "did not leave in
time" warnings in all; for the Python agents also where a process's time
went (SWARM_AGENT_TIMES' phases: its birth to `run_agent`, the interpreter
and the imports; `run_agent` to ready, the connection; and the CPU of
each), and the Python/Rust ratio of the start-up.

    python3 scripts/python_agents_bench.py --python .venv/bin/python3 --lifecycle [--repeats 7]
"""

import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def scenario(robots, ticks, python):
    # A rendezvous threshold no run meets, so every run lasts `ticks`.
    s = f"robots = {robots}\nmax_time_s = {float(ticks)}\nrendezvous_km = 0.000001\n"
    # Written out one robot at a time: the form every swarm version reads.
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


def lifecycle_run(swarm, folder, text):
    """One run's (start-up s, after-the-run s, warnings, phases of each
    Python agent: {name: (monotonic s, cpu s)})."""
    folder.mkdir(parents=True)
    file = folder / "scenario.toml"
    file.write_text(text)
    times = folder / "times"
    times.mkdir()
    began = time.monotonic()
    out = subprocess.run(
        [swarm, "run", str(file), "--json"],
        capture_output=True,
        text=True,
        env={**os.environ, "SWARM_AGENT_TIMES": str(times)},
    )
    total = time.monotonic() - began
    if out.returncode != 0:
        sys.exit(f"swarm run {file} exited with status {out.returncode}:\n{out.stderr}")
    summary = json.loads(out.stdout)
    phases = []
    for path in times.glob("*.phases"):
        marks = {}
        for line in path.read_text().split("\n"):
            if line:
                name, at, cpu = line.split()
                marks[name] = (float(at), float(cpu))
        phases.append(marks)
    warnings = out.stderr.count("did not leave in time")
    after = total - summary["startup_s"] - summary["wall_s"]
    return summary["startup_s"], after, warnings, phases


def lifecycle(args):
    results = {"rust": [], "python": []}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            for kind in ("rust", "python"):
                # Five ticks: the run itself is not what is measured.
                text = scenario(args.robots, 5, args.python if kind == "python" else None)
                results[kind].append(lifecycle_run(args.swarm, Path(tmp) / f"{kind}{r}", text))
    print(f"N = {args.robots}, start-up and leaving; medians of {args.repeats} runs of each kind, alternated")
    print("| agents | start-up s | after the run s | \"did not leave in time\" |")
    print("|---|---:|---:|---:|")
    med = {}
    for kind, rows in results.items():
        med[kind] = [statistics.median(r[0] for r in rows), statistics.median(r[1] for r in rows)]
        name = "robot-agent (Rust)" if kind == "rust" else f"Python (robots 2–{args.robots})"
        print(f"| {name} | {med[kind][0]:.2f} | {med[kind][1]:.2f} | {sum(r[2] for r in rows)} |")
    print(f"| Python / Rust | {med['python'][0] / med['rust'][0]:.1f}x | {med['python'][1] / med['rust'][1]:.1f}x | |")
    agents = [p for r in results["python"] for p in r[3] if {"started", "imported", "ready"} <= p.keys()]
    if not agents:
        print("(no phases: this swarm_agent does not write SWARM_AGENT_TIMES' phases)")
        return 0

    def median_ms(f):
        return statistics.median(f(p) for p in agents) * 1000.0

    births = statistics.median(
        max(p["started"][0] for p in r[3]) - min(p["started"][0] for p in r[3]) for r in results["python"]
    )
    print()
    print(f"A Python agent's start-up, medians over {len(agents)} agent starts:")
    print("| step | wall ms | CPU ms |")
    print("|---|---:|---:|")
    print(f"| birth to run_agent (the interpreter, the imports) | {median_ms(lambda p: p['imported'][0] - p['started'][0]):.0f} | {median_ms(lambda p: p['imported'][1]):.0f} |")
    print(f"| run_agent to ready (node, ports, ready) | {median_ms(lambda p: p['ready'][0] - p['imported'][0]):.0f} | {median_ms(lambda p: p['ready'][1] - p['imported'][1]):.0f} |")
    print(f"The {args.robots - 1} agents were born over {births:.2f} s (median of the runs).")
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--python", required=True, help="a python3 that has the swarm_agent package")
    parser.add_argument("--swarm", default=str(REPO / "target/release/swarm"))
    parser.add_argument("--robots", type=int, help="N (10 for the ticks, 30 for --lifecycle)")
    parser.add_argument("--ticks", type=int, default=1000)
    parser.add_argument("--repeats", type=int, help="runs of each kind (5 for the ticks, 7 for --lifecycle)")
    parser.add_argument("--lifecycle", action="store_true", help="measure start-up and leaving instead of ticks")
    args = parser.parse_args()
    # An agent's relative program is taken from its scenario's folder.
    if "/" in args.python:
        args.python = os.path.abspath(args.python)
    if args.lifecycle:
        args.robots = args.robots or 30
        args.repeats = args.repeats or 7
        return lifecycle(args)
    args.robots = args.robots or 10
    args.repeats = args.repeats or 5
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
