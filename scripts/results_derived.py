"""RESULTS.md's tables that are not a campaign's own `table.md`: computed
from campaign folders (their `campaign.toml` and `runs.jsonl`), or from
runs of their own. Each is named in DERIVED, which results.py calls; a
block names one with `derive=NAME` and its source blocks with `from=`.
"""

import json
import os
import statistics
import tomllib

import tr_lower_bound
from results_doc import Table

# The energy table's unit: a radar of the paper's S_u at full power for a tick.
ENERGY_UNIT_KM = 50.0
# Its rows: the disruptions after which energy is spent ("none" has no
# failure, and "adversary K=1" is the same kill as "cut vertex").
ENERGY_ROWS = ["cut vertex", "adversary K=3", "adversary K=5", "area 5 km", "jam 30 s"]


def records(folder):
    """The completed runs of a campaign folder."""
    with open(os.path.join(folder, "runs.jsonl")) as f:
        lines = [json.loads(line) for line in f]
    return [r for r in lines if r.get("status") == "completed"]


def campaign(folder):
    """The folder's resolved campaign (`campaign.toml`)."""
    with open(os.path.join(folder, "campaign.toml"), "rb") as f:
        return tomllib.load(f)


def shown(value):
    """A number as the campaign's tables print the paper's values (Rust's
    shortest form: 70, 0.9)."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def axis_value(value):
    """An axis's value as the campaign's tables print it (0.0, 2.5, P)."""
    return repr(value) if isinstance(value, float) else str(value)


def tr(record):
    """A run's rendezvous time, a run that did not meet counting as T."""
    return record["rendezvous_time_s"] if record["success"] else record["horizon_s"]


def label_of(campaign_toml, axis, value):
    """The label `[labels]` gives an axis's value (the value itself without one)."""
    values = campaign_toml["grid"][axis]
    labels = campaign_toml.get("labels", {}).get(axis)
    return labels[values.index(value)] if labels else axis_value(value)


def tr_bound(ctx, table1):
    """Table 1's [P] deployments: the mean lower bound on Tr per N beside
    our mean Tr, the runs that beat the bound by more than 1 s (noise), and
    the paper's m(Tr)."""
    runs = records(table1)
    by_n = tr_lower_bound.bounds(runs, ctx.swarm)
    paper = {
        p["cell"]["robots"]: p.get("rendezvous_time_s")
        for p in campaign(table1).get("paper", [])
        if p["cell"].get("controller.kind") == "P"
    }
    rows = []
    for n, pairs in sorted(by_n.items()):
        rows.append([
            str(n),
            str(len(pairs)),
            f"{statistics.fmean(b for b, _ in pairs):.1f}",
            f"{statistics.fmean(t for _, t in pairs):.1f}",
            str(tr_lower_bound.below(pairs)),
            shown(paper[n]) if paper.get(n) is not None else "—",
        ])
    header = ["N", "runs", "mean lower bound on Tr (s)", "our mean Tr (s)",
              "runs more than 1 s below the bound", "paper m(Tr) (s)"]
    how = (f"tick 0 of each of its {sum(len(p) for p in by_n.values())} [P] deployments replayed by "
           "`scripts/tr_lower_bound.py` (`swarm run --set robots=N --set max_time_s=1 --seed SEED`)")
    return Table(header, rows), how


def max_range_km(ctx, campaign_toml, case):
    """S_u of a controller case: the case's, the base's, else the default
    (scenarios/paper.toml states every default)."""
    if "radar.max_range_km" in case:
        return case["radar.max_range_km"]
    base = campaign_toml.get("base", {})
    if "max_range_km" in base.get("radar", {}):
        return base["radar"]["max_range_km"]
    with open(os.path.join(ctx.repo, "scenarios", "paper.toml"), "rb") as f:
        return tomllib.load(f)["radar"]["max_range_km"]


def energy(value):
    return "—" if value is None else f"{value:.2f}" if value < 10 else f"{value:.1f}"


