#!/usr/bin/env python3
"""Soak test of `swarm` (not CI): many runs under random faults, and what
they left behind.

    scripts/soak.py [--runs 1000] [--seed S] [--binary target/release/swarm]
                    [--budget-s SECONDS] [--long-campaign RUNS] [--work DIR]

Each of --runs iterations is either a `swarm run` (N from 5 to 300, either
clock mode) or, one in ten (--campaign-share), a small campaign. While a run goes, 0 to 3
faults hit it at random moments: SIGKILL, or SIGSTOP and a later SIGCONT,
of a robot, the world, the radar or the orchestrator itself. A campaign is
SIGKILLed (or stopped, or loses a robot) part-way and resumed until it
finishes. At the end, it prints:

- hangs: a run or campaign still going past a generous deadline (then killed);
- orphans: processes of a run (found by its domain tag in /proc/*/cmdline)
  alive 5 s after `swarm` ended (then killed);
- leftovers: files or folders under /dev/shm (searched to depth 3) whose
  name holds the run's tag after it ended; a run whose orchestrator was
  SIGKILLed may leave its domain until the next `swarm` removes it, so
  those are only reported if they survive the next run;
- records: runs lost from, or recorded twice in, runs.jsonl after resumes;
- memory: the orchestrator's VmRSS over a long campaign (--long-campaign);
- a tally of (fault, exit code, message class).

Standard-library Python 3 only. Every process it signals is one of the
runs it started (found by that run's own tag), never by name.
"""

import argparse
import json
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict

SIGNALS = {"kill": signal.SIGKILL, "stop": signal.SIGSTOP}
ROLES = ("robot", "world", "radar", "orchestrator")


def base36(n):
    digits = "0123456789abcdefghijklmnopqrstuvwxyz"
    out = ""
    while True:
        out = digits[n % 36] + out
        n //= 36
        if n == 0:
            return out


def processes_with(tag):
    """(pid, role, cmdline) of live processes whose command line names the tag."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                args = f.read().split(b"\0")
            with open(f"/proc/{entry}/stat") as f:
                state = f.read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state == "Z":
            continue
        words = [a.decode(errors="replace") for a in args if a]
        line = " ".join(words)
        if not any(has_tag(w, tag) for w in words):
            continue
        role = os.path.basename(words[0]) if words else "?"
        found.append((int(entry), role, line))
    return found


def has_tag(name, tag):
    """Whether a domain prefix, file or folder name holds `tag` as a part."""
    return tag in re.split(r"[_/]", name)


def leftovers_of(tag, root="/dev/shm", depth=3):
    found = []

    def walk(path, level):
        try:
            entries = list(os.scandir(path))
        except OSError:
            return
        for e in entries:
            if has_tag(e.name, tag):
                found.append(e.path)
            elif level < depth and e.is_dir(follow_symlinks=False):
                walk(e.path, level + 1)

    walk(root, 1)
    return found


def role_of(cmdline_role):
    for role in ("robot-agent", "world-server", "radar-emulator"):
        if cmdline_role.startswith(role):
            return role.split("-")[0]
    return None


def vm_rss_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def message_class(stderr_text):
    """The kind of the orchestrator's last message, numbers and paths blurred."""
    lines = [l for l in stderr_text.splitlines() if l.startswith("swarm")]
    if not lines:
        return "-"
    text = lines[-1]
    text = re.sub(r"(?<![\w.])/[^\s:,;)]+", "PATH", text)
    text = re.sub(r"\d+(\.\d+)?", "N", text)
    return text[:90]


def kill_all(tag):
    """SIGCONT then SIGKILL every process of the tag (ours: the tag is unique)."""
    for pid, _, _ in processes_with(tag):
        for sig in (signal.SIGCONT, signal.SIGKILL):
            try:
                os.kill(pid, sig)
            except OSError:
                pass


