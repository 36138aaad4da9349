#!/usr/bin/env python3
"""Regenerates PROTOCOL.md's tables from `swarm protocol --json`.

The tables are for N as a parameter: every size that depends on N is
fitted as a·N + b from the binary's description at N = 10 and N = 20, and
checked at N = 2, 3 and 1000 (a value that differs at N = 1 is noted).
Only the blocks between `<!-- BEGIN GENERATED: x -->` and
`<!-- END GENERATED: x -->` are replaced; tests/e2e/protocol.rs checks
that what they say is what the binary describes.

    python3 scripts/protocol_tables.py --swarm target/release/swarm --write PROTOCOL.md
    python3 scripts/protocol_tables.py --swarm target/release/swarm   # print them
"""

import argparse
import json
import re
import subprocess
import sys

FIT = (10, 20)
CHECK = (2, 3, 1000)


def describe(swarm, n):
    out = subprocess.run(
        [swarm, "protocol", "--json", "--robots", str(n)],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


def formula(a, b):
    if a == 0:
        return str(b)
    head = "N" if a == 1 else f"{a}·N"
    if b == 0:
        return head
    return f"{head} + {b}" if b > 0 else f"{head} - {-b}"


def symbolic(values):
    """`values`: {N: value}. The value as a formula in N."""
    (n1, n2) = FIT
    a, rest = divmod(values[n2] - values[n1], n2 - n1)
    if rest:
        sys.exit(f"not linear in N: {values}")
    b = values[n1] - a * n1
    for n in CHECK:
        if values[n] != a * n + b:
            sys.exit(f"not linear in N at N = {n}: {values}")
    text = formula(a, b)
    if values[1] != a + b:
        text += f" ({values[1]} at N = 1)"
    return text


def yes(flag):
    return "yes" if flag else "no"


def code(text):
    return f"`{text}`"


def services_tables(by_n):
    ns = sorted(by_n)
    base = by_n[FIT[0]]

    def values(i, key):
        return symbolic({n: by_n[n]["services"][i][key] for n in ns})

    pubsub = [
        "| service | payload | user header | max slice len | publishers "
        "| subscribers | nodes | subscriber buffer | subscriber max buffer "
        "| safe overflow | history | written by | read by |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    events = [
        "| service | notifiers | listeners | nodes | event id max "
        "| written by | read by | event ids |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for i, s in enumerate(base["services"]):
        if s["pattern"] == "publish_subscribe":
            payload = f"[{s['payload']}]" if s["slice"] else s["payload"]
            pubsub.append(
                "| "
                + " | ".join(
                    [
                        code(s["name"]),
                        code(payload),
                        code(s["user_header"]),
                        values(i, "max_slice_len"),
                        values(i, "publishers"),
                        values(i, "subscribers"),
                        values(i, "nodes"),
                        values(i, "subscriber_buffer"),
                        values(i, "subscriber_max_buffer"),
                        yes(s["safe_overflow"]),
                        values(i, "history"),
                        s["written_by"],
                        s["read_by"],
                    ]
                )
                + " |"
            )
        else:
            ids = []
            for j, e in enumerate(s["event_ids"]):
                if isinstance(e["id"], int):
                    ident = symbolic(
                        {n: by_n[n]["services"][i]["event_ids"][j]["id"] for n in ns}
                    )
                else:
                    ident = re.sub(rf"\b{FIT[0]}\b", "N", e["id"])
                ids.append(f"{code(ident)}: {e['meaning']}")
            events.append(
                "| "
                + " | ".join(
                    [
                        code(s["name"]),
                        values(i, "notifiers"),
                        values(i, "listeners"),
                        values(i, "nodes"),
                        values(i, "event_id_max"),
                        s["written_by"],
                        s["read_by"],
                        "; ".join(ids),
                    ]
                )
                + " |"
            )
    return "\n".join(pubsub) + "\n\n" + "\n".join(events)


def types_tables(d):
    lines = ["| type | size | align |", "|---|---|---|"]
    for t in d["types"]:
        lines.append(f"| {code(t['name'])} | {t['size']} | {t['align']} |")
    for t in d["types"]:
        if not t["fields"]:
            continue
        lines += [
            "",
            f"#### {code(t['name'])}",
            "",
            "| field | type | offset |",
            "|---|---|---|",
        ]
        for f in t["fields"]:
            lines.append(f"| {code(f['name'])} | {code(f['type'])} | {f['offset']} |")
    return "\n".join(lines)


CODE_SETS = (
    ("sense_control", "`DetectionHeader.control`"),
    ("command_status", "`ForwardedCommand.status`"),
    ("controller_codes", "`RunConfig.controller`"),
    ("clock_mode_codes", "`RunConfig.clock_mode`"),
    ("late_policy_codes", "`RunConfig.late_policy`"),
    ("death_cause_codes", "`BodyState.death_cause` (0: alive)"),
)


def codes_table(d):
    lines = ["| set | carried in | name | code |", "|---|---|---|---|"]
    for key, field in CODE_SETS:
        for name, value in d[key].items():
            lines.append(f"| {code(key)} | {field} | {code(name)} | {value} |")
    return "\n".join(lines)


def replace_block(text, name, body):
    begin = f"<!-- BEGIN GENERATED: {name} -->"
    end = f"<!-- END GENERATED: {name} -->"
    pattern = re.compile(re.escape(begin) + ".*?" + re.escape(end), re.S)
    if not pattern.search(text):
        sys.exit(f"no block {name!r} in the file")
    return pattern.sub(lambda _: f"{begin}\n{body}\n{end}", text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--swarm", default="swarm", help="the swarm binary")
    parser.add_argument("--write", metavar="FILE", help="replace FILE's blocks")
    args = parser.parse_args()
    by_n = {n: describe(args.swarm, n) for n in (1, *FIT, *CHECK)}
    base = by_n[FIT[0]]
    blocks = {
        "services": services_tables(by_n),
        "types": types_tables(base),
        "codes": codes_table(base),
    }
    if args.write:
        with open(args.write, encoding="utf-8") as f:
            text = f.read()
        for name, body in blocks.items():
            text = replace_block(text, name, body)
        with open(args.write, "w", encoding="utf-8") as f:
            f.write(text)
    else:
        for name, body in blocks.items():
            print(f"<!-- {name} -->\n{body}\n")


if __name__ == "__main__":
    main()
