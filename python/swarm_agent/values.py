"""An agent's own values: what `context.log(name, value)` collects over a
tick, and its bytes as the orchestrator reads them (PROTOCOL.md, "An
agent's own values"). They reach the run's outputs only: agent_values.csv,
the recording's /agents/ID/values, a campaign's agent-values/ folder.

Nothing is checked here beyond the types: the orchestrator decides what it
keeps, and drops and counts the rest (NaN or infinite values, names that
are empty, longer than MAX_NAME_BYTES or not UTF-8, names beyond a robot's
first MAX_NAMES_PER_ROBOT of a run) in the run's summary."""

import math
import numbers
import struct

from .protocol import MAX_NAME_BYTES, MAX_VALUES_PER_TICK

_VALUE = struct.Struct(f"<dII{MAX_NAME_BYTES}s")
_HEADER = struct.Struct("<QQII")


class AgentLog:
    """One tick's values, in the order first logged; a name logged again in
    the same tick replaces its value."""

    def __init__(self):
        self._values = {}
        self._unsent = 0

    def log(self, name, value):
        if not isinstance(name, str):
            raise TypeError(f"context.log: a name is a str, not {type(name).__name__} ({name!r})")
        if not isinstance(value, numbers.Real):
            raise TypeError(
                f"context.log({name!r}, ...): a value is a number, not {type(value).__name__} ({value!r})"
            )
        try:
            value = float(value)
        except OverflowError:
            value = math.inf if value > 0 else -math.inf
        if name in self._values or len(self._values) < MAX_VALUES_PER_TICK:
            self._values[name] = value
        else:
            self._unsent += 1

    def __len__(self):
        return len(self._values)

    def take(self, run, tick, robot):
        """This tick's values as a sample's bytes, (header, payload, count),
        and an empty log for the next tick."""
        header = _HEADER.pack(run, tick, robot, self._unsent)
        parts = []
        for name, value in self._values.items():
            # A lone surrogate stays as it is: not UTF-8, which the
            # orchestrator counts as a bad name rather than this raising.
            raw = name.encode("utf-8", "surrogatepass")
            parts.append(_VALUE.pack(value, len(raw), 0, raw[:MAX_NAME_BYTES]))
        count = len(parts)
        self._values = {}
        self._unsent = 0
        return header, b"".join(parts), count
