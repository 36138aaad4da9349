"""The score of RESULTS.md's task study (scenarios/study-tasks-*.toml): of
a run's connectivity.csv, whether it ended in one weak component and the
largest component's share of the live robots at the end. A score of one's
own (README "Your own task"): run after each run with its folder as the
last argument; prints one JSON object of numbers."""

import csv
import sys
from pathlib import Path

with open(Path(sys.argv[1]) / "connectivity.csv") as f:
    last = list(csv.DictReader(f))[-1]
print(
    '{"one_component_at_end": %d, "largest_share_at_end": %s}'
    % (int(last["weak_components"]) == 1, float(last["largest_share"]))
)
