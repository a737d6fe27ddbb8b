"""formshift's Crazyflie exports read by the clients' own code, offline.

For every folder given (one per example, holding plan.json, cflib.json and crazyswarm/):

- cflib (from PyPI): each drone's pieces become cflib's own `Poly4D` objects and are
  packed by its `TrajectoryMemory` (cflib/crazyflie/mem/trajectory_memory.py), with a
  stand-in memory handler that captures the bytes instead of a radio. The bytes must be
  132 per piece, fit the 4096-byte trajectory memory, and hold exactly the float32
  values of the file.
- cflib, compressed (cflib-compressed.json): cflib's `CompressedStart` and
  `CompressedSegment` pack each drone; the bytes fit 4096, hold what the firmware reads,
  and end with the zero-duration marker cflib does not add by itself.
- Crazyswarm: each agent<k>.csv is read by the call Crazyswarm's loader makes
  (crazyswarm2 crazyflie_py/crazyflie_py/uav_trajectory.py, `Trajectory.loadcsv`:
  `np.loadtxt(f, delimiter=',', skiprows=1, usecols=range(33))`, then `data[:, 0]`),
  which fails on a one-row file; its pieces must be the cflib file's, and evaluated by
  Horner with the loader's piece rule (`t <= current_t + duration`) they start at the
  plan's start and end at its goal.

Exit 0 when every check holds; else the first failure and exit 1.
"""

import json
import pathlib
import struct
import sys

import numpy as np
from cflib.crazyflie.mem.trajectory_memory import CompressedSegment, CompressedStart, Poly4D, TrajectoryMemory


class CapturingHandler:
    """Stands in for cflib's memory handler: keeps what would go over the radio."""

    def __init__(self):
        self.data = None

    def write(self, memory, address, data, flush_queue=False):
        self.data = bytes(data)
        memory.write_done(memory, address)


def packed_elements(elements):
    """The bytes cflib's TrajectoryMemory writes for these trajectory elements."""
    handler = CapturingHandler()
    memory = TrajectoryMemory(id=0, type=0x12, size=4096, mem_handler=handler)
    memory.trajectory = elements
    done = []
    memory.write_data(lambda mem, addr: done.append(addr))
    assert done, "cflib reported the write done"
    return handler.data


def check_compressed(folder):
    """The compressed file packed by cflib's CompressedStart and CompressedSegment: its
    bytes fit 4096, hold the start and each segment as the firmware reads them
    (pptraj_compressed.c: header 0x3F, uint16 milliseconds, 7 int16 millimetres per
    axis), and end with the zero-duration marker."""
    drones = json.loads((folder / "cflib-compressed.json").read_text())["drones"]
    for k, drone in enumerate(drones):
        assert drone["format"] == "compressed", f"drone {k}: format"
        start = CompressedStart(*drone["start"])
        segments = [CompressedSegment(s["duration"], s["x"], s["y"], s["z"], s["yaw"]) for s in drone["segments"]]
        data = packed_elements([start] + segments)
        assert len(data) == drone["bytes"], f"drone {k}: {len(data)} bytes, the file says {drone['bytes']}"
        assert drone["offset"] + len(data) <= 4096, f"drone {k}: {len(data)} bytes do not fit 4096"
        assert data[-3:] == b"\x00\x00\x00", f"drone {k}: no end marker"
        at = 8
        for i, s in enumerate(drone["segments"][:-1]):
            header, ms = struct.unpack("<BH", data[at : at + 3])
            assert header == 0x3F, f"drone {k} segment {i}: header {header:#x}"
            assert ms == round(s["duration"] * 1000 - 0.5), f"drone {k} segment {i}: {ms} ms"
            values = struct.unpack("<21h", data[at + 3 : at + 45])
            wanted = [int(v * 1000) for v in s["x"] + s["y"] + s["z"]]
            assert list(values) == wanted, f"drone {k} segment {i}: control points"
            at += 45
        assert at + 3 == len(data), f"drone {k}: {len(data) - at} bytes after the segments"
    return len(drones)