class Soak:
    def __init__(self, args):
        self.args = args
        self.rng = random.Random(args.seed)
        self.work = args.work or tempfile.mkdtemp(prefix="swarm-soak-")
        self.tally = Counter()
        self.hangs = []
        self.orphans = []
        self.leftovers = []
        self.records = []
        self.pending_leftovers = []  # (tag, iteration) of orchestrator-killed runs
        self.count = 0
        self.session = base36(os.getpid() % 36**3)

    def tag(self):
        self.count += 1
        return f"sk{self.session}{base36(self.count)}"[:10]

    # --- one run ---------------------------------------------------------
    def scenario_args(self):
        n = int(round(5 * (60 ** self.rng.random())))  # 5..300, mostly small
        realtime = self.rng.random() < 0.5
        max_time = self.rng.choice([30, 60, 120])
        sets = [f"robots={n}", f"max_time_s={max_time}", f"seed={self.rng.randrange(1 << 31)}"]
        expected = 1.0 + n * 0.004 + max_time * (0.0002 + n * 0.00002)
        if realtime:
            period_s = max(0.002, 3 * (50 + 15 * n) * 1e-6)
            sets += ["clock.mode=realtime", f"clock.time_scale={1.0 / period_s:.3f}"]
            expected += max_time * period_s
        return n, realtime, sets, expected

    def faults(self):
        out = []
        for _ in range(self.rng.choice([0, 1, 1, 2, 3])):
            out.append({
                "role": self.rng.choice(ROLES),
                "action": self.rng.choice(["kill", "stop"]),
                "after_s": self.rng.uniform(0.0, 2.0),
                "stop_s": self.rng.choice([0.2, 0.5, 1.5, 3.0, 3.0, 15.0]),
            })
        return sorted(out, key=lambda f: f["after_s"])

    def strike(self, fault, tag, orchestrator, stopped):
        if fault["role"] == "orchestrator":
            pid = orchestrator.pid
        else:
            pids = [p for p, role, _ in processes_with(tag) if role_of(role) == fault["role"]]
            if not pids:
                return False
            pid = self.rng.choice(pids)
        try:
            os.kill(pid, SIGNALS[fault["action"]])
        except OSError:
            return False
        if fault["action"] == "stop":
            stopped.append((time.monotonic() + fault["stop_s"], pid))
        return True

    def one_run(self, i):
        tag = self.tag()
        n, realtime, sets, expected = self.scenario_args()
        faults = self.faults()
        deadline_s = 60 + 3 * expected + sum(f["stop_s"] for f in faults)
        argv = [self.args.binary, "run", "--json", "--domain-tag", tag]
        for s in sets:
            argv += ["--set", s]
        err_path = os.path.join(self.work, f"{tag}.stderr")
        with open(err_path, "wb") as err:
            started = time.monotonic()
            proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=err, stdin=subprocess.DEVNULL)
            struck, stopped, hung = [], [], False
            pending = list(faults)
            while proc.poll() is None:
                now = time.monotonic()
                elapsed = now - started
                while pending and elapsed >= pending[0]["after_s"]:
                    f = pending.pop(0)
                    if self.strike(f, tag, proc, stopped):
                        struck.append(f"{f['action']} {f['role']}")
                for due, pid in [s for s in stopped if s[0] <= now]:
                    stopped.remove((due, pid))
                    try:
                        os.kill(pid, signal.SIGCONT)
                    except OSError:
                        pass
                if elapsed > deadline_s:
                    hung = True
                    self.hangs.append(f"run {tag} (N={n}, {'realtime' if realtime else 'lockstep'}, {struck}) past {deadline_s:.0f} s")
                    for _, pid in stopped:
                        try:
                            os.kill(pid, signal.SIGCONT)
                        except OSError:
                            pass
                    proc.kill()
                    kill_all(tag)
                    break
                time.sleep(0.02)
            proc.wait()
            for _, pid in stopped:
                try:
                    os.kill(pid, signal.SIGCONT)
                except OSError:
                    pass
        with open(err_path, errors="replace") as f:
            stderr_text = f.read()
        os.unlink(err_path)
        code = proc.returncode
        fault_key = ", ".join(sorted(set(struck))) or "none"
        self.tally[(fault_key, "hang" if hung else code, message_class(stderr_text))] += 1
        self.check_after(tag, f"run {tag} (N={n}, faults: {fault_key})",
                         orchestrator_killed="kill orchestrator" in struck or hung)
        return f"run N={n:3} {'rt' if realtime else 'ls'} exit {code:4} faults: {fault_key}"

    def check_after(self, tag, what, orchestrator_killed):
        """Orphans and leftovers of a finished run (and of earlier killed ones)."""
        deadline = time.monotonic() + 5
        left = processes_with(tag)
        while left and time.monotonic() < deadline:
            time.sleep(0.1)
            left = processes_with(tag)
        if left:
            self.orphans.append(f"{what}: {[(p, line[:80]) for p, _, line in left]}")
            kill_all(tag)
        # Earlier runs whose orchestrator was killed: the run just ended
        # (a `swarm` process) should have removed their domains.
        pending, self.pending_leftovers = self.pending_leftovers, []
        for old_tag, old_what in pending:
            if old_tag == tag and orchestrator_killed:
                # A resume of the same campaign, killed again: still its to remove.
                self.pending_leftovers.append((old_tag, old_what))
                continue
            files = leftovers_of(old_tag)
            if files:
                self.leftovers.append(f"{old_what}: survived the next run: {files[:3]}")
        files = leftovers_of(tag)
        if files:
            if orchestrator_killed:
                if (tag, what) not in self.pending_leftovers:
                    self.pending_leftovers.append((tag, what))
            else:
                self.leftovers.append(f"{what}: {files[:3]}")

    # --- campaigns -------------------------------------------------------
    def campaign_file(self, runs, realtime):
        clock = '[base.clock]\nmode = "realtime"\ntime_scale = 100.0\n' if realtime else ""
        path = os.path.join(self.work, f"soak-{self.count}.toml")
        with open(path, "w") as f:
            f.write(f'name = "soak"\nruns = {runs}\nseed = {self.rng.randrange(1 << 31)}\n'
                    f'[base]\nmax_time_s = 60.0\n{clock}'
                    '[grid]\n"controller.kind" = ["P", "R"]\nrobots = [5, 8]\n')
        return path

    def run_campaign(self, path, out, resume, fault, deadline_s, rss):
        """One campaign process; returns (exit code, stderr, tag, struck, hung)."""
        argv = [self.args.binary, "campaign", path, "--out", out, "--jobs", "2"]
        if resume:
            argv.append("--resume")
        err_path = out + (".resume" if resume else "") + ".stderr"
        with open(err_path, "wb") as err:
            proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=err, stdin=subprocess.DEVNULL)
        started, tag, struck, stopped, hung = time.monotonic(), None, None, [], False
        last_sample = 0.0
        while proc.poll() is None:
            now = time.monotonic()
            if tag is None:
                with open(err_path, errors="replace") as f:
                    m = re.search(r"domain tag (\w+)", f.read())
                tag = m.group(1) if m else None
            if rss is not None and now - last_sample >= 0.5:
                kib = vm_rss_kib(proc.pid)
                if kib is not None:
                    rss.append((now - started, kib))
                last_sample = now
            if fault and struck is None and now - started >= fault["after_s"] and tag:
                if self.strike(fault, tag, proc, stopped):
                    struck = f"{fault['action']} {fault['role']}"
                else:
                    struck = ""
            for due, pid in [s for s in stopped if s[0] <= now]:
                stopped.remove((due, pid))
                try:
                    os.kill(pid, signal.SIGCONT)
                except OSError:
                    pass
            if now - started > deadline_s:
                hung = True
                proc.kill()
                if tag:
                    kill_all(tag)
                break
            time.sleep(0.05)
        proc.wait()
        for _, pid in stopped:
            try:
                os.kill(pid, signal.SIGCONT)
            except OSError:
                pass
        with open(err_path, errors="replace") as f:
            text = f.read()
        os.unlink(err_path)
        if tag is None:
            m = re.search(r"domain tag (\w+)", text)
            tag = m.group(1) if m else None
        return proc.returncode, text, tag, struck or "", hung

    def check_records(self, out, cells, runs, what):
        keys = Counter()
        torn = 0
        try:
            with open(os.path.join(out, "runs.jsonl")) as f:
                for line in f:
                    try:
                        r = json.loads(line)
                        keys[(r["cell_index"], r["run"])] += 1
                    except (ValueError, KeyError):
                        torn += 1
        except OSError as e:
            self.records.append(f"{what}: no runs.jsonl: {e}")
            return
        expected = {(c, j) for c in range(cells) for j in range(runs)}
        lost = sorted(expected - set(keys))
        twice = sorted(k for k, n in keys.items() if n > 1)
        if lost or twice or torn:
            self.records.append(f"{what}: lost {lost[:5]} ({len(lost)}), twice {twice[:5]} ({len(twice)}), bad lines {torn}")

    def one_campaign(self, i):
        self.count += 1  # names its file and folder
        runs = self.rng.randrange(5, 21)
        realtime = self.rng.random() < 0.3
        path = self.campaign_file(runs, realtime)
        out = os.path.join(self.work, f"campaign-{self.count}")
        fault = {
            "role": self.rng.choice(["orchestrator", "orchestrator", "robot", "world"]),
            "action": self.rng.choice(["kill", "kill", "stop"]),
            "after_s": self.rng.uniform(0.3, 3.0),
            "stop_s": self.rng.choice([0.5, 3.0]),
        }
        deadline = 120 + runs * 4 * 3.0
        outcomes = []
        resume = False
        for attempt in range(4):
            code, text, tag, struck, hung = self.run_campaign(
                path, out, resume, fault if attempt < 2 else None, deadline, None)
            key = f"campaign{' resume' if resume else ''}: {struck or 'none'}"
            self.tally[(key, "hang" if hung else code, message_class(text))] += 1
            outcomes.append(f"{'hang' if hung else code}")
            if hung:
                self.hangs.append(f"campaign {out} ({key}) past {deadline:.0f} s")
            if tag:
                self.check_after(tag, f"campaign {out} ({key})",
                                 orchestrator_killed=struck == "kill orchestrator" or hung)
            if code == 0 and not hung:
                break
            resume = True
        self.check_records(out, 4, runs, f"campaign {out}")
        return f"campaign J={runs:2} {'rt' if realtime else 'ls'} exits {' → '.join(outcomes)} fault: {fault['action']} {fault['role']}"

    def long_campaign(self, runs):
        self.count += 1
        path = self.campaign_file(runs, False)
        out = os.path.join(self.work, "long-campaign")
        rss = []
        code, text, tag, _, hung = self.run_campaign(path, out, False, None, 600 + runs * 2.0, rss)
        self.tally[("long campaign", "hang" if hung else code, message_class(text))] += 1
        if tag:
            self.check_after(tag, "long campaign", orchestrator_killed=hung)
        self.check_records(out, 4, runs, "long campaign")
        return rss

    # --- the whole soak --------------------------------------------------
    def main(self):
        a = self.args
        began = time.monotonic()
        print(f"soak: {a.runs} iterations, seed {a.seed}, binary {a.binary}, work {self.work}", flush=True)
        done = 0
        for i in range(a.runs):
            if a.budget_s and time.monotonic() - began > a.budget_s:
                print(f"soak: time budget of {a.budget_s} s spent after {done} iterations", flush=True)
                break
            campaign = self.rng.random() < a.campaign_share
            line = self.one_campaign(i) if campaign else self.one_run(i)
            done += 1
            print(f"[{i + 1}/{a.runs}] {line}", flush=True)
        rss = self.long_campaign(a.long_campaign) if a.long_campaign else []
        self.report(done, time.monotonic() - began, rss)
        problems = self.hangs or self.orphans or self.leftovers or self.records
        return 1 if problems else 0

    def report(self, done, spent, rss):
        print(f"\n== soak: {done} iterations in {spent:.0f} s ==")
        for title, items in (("hangs", self.hangs), ("orphans", self.orphans),
                             ("leftovers", self.leftovers), ("records lost or twice", self.records)):
            print(f"{title}: {len(items)}")
            for item in items[:20]:
                print(f"  {item}")
        for tag, what in self.pending_leftovers:
            files = leftovers_of(tag)
            if files:
                print(f"  (not yet removed by a later run: {what}: {files[:3]})")
        if rss:
            kib = [k for _, k in rss]
            print(f"orchestrator VmRSS over the long campaign ({len(kib)} samples, {rss[-1][0]:.0f} s): "
                  f"first {kib[0]} KiB, median {sorted(kib)[len(kib) // 2]} KiB, max {max(kib)} KiB, last {kib[-1]} KiB")
        print("tally (fault | exit | message class):")
        width = max((len(k[0]) for k in self.tally), default=10)
        for (fault, code, cls), count in sorted(self.tally.items(), key=lambda kv: (-kv[1], str(kv[0]))):
            print(f"  {count:5}  {fault:<{width}} | {code!s:>4} | {cls}")


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=1000, help="iterations (runs or campaigns), default 1000")
    p.add_argument("--seed", type=int, default=int(time.time()), help="seed of every random choice (default: the time)")
    p.add_argument("--binary", default="target/release/swarm", help="the swarm binary (default target/release/swarm)")
    p.add_argument("--budget-s", type=float, default=0, help="start no iteration after this many seconds (0: no budget)")
    p.add_argument("--long-campaign", type=int, default=200, metavar="RUNS",
                   help="runs per cell of the final long campaign whose VmRSS is sampled (4 cells; 0: skip)")
    p.add_argument("--campaign-share", type=float, default=0.1,
                   help="the share of iterations that are campaigns (default 0.1)")
    p.add_argument("--work", help="folder for campaigns and logs (default: a new temporary folder)")
    args = p.parse_args()
    if not os.access(args.binary, os.X_OK):
        p.error(f"--binary {args.binary}: not an executable file (build it: cargo build --release)")
    if args.runs < 0 or args.long_campaign < 0:
        p.error("--runs and --long-campaign must be 0 or more")
    args.binary = os.path.abspath(args.binary)
    return args


if __name__ == "__main__":
    sys.exit(Soak(parse_args()).main())
