"""Recomputes robot-agent's decisions for the tasks' laws with the Python
controllers and compares the bits (run by robot-agent/tests/python_laws.rs,
which writes the cases):

    python3 python/tests/rust_cases.py CASES.json

Every f64 in the file is its IEEE bit pattern as an integer. Prints how many
cases differ, and each one that does; exits 1 if any does. Needs only the
standard library: controllers.py is loaded from its file, not through the
package (whose __init__ imports iceoryx2)."""

import importlib.util
import json
import pathlib
import struct
import sys

HERE = pathlib.Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("controllers", HERE.parent / "swarm_agent" / "controllers.py")
controllers = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(controllers)


def f64(bits):
    return struct.unpack("<d", struct.pack("<Q", bits))[0]


def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def vector(v):
    return tuple(f64(c) for c in v)


def decided(case, decide):
    velocity, next_range = decide(case)
    return {"velocity": [bits(c) for c in velocity], "next_range": bits(next_range)}


def flocking(case):
    p = {k: (vector(v) if k == "migration_km_s" else f64(v)) for k, v in case["params"].items()}
    dets = [vector(d) for d in case["detections"]]
    return controllers.flocking_decide(dets, p, f64(case["max_speed_km_s"]), f64(case["max_range_km"]))


def dispersion(case):
    p = {k: (v if k == "k" else f64(v)) for k, v in case["params"].items()}
    dets = [vector(d) for d in case["detections"]]
    return controllers.dispersion_decide(
        dets, p, f64(case["max_speed_km_s"]), f64(case["dt_s"]), case["steps"], f64(case["max_range_km"])
    )


def main(path):
    cases = json.loads(pathlib.Path(path).read_text())
    differ = 0
    for law, decide in (("flocking", flocking), ("dispersion", dispersion)):
        for index, case in enumerate(cases[law]):
            got = decided(case, decide)
            if got != case["decision"]:
                differ += 1
                print(f"{law} case {index}: Python {got}, robot-agent {case['decision']}")
    print(f"{len(cases['flocking'])} flocking and {len(cases['dispersion'])} dispersion cases, {differ} differ")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
