"""A score of your own (README "Your own task"): how far the swarm ended
from keeping `--spacing` between nearest neighbours. Run after each run as
`python3 score.py --spacing S RUN_DIR`; it prints one JSON object of
numbers, which the summary keeps under `task` and campaigns tabulate."""

import argparse
import csv
import json
import math
from pathlib import Path

parser = argparse.ArgumentParser()
parser.add_argument("--spacing", type=float, required=True)
parser.add_argument("run_dir", type=Path)
args = parser.parse_args()

# trajectory.csv: one row per tick per robot; the last tick's live robots.
with open(args.run_dir / "trajectory.csv") as f:
    rows = list(csv.DictReader(f))
last = max(int(r["tick"]) for r in rows)
points = [
    (float(r["x_km"]), float(r["y_km"]), float(r["z_km"]))
    for r in rows
    if int(r["tick"]) == last and r["alive"] == "1"
]
nearest = [
    min(math.dist(p, q) for j, q in enumerate(points) if j != i)
    for i, p in enumerate(points)
]
errors = [abs(d - args.spacing) for d in nearest]
print(json.dumps({
    "spacing_error_km": sum(errors) / len(errors),
    "worst_error_km": max(errors),
    "nearest_mean_km": sum(nearest) / len(nearest),
}))
