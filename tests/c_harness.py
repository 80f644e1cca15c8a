"""The harness of tests/test_export_c.py: the generated C of a train compiled with a few
batch functions into one shared library (once per train), called through ctypes, and the
random samples and logs the comparisons use."""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from functools import cache
from pathlib import Path

import numpy as np

from mecatrail.analysis.body import body_map
from mecatrail.analysis.rank import numeric_rank
from mecatrail.export.c import write_c
from mecatrail.model.scenario import Scenario
from mecatrail.model.source import as_scenario
from mecatrail.simulation.trajectory import Trajectory

CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC"]

HARNESS = """
#include <math.h>
#include <string.h>
#include "@P@.h"
static void load(@P@_params *p, const double *row) { @LOAD@ }
void batch_wheel_rates(int n, const double *params, const double *twist, double *rates,
                       int *codes)
{
    int i;
    for (i = 0; i < n; ++i) {
        @P@_params p; load(&p, params + i * @P@_N_PARAMS);
        codes[i] = @P@_wheel_rates(&p, twist + 3 * i, rates + @P@_N_WHEELS * i);
    }
}
void batch_twist(int n, const double *params, const double *rates, double *twist,
                 double *residual, int *codes)
{
    int i;
    for (i = 0; i < n; ++i) {
        @P@_params p; load(&p, params + i * @P@_N_PARAMS);
        codes[i] = @P@_twist(&p, rates + @P@_N_WHEELS * i, twist + 3 * i,
                             residual + @P@_N_ROWS * i);
    }
}
void batch_qdot(int n, const double *params, const double *q, const double *u, double *qdot,
                int *codes)
{
    int i;
    for (i = 0; i < n; ++i) {
        @P@_params p; load(&p, params + i * @P@_N_PARAMS);
        codes[i] = @P@_qdot(&p, q + @P@_N_COORDS * i, u + @P@_N_INPUTS * i,
                            qdot + @P@_N_COORDS * i);
    }
}
void close_one(const double *row, double *q)
{
    @P@_params p; load(&p, row);
    if (@P@_close(&p, q)) q[0] = NAN;
}
/* a log replayed: q[0] given, q[k + 1] = step(q[k], dphi[k], dt[k], gyro[k] (NaN: none)) */
int replay(int n, const double *q, const double *dphi, const double *dt, const double *gyro,
           const double *hitch, double *out)
{
    @P@_params p;
    int k, code;
    (void)hitch;
    @P@_default_params(&p);
    memcpy(out, q, sizeof(double) * @P@_N_COORDS);
    for (k = 0; k < n; ++k) {
        const double *now = out + @P@_N_COORDS * k;
        double *next = out + @P@_N_COORDS * (k + 1);
        @HITCHED@
        if (code) return code;
    }
    return 0;
}
"""


def world_scenario(source: str) -> Scenario:
    """``source`` driven by the lead's world velocities (``x_C_dot, y_C_dot, psi_dot``)."""
    scenario = as_scenario(source)
    lead = scenario.train.bodies[0]
    names = (*(n + "_dot" for n in lead.position), lead.heading + "_dot")
    return Scenario(scenario.train, independent=names, initial=scenario.initial)


