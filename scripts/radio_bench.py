#!/usr/bin/env python3
"""What the radio costs (BENCHMARKS.md, "The radio").

1. A whole lockstep tick at each N: every robot the chatter agent
   (examples/rust/chatter.rs: a message of `radio.max_bytes` every tick,
   still), every radar at 10 km, with `[radio]` (the default: 128 bytes,
   the radar's range) and without it (the same agent, its sends refused),
   alternated R times; the median tick of each and their ratio.
2. The medium's memory at the largest N: the most bytes the run's files
   held in /dev/shm, sampled while it ran, with and without the radio, and
   the radar's peak resident memory (VmHWM).
3. Realtime at 100 Hz (dt 1 s, time_scale 100) at N = 100 with and
   without the radio: ticks missed, commands late, command latency
   quantiles.

    cargo build --release --example chatter-agent -p swarm-agent
    python3 scripts/radio_bench.py --swarm target/release/swarm [--robots 20,100,1000]
"""

import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

RADAR_10_KM = ["radar.initial_range_km=10", "controller.kind=R"]


def scenario(folder, robots, chatter):
    path = os.path.join(folder, f"chatter-{robots}.toml")
    with open(path, "w") as f:
        f.write(f'robots = {robots}\n[[agent]]\nrobots = ["1-{robots}"]\ncommand = ["{chatter}"]\n')
    return path


def run(swarm, file, sets, out, watch=None):
    args = [swarm, "run", file, "--json", "--out", out]
    for s in sets:
        args += ["--set", s]
    # Into files, not pipes: a large run's summary fills a pipe that the
    # sampling loop below does not read.
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(args, stdout=out, stderr=err, text=True)
        peak = {"shm": 0, "radar_kb": 0}
        while proc.poll() is None:
            if watch:
                peak["shm"] = max(peak["shm"], shm_bytes())
                peak["radar_kb"] = max(peak["radar_kb"], radar_hwm_kb())
            time.sleep(0.02)
        out.seek(0)
        err.seek(0)
        if proc.returncode != 0:
            raise SystemExit(f"swarm run failed ({proc.returncode}): {err.read()}")
        return json.loads(out.read()), peak


def shm_bytes():
    total = 0
    for name in os.listdir("/dev/shm"):
        if name.startswith("iox2_sw"):
            try:
                total += os.stat(os.path.join("/dev/shm", name)).st_blocks * 512
            except OSError:
                pass
    return total


def radar_hwm_kb():
    best = 0
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().split(b"\0")
            if not any(c.endswith(b"radar-emulator") for c in cmd[:1]):
                continue
            with open(f"/proc/{pid}/status") as f:
                for line in f:
                    if line.startswith("VmHWM:"):
                        best = max(best, int(line.split()[1]))
        except OSError:
            pass
    return best


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--swarm", default="target/release/swarm")
    p.add_argument("--chatter", default="target/release/examples/chatter-agent")
    p.add_argument("--robots", default="20,100,1000")
    p.add_argument("--ticks", type=int, default=60, help="T, ticks per lockstep run")
    p.add_argument("--repeats", type=int, default=3, help="R")
    p.add_argument("--realtime-ticks", type=int, default=1000)
    a = p.parse_args()
    chatter = os.path.abspath(a.chatter)
    sizes = [int(n) for n in a.robots.split(",")]
    with tempfile.TemporaryDirectory(prefix="swarm-radio-bench-") as folder:
        print(f"1. lockstep tick, T = {a.ticks}, {a.repeats} repeats, medians (ms)")
        print(f"{'N':>5} | {'no radio':>9} | {'radio':>9} | radio / none | messages heard a tick")
        for robots in sizes:
            file = scenario(folder, robots, chatter)
            sets = RADAR_10_KM + [f"max_time_s={a.ticks}"]
            walls = {"none": [], "radio": []}
            heard = 0
            for r in range(a.repeats):
                for case in walls:
                    extra = ["radio.max_bytes=128"] if case == "radio" else []
                    s, _ = run(a.swarm, file, sets + extra, f"{folder}/{case}-{robots}-{r}")
                    walls[case].append(s["wall_s"] / s["ticks"] * 1e3)
                    if case == "radio":
                        heard = s["radio"]["messages"]["heard"] / s["ticks"]
            m = {k: statistics.median(v) for k, v in walls.items()}
            print(f"{robots:>5} | {m['none']:>9.3f} | {m['radio']:>9.3f} | {m['radio'] / m['none']:>12.2f} | {heard:.0f}")
        big = max(sizes)
        file = scenario(folder, big, chatter)
        print(f"\n2. memory at N = {big} (T = {a.ticks}): peak /dev/shm of the run, radar VmHWM")
        for case in ["none", "radio"]:
            extra = ["radio.max_bytes=128"] if case == "radio" else []
            _, peak = run(a.swarm, file, RADAR_10_KM + [f"max_time_s={a.ticks}"] + extra,
                          f"{folder}/mem-{case}", watch=True)
            print(f"{case:>6}: /dev/shm {peak['shm'] / 2**20:.1f} MiB, radar {peak['radar_kb'] / 1024:.1f} MiB")
        print(f"\n3. realtime 100 Hz, N = 100, {a.realtime_ticks} ticks")
        file = scenario(folder, 100, chatter)
        for case in ["none", "radio"]:
            extra = ["radio.max_bytes=128"] if case == "radio" else []
            sets = RADAR_10_KM + ['clock.mode="realtime"', "clock.time_scale=100",
                                  f"max_time_s={a.realtime_ticks}"] + extra
            s, _ = run(a.swarm, file, sets, f"{folder}/rt-{case}")
            t = s["timing"]
            q = t["command_latency_us"]
            print(f"{case:>6}: missed {t['missed']}, late {t['late']}, overruns {t['overruns']}, "
                  f"latency µs {json.dumps(q)}")


if __name__ == "__main__":
    main()