def splits_energy(ctx, *folders):
    """The splits campaigns' energy after failure in one unit: each
    variant's mean Σ (S/S_u)^4 times (S_u/50)^4, so that the caps compare."""
    header = ["energy after failure, 50 km units"]
    columns = []
    for folder in folders:
        c = campaign(folder)
        place = c["name"].removeprefix("splits-")
        runs = records(folder)
        for i, case in enumerate(c["grid"]["controller"]):
            label = label_of(c, "controller", case)
            header.append(f"{place}: {label}" if i == 0 else label)
            scale = (max_range_km(ctx, c, case) / ENERGY_UNIT_KM) ** 4
            by_row = {}
            for r in runs:
                if r["cell"]["controller"] == case and r["resilience"]["energy_after_failure"] is not None:
                    row = label_of(c, "disruption", r["cell"]["disruption"])
                    by_row.setdefault(row, []).append(r["resilience"]["energy_after_failure"])
            columns.append({row: statistics.fmean(v) * scale for row, v in by_row.items()})
    rows = [[row] + [energy(col.get(row)) for col in columns] for row in ENERGY_ROWS]
    how = "each variant's mean `energy after failure` (`runs.jsonl`) × (S_u/50)^4"
    return Table(header, rows), how


def delay_missed(ctx, delay, lockstep):
    """The delay study per cell: the mean share of robot-ticks missed
    (missed / (N · ticks) per run), and how many runs met when the lockstep
    run of the same seed did (Table 1's [P] cell of the same N)."""
    c = campaign(delay)
    policies = c["grid"]["clock.late"]
    same_tr = {(r["robots"], r["seed"]): tr(r) for r in records(lockstep) if r["controller"] == "P"}
    cells = {}
    for r in records(delay):
        key = (r["cell"]["delay.mean_ms"], r["cell"]["clock.late"])
        share = r["timing"]["missed"] / (r["robots"] * r["ticks"]) if r["ticks"] else 0.0
        met = same_tr.get((r["robots"], r["seed"])) == tr(r)
        cells.setdefault(key, []).append((share, met))
    header = ["delay.mean_ms"]
    header += [f"missed % ({p})" for p in policies]
    header += [f"Tr as in lockstep ({p})" for p in policies]
    rows = []
    for mean_ms in c["grid"]["delay.mean_ms"]:
        shares = [cells.get((mean_ms, p), []) for p in policies]
        rows.append(
            [axis_value(mean_ms)]
            + [f"{100 * statistics.fmean(s for s, _ in runs):.1f}" if runs else "—" for runs in shares]
            + [f"{sum(m for _, m in runs)} of {len(runs)}" for runs in shares]
        )
    how = "`runs.jsonl`'s `timing.missed` / (N · ticks) per run, and its Tr against the lockstep run of its seed"
    return Table(header, rows), how


FIGURE1_RUNS = [("P", []), ("R", ["--set", "controller.kind=R"])]


def figure1(ctx):
    """scenarios/figure1.toml under [P] and [R] (seed 1): when the bridge's
    death splits the swarm, whether and when it is one component again, and
    when the survivors meet; its figures into docs/figures/figure1-P and -R."""
    rows = []
    for kind, extra in FIGURE1_RUNS:
        out = os.path.join(ctx.work, f"figure1-{kind}")
        ctx.swarm_run(["run", os.path.join(ctx.doc_dir, "scenarios", "figure1.toml"), *extra, "--out", out])
        if ctx.draw:
            ctx.swarm_run(["plot", out, "--out", os.path.join(ctx.doc_dir, "docs", "figures", f"figure1-{kind}")])
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        with open(os.path.join(out, "scenario.toml"), "rb") as f:
            dt = tomllib.load(f)["dt_s"]
        with open(os.path.join(out, "connectivity.csv")) as f:
            last = f.read().split()[-1].split(",")
        split = s["splits"][0] if s["splits"] else None
        at = lambda tick: "—" if tick is None else shown(tick * dt)
        rows.append([
            kind,
            ", ".join(f"{d['robot']} at {at(d['tick'])} s" for d in s["deaths"]) or "—",
            str(split["components"]) if split else "1",
            at(split.get("recovered_tick")) if split else "—",
            last[2],
            str(s["alive"]),
            shown(s["rendezvous_time_s"]) if s["success"] else f"— (T = {shown(s['horizon_s'])})",
        ])
    header = ["controller.kind", "killed", "weak components after", "one component again at s",
              "weak components at the end", "survivors", "met at s"]
    how = ("`swarm run scenarios/figure1.toml --out DIR` and with `--set controller.kind=R`; "
           "figures by `swarm plot DIR --out docs/figures/figure1-P` (and -R)")
    return Table(header, rows), how


# name -> (function, how many source blocks it takes)
DERIVED = {
    "tr-bound": (tr_bound, 1),
    "splits-energy": (splits_energy, None),
    "delay-missed": (delay_missed, 2),
    "figure1": (figure1, 0),
}
