"""Benchmark: the planner on the scenarios of ``benchmarks/planning/scenarios.toml``.

For every scenario: ``four-mecanum-trailer`` ("omni") and ``differential-trailer`` ("car",
the car-like baseline) planned by ``mt.plan`` (seed 1, the scenario's time limit, default
10 s), and the naive baseline (OMPL's control RRT in the full configuration space with the
exact kinematics, :mod:`mecatrail.bench.naiveplan`) on the omni train. Per scenario and
planner: solved or not, planning time [s] (the search and its setup, not the realisation;
the process's CPU time, so that a loaded machine does not inflate it: ``--wall`` gives every
search that many wall-clock seconds instead of its time limit, default the limit),
length of the followed point's path [m], direction switches, smallest clearance of the
realised motion [m]. Then the performance targets of issue 22, checked.

    .venv/bin/python benchmarks/bench_plan.py [--only NAME ...] [--no-naive] [--json F]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
import tomllib
from pathlib import Path

from mecatrail.bench.naiveplan import naive
from mecatrail.core.errors import MecatrailError
from mecatrail.planning.plan import plan
from mecatrail.world.maps import read_map

HERE = Path(__file__).parent / "planning"
ROOT = Path(__file__).parent.parent
TRAINS = {"omni": "four-mecanum-trailer", "car": "differential-trailer"}


def _run(train: str, world: object, s: dict, wall: float | None) -> dict:
    began, cpu = time.perf_counter(), time.process_time()
    limit = s.get("time_limit", 10.0) if wall is None or not s.get("solvable", True) else wall
    try:
        traj = plan(train, world, tuple(s["start"]), tuple(s["goal"]),
                    direction=s.get("direction", "both"), time_limit=limit,
                    seed=1)  # type: ignore[arg-type]  # fmt: skip
    except MecatrailError as exc:
        return {"solved": False, "time": time.process_time() - cpu,
                "wall": time.perf_counter() - began, "error": str(exc)[:160]}  # fmt: skip
    info = traj.info
    return {"solved": True, "time": info["planning_cpu"], "wall": info["planning_time"],
            "length": info["length"],
            "switches": info["switches"], "pivots": info.get("pivots", 0),
            "crabs": info.get("crabs", 0),
            "clearance": info["clearance"],
            "total": time.perf_counter() - began}  # fmt: skip


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--only", action="append")
    parser.add_argument("--no-naive", action="store_true")
    parser.add_argument("--planners", default="omni,car,naive",
                        help="comma-separated: omni, car, naive")  # fmt: skip
    parser.add_argument("--json")
    parser.add_argument("--wall", type=float, help="wall-clock seconds for every search")
    args = parser.parse_args()
    scenarios = tomllib.loads((HERE / "scenarios.toml").read_text())["scenario"]
    rows = []
    for s in scenarios:
        if args.only and s["name"] not in args.only:
            continue
        world = read_map(HERE / "maps" / s["map"])
        trains = s.get("trains")
        results = {}
        if trains:
            for t in trains:
                results["omni"] = _run(str(ROOT / t), world, s, args.wall)
        else:
            for key, name in TRAINS.items():
                if key in args.planners.split(","):
                    results[key] = _run(name, world, s, args.wall)
        if not args.no_naive and not trains and "naive" in args.planners.split(","):
            cpu = time.process_time()
            n = naive(TRAINS["omni"], world, tuple(s["start"]), tuple(s["goal"]),
                      time_limit=args.wall or s.get("time_limit", 10.0))  # type: ignore[arg-type]  # fmt: skip
            results["naive"] = {"solved": n.solved, "time": time.process_time() - cpu,
                                "wall": n.seconds, "length": n.length}  # fmt: skip
        row = {"name": s["name"], "solvable": s.get("solvable", True), **results}
        rows.append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    print(table(rows))
    print(targets(rows))
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"Python {platform.python_version()}")  # fmt: skip
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


def _cell(r: dict | None) -> str:
    if r is None:
        return "-"
    if not r["solved"]:
        return f"no ({r['time']:.2f} s)"
    extra = (
        f", {r['switches']} sw, {r.get('pivots', 0)} piv"
        + (f" ({r['crabs']} crab)" if r.get("crabs") else "")
        + f", {r['length']:.1f} m, "
        f"{r['clearance']:.3f} m"
        if "switches" in r
        else ""
    )
    return f"{r['time']:.2f} s{extra}"


def table(rows: list[dict]) -> str:
    lines = ["| scenario | four-mecanum-trailer | differential-trailer | naive RRT (omni) |",
             "|---|---|---|---|"]  # fmt: skip
    for row in rows:
        lines.append(f"| {row['name']} | {_cell(row.get('omni'))} | {_cell(row.get('car'))} | "
                     f"{_cell(row.get('naive'))} |")  # fmt: skip
    return "\n".join(lines)


def targets(rows: list[dict]) -> str:
    solvable = [r for r in rows if r["solvable"] and "omni" in r]
    omni = [r["omni"] for r in solvable]
    solved = [o for o in omni if o["solved"]]
    times = [o["time"] for o in solved]
    out = [f"omni: {len(solved)}/{len(omni)} solvable scenarios solved"]
    if times:
        out.append(f"median planning time {statistics.median(times):.3g} s, max {max(times):.3g} s")
    both = [r for r in solvable if "naive" in r]
    if both:
        ratio = statistics.median(r["naive"]["time"] for r in both) / statistics.median(
            r["omni"]["time"] for r in both)
        out.append(f"naive median / omni median = {ratio:.3g} (naive solved "
                   f"{sum(r['naive']['solved'] for r in both)}/{len(both)})")  # fmt: skip
    pairs = [r for r in solvable if r.get("car", {}).get("solved") and r["omni"]["solved"]]
    fewer = sum(r["omni"]["switches"] < r["car"]["switches"] for r in pairs)
    equal = sum(r["omni"]["switches"] == r["car"]["switches"] for r in pairs)
    more = [r["name"] for r in pairs if r["omni"]["switches"] > r["car"]["switches"]]
    out.append(f"switches omni < car on {fewer}, equal on {equal} of {len(pairs)} solved by both"
               f" (omni more on: {', '.join(more) or 'none'})")  # fmt: skip
    alone = [r["name"] for r in solvable if r["omni"]["solved"] and "car" in r
             and not r["car"]["solved"]]  # fmt: skip
    out.append(f"solved by omni, not by car: {', '.join(alone) or 'none'}")
    unsolvable = [r for r in rows if not r["solvable"]]
    for r in unsolvable:
        verdict = "solved?!" if r["omni"]["solved"] else "refused"
        out.append(f"{r['name']} (no solution): omni {verdict} after {r['omni']['time']:.2f} s")
    return "; ".join(out)


if __name__ == "__main__":
    raise SystemExit(main())
