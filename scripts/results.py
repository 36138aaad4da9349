#!/usr/bin/env python3
"""Regenerates RESULTS.md's tables and figures from the current binary, or
checks them against it.

Every table of the document sits in a block between two markers:

    <!-- results:NAME begin campaign=scenarios/table2.toml figures=docs/figures/table2 -->
    <!-- results:NAME end -->

and the begin marker says what makes it (paths relative to the document's
folder):

    campaign=FILE   the campaign's own table (its table.md), from
                    `swarm campaign FILE` with every core (its default --jobs)
    runs=J          ... with --runs J instead of the file's runs
    jobs=K          ... with --jobs K (a realtime study runs as it was designed)
    figures=DIR     ... and `swarm plot --campaign` draws its figures into DIR
    derive=NAME     a table computed by results_derived.py (tr-bound,
                    splits-energy, delay-missed, figure1)
    from=A,B        ... from the campaign folders of blocks A, B

Regenerating (the default) runs what each named block needs (all blocks
without names), writes the table between its markers with the date, the
commit, the machine and the command under it, and draws its figures; the
prose around the markers is never touched. The document is rewritten
after each block, whole or not at all, so an interruption loses no block
already made.

--check reruns the named blocks (all without names) and compares each cell
with the document, all but the wall-clock column m(Tc): lockstep runs are
deterministic, so every other cell must be equal. It writes nothing (no
figure either). A realtime block (a campaign whose clock is "realtime",
or a table derived from one) cannot be checked: its m(S), m(Tr), late and
missed depend on the machine and its load. Named, it is refused (exit 2);
without names it is skipped, saying so.

Exit codes: 0 done (check: every cell equal); 1 a check found cells that
differ (each named with both values); 2 bad input (an unknown block, a bad
marker, a realtime block to check, a Python older than 3.11); 3 a `swarm` command failed; 130 when
interrupted.
"""

import argparse
import contextlib
import ctypes
import datetime
import json
import os
import platform
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

if sys.version_info < (3, 11):
    print("results: needs Python 3.11 or newer (tomllib)", file=sys.stderr)
    sys.exit(2)

import tomllib  # noqa: E402

import results_derived  # noqa: E402
import results_doc  # noqa: E402
from results_doc import DocError, Table  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KNOWN_ATTRS = {"campaign", "runs", "jobs", "figures", "derive", "from"}
# The one column of a campaign's table that measures the machine.
WALL_CLOCK = {"m(Tc) s"}


class SwarmFailed(Exception):
    """A `swarm` command did not succeed (exit 3)."""


