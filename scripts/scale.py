#!/usr/bin/env python3
"""One large run measured from outside: start-up, tick, stop, memory.

    scripts/scale.py N [--ticks 300] [--swarm target/release/swarm] [-- SWARM-RUN-ARGS...]

Runs `swarm run --set robots=N` for exactly --ticks ticks (an unreachable
rendezvous threshold), sampling every 0.5 s the orchestrator's resident
memory and the proportional set size (PSS) of every process of the run,
and prints one Markdown row: the median and p99 tick (from timing.csv),
start-up (the summary's), stop (from the last tick to swarm's exit),
median robot PSS, the run's total PSS and the orchestrator's RSS at the
first and last sample of the ticking. Figures for BENCHMARKS.md.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def kb(path, field):
    try:
        with open(path) as f:
            for line in f:
                if line.startswith(field):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def run_processes(tag):
    """(pid, argv0) of every process whose command line names the domain tag."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            continue
        if any(tag.encode() in a for a in argv):
            found.append((int(pid), argv[0].decode(errors="replace")))
    return found


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("robots", type=int)
    ap.add_argument("--ticks", type=int, default=300)
    ap.add_argument("--swarm", default="target/release/swarm")
    ap.add_argument("rest", nargs="*")
    args = ap.parse_args()

    tag = f"scale{os.getpid() % 10000}"
    out = tempfile.mkdtemp(prefix="swarm-scale-")
    cmd = [args.swarm, "run", "--set", f"robots={args.robots}",
           "--set", f"max_time_s={args.ticks}", "--set", "rendezvous_km=1e-9",
           "--out", out, "--json", "--domain-tag", tag, *args.rest]
    began = time.monotonic()
    # The summary of a large run is larger than a pipe holds: to a file.
    result = open(os.path.join(out, "stdout.json"), "w+")
    proc = subprocess.Popen(cmd, stdout=result, stderr=subprocess.DEVNULL)
    samples = []  # (t, orchestrator RSS kB, robots' PSS kB list, total PSS kB)
    while proc.poll() is None:
        rss = kb(f"/proc/{proc.pid}/status", "VmRSS:")
        robots, total = [], 0
        for pid, argv0 in run_processes(tag):
            pss = kb(f"/proc/{pid}/smaps_rollup", "Pss:")
            if pss is None:
                continue
            total += pss
            if argv0 == "robot-agent":
                robots.append(pss)
        orchestrator_pss = kb(f"/proc/{proc.pid}/smaps_rollup", "Pss:") or 0
        samples.append((time.monotonic() - began, rss, robots, total + orchestrator_pss))
        time.sleep(0.5)
    ended = time.monotonic() - began
    result.seek(0)
    summary = json.loads(result.read())
    due = []
    with open(os.path.join(out, "timing.csv")) as f:
        next(f)
        for line in f:
            due.append(float(line.split(",")[1]))
    ticks_ms = sorted(b - a for a, b in zip(due, due[1:]))
    start, wall = summary["startup_s"], summary["wall_s"]
    ticking = [s for s in samples if start < s[0] < start + wall and len(s[2]) == args.robots]
    if not ticking:
        ticking = samples
    robots_pss = statistics.median(ticking[-1][2]) / 1024 if ticking[-1][2] else float("nan")
    print("| N | ticks | median tick ms | p99 tick ms | start-up s | stop s | "
          "robot PSS MiB (median) | run's PSS MiB | orchestrator RSS MiB, first → last tick sample |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    p99 = ticks_ms[min(len(ticks_ms) - 1, int(len(ticks_ms) * 0.99))]
    print(f"| {args.robots} | {summary['ticks']} | {statistics.median(ticks_ms):.2f} | {p99:.2f} | "
          f"{start:.2f} | {ended - start - wall:.2f} | {robots_pss:.2f} | "
          f"{max(s[3] for s in ticking) / 1024:.0f} | "
          f"{(ticking[0][1] or 0) / 1024:.0f} → {(ticking[-1][1] or 0) / 1024:.0f} |")
    subprocess.run(["rm", "-rf", out])


if __name__ == "__main__":
    sys.exit(main())