def packed(pieces):
    """The bytes cflib's TrajectoryMemory writes for these pieces."""
    return packed_elements([
        Poly4D(
            p["duration"],
            Poly4D.Poly(p["x"]),
            Poly4D.Poly(p["y"]),
            Poly4D.Poly(p["z"]),
            Poly4D.Poly(p["yaw"]),
        )
        for p in pieces
    ])


def horner(coefficients, t):
    value = 0.0
    for c in reversed(coefficients):
        value = value * t + c
    return value


def evaluate(rows, t):
    """Position at t with the loader's rule: the first piece with t <= its end."""
    current = 0.0
    for row in rows:
        if t <= current + row[0] or row is rows[-1]:
            tau = min(max(t - current, 0.0), row[0])
            return [horner(row[1 + 8 * axis : 9 + 8 * axis], tau) for axis in range(3)]
        current += row[0]
    raise AssertionError("no piece")


def plan_ends(plan):
    """Each agent's start and goal in 3-D (2-D plans at z = 1), if the plan holds them."""
    if plan["method"] == "continuum":
        return None
    if plan.get("spatial"):
        start, goal = plan["spatial"]["start"], plan["spatial"]["goal"]
    else:
        start, goal = plan["start"], plan["goal"]
    lift = lambda p: list(p) + [1.0] * (3 - len(p))
    return [(lift(start[k]), lift(goal[plan["goal_of"][k]])) for k in range(len(start))]


def check(folder):
    plan = json.loads((folder / "plan.json").read_text())
    drones = json.loads((folder / "cflib.json").read_text())["drones"]
    ends = plan_ends(plan)
    for k, drone in enumerate(drones):
        assert drone["id"] == k, f"drone {k}: id {drone['id']}"
        data = packed(drone["pieces"])
        assert len(data) == 132 * len(drone["pieces"]) == drone["bytes"], f"drone {k}: {len(data)} bytes"
        assert drone["offset"] + len(data) <= 4096, f"drone {k}: {len(data)} bytes do not fit 4096"
        for i, piece in enumerate(drone["pieces"]):
            values = struct.unpack("<33f", data[132 * i : 132 * (i + 1)])
            wanted = piece["x"] + piece["y"] + piece["z"] + piece["yaw"] + [piece["duration"]]
            exact = [struct.unpack("<f", struct.pack("<f", w))[0] for w in wanted]
            assert list(values) == exact, f"drone {k} piece {i}: packed values differ"
            assert exact == wanted, f"drone {k} piece {i}: the file's numbers are not float32 values"
        csv = folder / "crazyswarm" / f"agent{k}.csv"
        with open(csv) as f:
            table = np.loadtxt(f, delimiter=",", skiprows=1, usecols=range(33))
        durations = table[:, 0]
        assert len(durations) == len(drone["pieces"]), f"{csv}: {len(durations)} rows"
        rows = [list(map(float, r)) for r in table]
        for row, piece in zip(rows, drone["pieces"]):
            wanted = [piece["duration"]] + piece["x"] + piece["y"] + piece["z"] + piece["yaw"]
            assert np.allclose(np.float32(row), np.float32(wanted), rtol=0, atol=0), f"{csv}: a row differs from cflib.json"
        if ends is not None:
            start, goal = ends[k]
            for where, t, point in (("start", 0.0, start), ("goal", float(np.sum(durations)), goal)):
                p = evaluate(rows, t)
                error = max(abs(a - b) for a, b in zip(p, point))
                assert error <= 1e-3 * (1.0 + max(map(abs, point))), f"{csv}: {where} {p} is {error} from {point}"
    return len(drones)


def main():
    folders = [pathlib.Path(a) for a in sys.argv[1:]]
    drones = compressed = 0
    for folder in folders:
        try:
            drones += check(folder)
            if (folder / "cflib-compressed.json").exists():
                compressed += check_compressed(folder)
        except AssertionError as e:
            print(f"{folder}: {e}")
            return 1
    print(
        f"cflib packed and Crazyswarm's loader read {drones} drones of {len(folders)} exports, "
        f"and cflib packed {compressed} drones compressed: every check holds"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
