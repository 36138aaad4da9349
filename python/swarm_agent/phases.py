"""With SWARM_AGENT_TIMES=DIR, when this agent's process reached each step
of its life, written to DIR/ID.phases as it leaves: one line per step,
`name monotonic_s cpu_s` (CLOCK_MONOTONIC, and the process's CPU time so
far). The steps: `started` (the process began: the interpreter's own
start-up and the imports come after it), `imported` (`run_agent` was
called), `ready` (connected and said so), `stopped` (told to stop) and
`closed` (its ports and node released). scripts/python_agents_bench.py
reads them; without the variable nothing is measured."""

import os
import time


def _process_start():
    """When this process began, on CLOCK_MONOTONIC (the kernel keeps it
    in clock ticks since boot, field 22 of /proc/self/stat), or None."""
    try:
        with open("/proc/self/stat") as f:
            ticks = int(f.read().rsplit(")", 1)[1].split()[19])
        since_boot = time.clock_gettime(time.CLOCK_BOOTTIME) - ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None
    return time.monotonic() - since_boot


class Phases:
    def __init__(self, environ=None):
        environ = os.environ if environ is None else environ
        self.dir = environ.get("SWARM_AGENT_TIMES")
        self.marks = []
        if self.dir:
            started = _process_start()
            if started is not None:
                self.marks.append(("started", started, 0.0))

    def mark(self, name):
        if self.dir:
            self.marks.append((name, time.monotonic(), time.process_time()))

    def write(self, robot_id):
        if self.dir:
            with open(os.path.join(self.dir, f"{robot_id}.phases"), "w") as f:
                f.writelines(f"{name} {at:.6f} {cpu:.6f}\n" for name, at, cpu in self.marks)
