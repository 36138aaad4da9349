#!/usr/bin/env python3
"""Robots on other hosts, measured on one machine (BENCHMARKS.md, "Robots
on other hosts").

Starts K `swarm host` daemons on 127.0.0.1 (K = 1, 2), splits N robots
evenly between home and them, and runs `swarm run` in lockstep for T ticks
of static robots (no controller work: the IPC and the bridge are what is
measured), R times each. Prints per (N, remote hosts): the median tick, the
median start-up, each host's tick traffic (messages and bytes per tick,
each way) and its daemon's CPU per tick (the bridge) and its robots'. Then a
realtime run at 100 Hz with half the robots on a host (latency and misses by
machine), and the largest N tried across two machines.

    python3 scripts/hosts_bench.py --swarm target/release/swarm
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading

TOKEN = "hosts-bench-" + os.urandom(8).hex()
CLK = os.sysconf("SC_CLK_TCK")


class Daemon:
    def __init__(self, swarm, tag):
        env = dict(os.environ, SWARM_HOST_TOKEN=TOKEN)
        self.proc = subprocess.Popen(
            [swarm, "host", "--listen", "127.0.0.1:0", "--domain-tag", tag],
            stderr=subprocess.PIPE, text=True, env=env)
        self.lines = []
        self.address = None
        ready = threading.Event()

        def read():
            for line in self.proc.stderr:
                self.lines.append(line.rstrip("\n"))
                m = re.match(r"swarm host: listening on (\S+)", line)
                if m:
                    self.address = m.group(1)
                    ready.set()
        threading.Thread(target=read, daemon=True).start()
        if not ready.wait(20):
            sys.exit("swarm host did not start: " + "\n".join(self.lines))

    def cpu(self):
        """(own, its reaped children's) CPU seconds."""
        fields = open(f"/proc/{self.proc.pid}/stat").read().rsplit(")", 1)[1].split()
        utime, stime, cutime, cstime = (int(f) for f in fields[11:15])
        return (utime + stime) / CLK, (cutime + cstime) / CLK

    def stop(self):
        self.proc.terminate()
        self.proc.wait()


def scenario(n, ticks, daemons, extra=""):
    text = f"robots = {n}\nmax_time_s = {ticks}\n[controller]\nkind = \"static\"\n{extra}\n"
    parts = len(daemons) + 1
    size = n // parts
    for k, d in enumerate(daemons, start=1):
        first = k * size + 1
        last = n if k == parts - 1 else (k + 1) * size
        text += (f"[[host]]\nname = \"h{k}\"\naddress = \"{d.address}\"\n"
                 f"robots = [\"{first}-{last}\"]\n")
    f = tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False)
    f.write(text)
    f.close()
    return f.name


def run(swarm, file):
    env = dict(os.environ, SWARM_HOST_TOKEN=TOKEN)
    p = subprocess.run([swarm, "run", file, "--json", "--no-pin"],
                       capture_output=True, text=True, env=env)
    os.unlink(file)
    if p.returncode != 0:
        return None, [l[:200] for l in p.stderr.strip().splitlines()[-1:]]
    return json.loads(p.stdout), None


TRAFFIC = re.compile(r"detections in: (\d+) messages, (\d+) B each on average; "
                     r"commands out: (\d+) messages, (\d+) B each on average")


def lockstep(swarm, n, remote, ticks, repeats, daemons):
    used = daemons[:remote]
    rows = []
    for _ in range(repeats):
        before = [d.cpu() for d in used]
        seen = [len(d.lines) for d in used]
        s, err = run(swarm, scenario(n, ticks, used))
        if s is None:
            return f"N={n} remote={remote}: failed: {err}"
        # The daemon says what its run carried once it ended it.
        for d, k in zip(used, seen):
            for _ in range(200):
                if any(" ended: " in l for l in d.lines[k:]):
                    break
                threading.Event().wait(0.05)
        after = [d.cpu() for d in used]
        traffic = []
        for d, k in zip(used, seen):
            m = next((TRAFFIC.search(l) for l in d.lines[k:] if TRAFFIC.search(l)), None)
            traffic.append(tuple(int(g) for g in m.groups()) if m else None)
        rows.append((s["wall_s"] / s["ticks"] * 1e6, s["startup_s"], before, after, traffic, s["ticks"]))
    tick = statistics.median(r[0] for r in rows)
    start = statistics.median(r[1] for r in rows)
    line = f"N={n:5} remote hosts={remote}: tick {tick:8.0f} µs (median of {repeats}), start-up {start:5.2f} s"
    for h in range(remote):
        _, _, before, after, traffic, t = rows[-1]
        own = (after[h][0] - before[h][0]) / t * 1e6
        kids = (after[h][1] - before[h][1]) / t * 1e6
        tr = traffic[h]
        if tr:
            line += (f"\n    h{h + 1}: down {tr[0] / t:.2f} msg/tick x {tr[1]} B, up {tr[2] / t:.2f} msg/tick x {tr[3]} B;"
                     f" daemon CPU {own:.0f} µs/tick, its robots {kids:.0f} µs/tick")
    return line


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--swarm", default="target/release/swarm")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ticks", type=int, default=300)
    args = ap.parse_args()
    daemons = [Daemon(args.swarm, f"hbench{k}") for k in (1, 2)]
    try:
        print(f"# {os.uname().nodename}, {os.cpu_count()} cores; static robots, lockstep, --no-pin")
        for n, ticks in ((20, args.ticks), (100, args.ticks), (1000, max(args.ticks // 6, 20))):
            for remote in (0, 1, 2):
                print(lockstep(args.swarm, n, remote, ticks, args.repeats, daemons), flush=True)
        print("# realtime, 100 Hz (time_scale 100), N = 20, robots 11-20 on one host")
        s, err = run(args.swarm, scenario(20, 300, daemons[:1],
                                          "[clock]\nmode = \"realtime\"\ntime_scale = 100"))
        if s is None:
            print("failed:", err)
        else:
            for h in s["timing"]["hosts"]:
                q = h["latency_us"]
                print(f"  {h['host']:5} {h['robots']} robots: latency p50 {q['p50']} µs, p99 {q['p99']} µs,"
                      f" max {q['max']} µs; {h['late']} late, {h['missed']} missed")
        print("# the largest N tried across two machines (home and one host), 20 ticks")
        for n in (1000, 1200):
            s, err = run(args.swarm, scenario(n, 20, daemons[:1]))
            print(f"  N={n}: " + ("ran" if s else f"refused or failed: {err}"), flush=True)
    finally:
        for d in daemons:
            d.stop()


if __name__ == "__main__":
    main()