@cache
def library(source: str, world: bool = False) -> tuple[ctypes.CDLL, str]:
    """The generated C of ``source`` (driven by the lead's world velocities if ``world``)
    and the harness, compiled once per train."""
    directory = Path(scratch()) / (source.replace("/", "_") + ("-world" if world else ""))
    given: str | Scenario = world_scenario(source) if world else source
    header = write_c(given, directory)[0]
    prefix = header.stem  # the train's name as a C identifier (c_code once, not twice)
    train = as_scenario(given).train
    load = " ".join(f"p->{x.name} = row[{k}];" for k, x in enumerate(train.parameters))
    step = "code = {P}_odometry_step(&p, now, dphi + {P}_N_WHEELS * k, dt[k], gyro[k], next);"
    if train.hitches:
        step = (
            "code = hitch ? {P}_odometry_step_hitched(&p, now, dphi + {P}_N_WHEELS * k, "
            "dt[k], gyro[k], hitch + {P}_N_HITCHES * k, next) : " + step[len("code = ") :]
        )
    text = HARNESS.replace("@LOAD@", load).replace("@HITCHED@", step.replace("{P}", prefix))
    (directory / "harness.c").write_text(text.replace("@P@", prefix))
    lib = directory / f"lib{prefix}.so"
    subprocess.run(
        ["cc", *CFLAGS, "-o", str(lib), str(directory / f"{prefix}.c"),
         str(directory / "harness.c"), "-lm"],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    return ctypes.CDLL(str(lib)), prefix


@cache
def scratch() -> str:
    """One directory for the test run's libraries, removed at exit."""
    import atexit
    import tempfile

    directory = tempfile.mkdtemp(prefix="mecatrail-c-")
    atexit.register(shutil.rmtree, directory, ignore_errors=True)
    return directory


def ptr(a: np.ndarray) -> ctypes.c_void_p:
    return a.ctypes.data_as(ctypes.c_void_p)


def call(lib: ctypes.CDLL, name: str, n: int, *arrays: np.ndarray) -> None:
    getattr(lib, name)(ctypes.c_int(n), *(ptr(a) for a in arrays))


def worst_error(c: np.ndarray, py: np.ndarray) -> float:
    """The largest error of ``c`` relative to ``max(1, |py|)``."""
    return float(np.max(np.abs(c - py) / np.maximum(1.0, np.abs(py)), initial=0.0))


def parameter_sets(source: str, rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` parameter sets: the train's values, then each scaled by a factor in [0.8, 1.2]."""
    train = as_scenario(source).train
    base = np.array([p.value for p in train.parameters])
    sets = base * rng.uniform(0.8, 1.2, (n, base.size))
    sets[0] = base
    return sets


def admissible(A: np.ndarray, c: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """The twists projected onto those the no-lateral-slip rows admit."""
    lateral = A[c == 0]
    if not lateral.size:
        return nu
    basis = np.linalg.svd(lateral)[2][numeric_rank(lateral) :]
    return nu @ basis.T @ basis


def random_states(source: str, rng: np.random.Generator, n: int) -> np.ndarray:
    train = as_scenario(source).train
    q = rng.uniform(-np.pi, np.pi, (n, len(train.coordinates)))
    for k, name in enumerate(train.coordinates):
        if any(name in b.position for b in train.bodies):
            q[:, k] = rng.uniform(-5.0, 5.0, n)
        if name in [h.angle for h in train.hitches]:
            q[:, k] = rng.uniform(-1.2, 1.2, n)
    return q


def random_log(source: str, gyro: bool, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """A log of 300 samples at uneven intervals: wheel angles of a smooth twist, with noise
    so that the least-squares fit leaves a residual."""
    train = as_scenario(source).train
    dt = rng.uniform(0.01, 0.03, 300)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    mid = t[:-1] + dt / 2
    nu = np.column_stack(
        [0.4 + 0.2 * np.sin(mid), 0.2 * np.cos(0.7 * mid), 0.5 * np.sin(0.3 * mid)]
    )
    bmap = body_map(train, 0)
    nu = admissible(bmap.A, bmap.c, nu)
    steps = bmap.wheel_rates(nu) * dt[:, None] + rng.normal(0.0, 1e-3, (dt.size, len(bmap.wheels)))
    log = {"t": t}
    for j, w in enumerate(bmap.wheels):
        log[w] = np.concatenate([[0.0], np.cumsum(steps[:, j])])
    if gyro:
        log[train.bodies[0].heading] = 0.3 + np.concatenate([[0.0], np.cumsum(nu[:, 2] * dt)])
    return log


def replay_in_c(
    lib: ctypes.CDLL,
    est: Trajectory,
    log: dict[str, np.ndarray],
    heading: str | None,
    wheels: list[str],
    hitches: list[str] | None = None,
) -> tuple[int, np.ndarray]:
    t = np.asarray(est.t)
    n = t.size - 1
    dphi = np.ascontiguousarray(np.column_stack([np.diff(log[w]) for w in wheels]))
    gyro = np.diff(log[heading]) if heading else np.full(n, np.nan)
    hitch = (
        np.ascontiguousarray(np.column_stack([log[a][1:] for a in hitches]))
        if hitches else None
    )  # fmt: skip
    out = np.zeros_like(np.asarray(est.q))
    q0 = np.ascontiguousarray(np.asarray(est.q)[0])
    code = lib.replay(
        ctypes.c_int(n), ptr(q0), ptr(dphi), ptr(np.ascontiguousarray(np.diff(t))),
        ptr(np.ascontiguousarray(gyro)), None if hitch is None else ptr(hitch), ptr(out),
    )  # fmt: skip
    return int(code), out