def die_with_parent():
    """A child of this script gets SIGTERM if the script dies, and cleans up."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def swarm_runner(swarm):
    def run(args):
        command = [swarm, *args]
        print(f"results: {shlex.join(command)}", file=sys.stderr, flush=True)
        child = subprocess.Popen(command, stdout=subprocess.DEVNULL, preexec_fn=die_with_parent)
        try:
            code = child.wait()
        except BaseException:
            child.send_signal(signal.SIGINT)
            child.wait()
            raise
        if code != 0:
            raise SwarmFailed(f"`{shlex.join(command)}` exited with {code}")
    return run


def git(*args):
    try:
        out = subprocess.run(["git", "-C", REPO, *args], capture_output=True, text=True, check=True)
        return out.stdout.rstrip("\n")
    except (OSError, subprocess.CalledProcessError):
        return None


def commit(doc):
    """HEAD, and whether the binary's sources have changes beside it (the
    documents, figures, scripts and tests do not make the binary)."""
    head = git("rev-parse", "--short=7", "HEAD") or "unknown"
    changed = (git("status", "--porcelain", "--untracked-files=no") or "").splitlines()
    doc = os.path.relpath(os.path.abspath(doc), REPO)
    sources = [line[3:] for line in changed
               if line[3:] != doc and not line[3:].startswith(("docs/", "scripts/", "tests/")) and not line[3:].endswith(".md")]
    return f"{head} with uncommitted changes" if sources else head


def machine():
    model = "unknown CPU"
    with contextlib.suppress(OSError), open("/proc/cpuinfo") as f:
        model = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), model)
    memory = ""
    with contextlib.suppress(OSError, StopIteration), open("/proc/meminfo") as f:
        kib = int(next(line for line in f if line.startswith("MemTotal")).split()[1])
        memory = f", {kib / 2**20:.1f} GiB"
    return f"{os.cpu_count()} cores ({model}){memory}, {platform.system()} {platform.release()}"


def duration(seconds):
    minutes, s = divmod(round(seconds), 60)
    return f"{minutes} min {s} s" if minutes else f"{s} s"


def load_toml(path, what):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise DocError(f"{what}: {path}: {e}") from None


def dotted(table, key):
    """`clock.mode` in a TOML table, as a nested table or a quoted dotted key."""
    if key in table:
        return table[key]
    head, _, rest = key.partition(".")
    return dotted(table[head], rest) if rest and isinstance(table.get(head), dict) else None


def is_realtime(campaign_file):
    """Whether any cell of the campaign runs on the wall clock."""
    c = load_toml(campaign_file, "campaign")
    base = c.get("base")
    if base is None and "scenario" in c:
        base = load_toml(os.path.join(os.path.dirname(campaign_file), c["scenario"]), "scenario")
    modes = [dotted(base or {}, "clock.mode")]
    for key, values in c.get("grid", {}).items():
        modes += values if key == "clock.mode" else [dotted(v, "clock.mode") for v in values if isinstance(v, dict)]
    return "realtime" in modes


class Results:
    """The document's blocks and what makes each: campaigns are run once
    and their folders shared by the blocks derived from them."""

    def __init__(self, doc, swarm, work, draw):
        self.doc = doc
        self.doc_dir = os.path.dirname(os.path.abspath(doc))
        self.repo = REPO
        self.swarm = swarm
        self.swarm_run = swarm_runner(swarm)
        self.work = work
        self.draw = draw
        with open(doc, encoding="utf-8") as f:
            self.blocks = {b.name: b for b in results_doc.blocks(f.read(), doc)}
        self.folders = {}
        self.commit = commit(doc)
        self.machine = machine()
        for block in self.blocks.values():
            self.validate(block)

    def validate(self, block):
        where = f"{self.doc} line {block.line}, block '{block.name}'"
        unknown = sorted(set(block.attrs) - KNOWN_ATTRS)
        if unknown:
            bad = ", ".join(f"{k}={block.attrs[k]}" for k in unknown)
            raise DocError(f"{where}: unknown {bad} (known: {', '.join(sorted(KNOWN_ATTRS))})")
        if ("campaign" in block.attrs) == ("derive" in block.attrs):
            raise DocError(f"{where}: needs campaign=FILE or derive=NAME (one of them)")
        for key in ("runs", "jobs"):
            value = block.attrs.get(key)
            if value is not None and not (value.isdigit() and int(value) > 0):
                raise DocError(f"{where}: {key}={value} is not a whole number above 0")
        if "campaign" in block.attrs:
            if not os.path.isfile(self.path(block.attrs["campaign"])):
                raise DocError(f"{where}: campaign={block.attrs['campaign']}: no such file")
            return
        name = block.attrs["derive"]
        if name not in results_derived.DERIVED:
            raise DocError(f"{where}: derive={name} is unknown (known: {', '.join(results_derived.DERIVED)})")
        sources = self.sources(block)
        for source in sources:
            if "campaign" not in self.blocks.get(source, block).attrs:
                raise DocError(f"{where}: from={block.attrs['from']}: '{source}' is not a campaign block here")
        wanted = results_derived.DERIVED[name][1]
        if wanted is not None and wanted != len(sources):
            raise DocError(f"{where}: derive={name} takes {wanted} source block(s), from= names {len(sources)}")

    def path(self, relative):
        return os.path.join(self.doc_dir, relative)

    def sources(self, block):
        return [s for s in block.attrs.get("from", "").split(",") if s]

    def realtime(self, block):
        if "campaign" in block.attrs:
            return is_realtime(self.path(block.attrs["campaign"]))
        return any(self.realtime(self.blocks[s]) for s in self.sources(block))

    def campaign_command(self, block):
        args = ["campaign", block.attrs["campaign"]]
        for key in ("runs", "jobs"):
            if key in block.attrs:
                args += [f"--{key}", block.attrs[key]]
        return args

    def fresh_made(self):
        """When, from what and where a table is made, as it starts."""
        return {
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d"),
            "commit": self.commit,
            "machine": self.machine,
            "load": os.getloadavg()[0],
            "seconds": 0.0,
        }

    def run_campaign(self, name):
        """The block's campaign folder and how it was made, run now unless
        already run. One left in --work by an earlier call is resumed, or
        reused once finished; DIR/NAME.made.json keeps when, where and how
        long it ran, so that a reused folder is described as it was made."""
        if name not in self.folders:
            folder = os.path.join(self.work, name)
            record = os.path.join(self.work, f"{name}.made.json")
            resume = os.path.exists(os.path.join(folder, "campaign.toml"))
            made = self.fresh_made()
            if resume and os.path.exists(record):
                with open(record) as f:
                    made = json.load(f)
            args = self.campaign_command(self.blocks[name])
            args[1] = self.path(args[1])
            start = time.monotonic()
            try:
                self.swarm_run([*args, "--out", folder, *(["--resume"] if resume else [])])
            finally:
                made["seconds"] += time.monotonic() - start
                results_doc.write_atomically(record, json.dumps(made) + "\n")
            self.folders[name] = (folder, made)
        return self.folders[name]

    def made_by(self, block, made, command):
        """What the block says under its table: how, when, from what, where."""
        return (f"Made by `scripts/results.py {block.name}` on {made['date']} from commit {made['commit']}: "
                f"{command}, in {duration(made['seconds'])} on {made['machine']}, "
                f"load average {made['load']:.1f} at the start.")

    def make(self, block):
        """The block's table (campaign blocks: their table.md's rows) and
        the text under it; draws its figures when asked."""
        if "campaign" in block.attrs:
            folder, made = self.run_campaign(block.name)
            with open(os.path.join(folder, "table.md"), encoding="utf-8") as f:
                lines = [line for line in f.read().split("\n") if line.startswith("|")]
            axes = len(results_derived.campaign(folder)["grid"])
            table = Table.from_markdown(lines, keys=axes, unchecked=WALL_CLOCK)
            with open(os.path.join(folder, "runs.jsonl")) as f:
                runs = sum(1 for _ in f)
            command = f"`swarm {shlex.join(self.campaign_command(block))}` ({runs:,} runs)"
            text = self.made_by(block, made, command) + " m(Tc) is wall-clock time on that machine."
            if "figures" in block.attrs:
                if self.draw:
                    self.swarm_run(["plot", "--campaign", folder, "--out", self.path(block.attrs["figures"])])
                text += f" Figures: `swarm plot --campaign DIR --out {block.attrs['figures']}`."
            return table, text
        make, _ = results_derived.DERIVED[block.attrs["derive"]]
        folders = [self.run_campaign(s)[0] for s in self.sources(block)]
        made, start = self.fresh_made(), time.monotonic()
        table, how = make(self, *folders)
        made["seconds"] = time.monotonic() - start
        if self.sources(block):
            how = f"from the campaign{'s' if len(folders) > 1 else ''} of {' and '.join(self.sources(block))}: {how}"
        return table, self.made_by(block, made, how)

    def write(self, block, table, text):
        with open(self.doc, encoding="utf-8") as f:
            current = f.read()
        body = [""] + table.markdown() + ["", text, ""]
        results_doc.write_atomically(self.doc, results_doc.replace_body(current, block.name, body))


def regenerate(results, names):
    for name in names:
        block = results.blocks[name]
        table, text = results.make(block)
        results.write(block, table, text)
        print(f"{name}: written into {results.doc}")
    return 0


def check(results, names):
    differing = []
    for name in names:
        block = results.blocks[name]
        if results.realtime(block):
            print(f"{name}: not checked: it runs on the wall clock (realtime), so its m(S), m(Tr), "
                  "late and missed depend on the machine and its load; regenerate it and read it")
            continue
        table, _ = results.make(block)
        found = results_doc.differences(name, block.table(), table)
        for line in found:
            print(line)
        if found:
            differing.append(name)
        else:
            unchecked = f" ({', '.join(sorted(table.unchecked))} not compared: wall-clock)" if table.unchecked else ""
            print(f"{name}: every cell of its {len(table.rows)} rows equals the document's{unchecked}")
    if differing:
        print(f"differ: {', '.join(differing)} (regenerate with scripts/results.py {' '.join(differing)})")
        return 1
    return 0


def arguments():
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog=__doc__.split("\n", 2)[2],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("tables", nargs="*", metavar="TABLE", help="blocks to make or check (default: all)")
    p.add_argument("--check", action="store_true", help="rerun and compare with the document; write nothing")
    p.add_argument("--swarm", default=os.path.join(REPO, "target", "release", "swarm"),
                   help="the swarm binary (default: target/release/swarm)")
    p.add_argument("--doc", default=os.path.join(REPO, "RESULTS.md"), help="the document (default: RESULTS.md)")
    p.add_argument("--work", metavar="DIR",
                   help="keep the campaign folders in DIR/NAME (one there is resumed, or reused once "
                        "finished; delete it to run afresh); default: a temporary folder, removed")
    p.add_argument("--list", action="store_true", help="print the document's blocks and what makes each")
    return p.parse_args()


def main():
    args = arguments()
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    work = args.work or tempfile.mkdtemp(prefix="swarm-results-")
    try:
        if not os.access(args.swarm, os.X_OK):
            raise DocError(f"--swarm {args.swarm}: not an executable file (build it: cargo build --release)")
        os.makedirs(work, exist_ok=True)
        results = Results(args.doc, args.swarm, work, draw=not args.check)
        unknown = [n for n in args.tables if n not in results.blocks]
        if unknown:
            raise DocError(f"no block named {', '.join(unknown)} in {args.doc} (it has: {', '.join(results.blocks)})")
        names = [n for n in results.blocks if not args.tables or n in args.tables]
        if args.list:
            for name in names:
                b = results.blocks[name]
                what = " ".join(f"{k}={v}" for k, v in b.attrs.items())
                print(f"{name}: {what}{' (realtime)' if results.realtime(b) else ''}")
            return 0
        if args.check:
            refused = [n for n in args.tables if results.realtime(results.blocks[n])]
            if refused:
                raise DocError(
                    f"{', '.join(refused)}: realtime, so not checkable: its m(S), m(Tr), late and missed "
                    "depend on the machine and its load (regenerate it and read it instead)")
            return check(results, names)
        return regenerate(results, names)
    except DocError as e:
        print(f"results: {e}", file=sys.stderr)
        return 2
    except (SwarmFailed, subprocess.CalledProcessError) as e:
        print(f"results: a swarm command failed: {e}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("results: interrupted; every block written so far is kept", file=sys.stderr)
        return 130
    finally:
        if not args.work:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
