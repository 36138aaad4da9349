#!/usr/bin/env python3
"""Steering, measured (BENCHMARKS.md, "Steering").

Starts a `swarm run` of N static robots (no controller work) with a long
horizon, finds its control socket (the run's own folder), and times requests
from the moment one is written to the socket until its answer, which the
run sends once the world has applied it at a tick boundary (the answer
names that tick): `pause` on a running run (the world's next boundary), then
`resume` on a held one, alternated R times. Lockstep runs go unpaced; the
realtime run ticks at 100 Hz. Then `swarm control TAG pause`/`resume` as a
user types them (a process each), for the command's own cost. Prints the
median and p99 of each, and the ticks a pause landed after it was asked.

    python3 scripts/steer_bench.py --swarm target/release/swarm
"""

import argparse
import glob
import json
import os
import socket
import statistics
import subprocess
import time


def quantile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


def start(swarm, tag, robots, realtime):
    sets = [f"robots={robots}", "max_time_s=100000", "controller.kind=static"]
    if realtime:
        # dt = 1 s at 100x: a tick every 10 ms.
        sets += ["clock.mode=realtime", "clock.time_scale=100"]
    args = [swarm, "run", "--domain-tag", tag, "--json"]
    for s in sets:
        args += ["--set", s]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    pattern = f"/dev/shm/swarm-{os.geteuid()}/*_{tag}/control.sock"
    deadline = time.time() + 60
    while time.time() < deadline:
        found = glob.glob(pattern)
        if found:
            return proc, found[0]
        time.sleep(0.02)
    proc.kill()
    raise SystemExit(f"no control socket for {tag}: {proc.stderr.read()}")


def ask(path, words):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(path)
    t0 = time.perf_counter()
    s.sendall((words + "\n").encode())
    line = s.makefile().readline()
    elapsed = time.perf_counter() - t0
    s.close()
    answer = json.loads(line)
    if not answer.get("ok"):
        raise SystemExit(f"{words}: {answer}")
    return elapsed * 1e3, answer


def measure(swarm, robots, realtime, rounds):
    tag = f"stb{os.getpid() % 10000}{robots}"[:10]
    proc, path = start(swarm, tag, robots, realtime)
    if not realtime:
        ask(path, "rate 0")  # already unpaced: a first request, answered
    time.sleep(1.0)
    pause, resume = [], []
    for _ in range(rounds):
        ms, _ = ask(path, "pause")
        pause.append(ms)
        time.sleep(0.02)
        ms, _ = ask(path, "resume")
        resume.append(ms)
        time.sleep(0.05)
    cli = []
    for words in ["pause", "resume"] * 5:
        t0 = time.perf_counter()
        subprocess.run([swarm, "control", tag, words], check=True, capture_output=True)
        cli.append((time.perf_counter() - t0) * 1e3)
    ask(path, "stop")
    out, err = proc.communicate(timeout=60)
    summary = json.loads(out)
    kind = "realtime 100 Hz" if realtime else "lockstep"
    assert len(summary["interventions"]) == 2 * rounds + 11 + (0 if realtime else 1)
    print(
        f"| {kind} | {robots} | "
        f"{statistics.median(pause):.2f} / {quantile(pause, 0.99):.2f} | "
        f"{statistics.median(resume):.2f} / {quantile(resume, 0.99):.2f} | "
        f"{statistics.median(cli):.1f} |",
        flush=True,
    )


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--swarm", default="target/release/swarm")
    p.add_argument("--rounds", type=int, default=40)
    a = p.parse_args()
    print("| clock | N | pause ms p50 / p99 | resume ms p50 / p99 | swarm control ms p50 |")
    print("|---|---|---|---|---|")
    for robots, realtime in [(20, False), (100, False), (1000, False), (20, True)]:
        measure(a.swarm, robots, realtime, a.rounds)


if __name__ == "__main__":
    main()
