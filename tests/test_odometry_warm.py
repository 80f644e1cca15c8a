"""The warm path of ``mecatrail odometry``: a second replay of the same train in a new process
derives nothing and compiles nothing (the trailers' integrator comes from numba's cache beside
the generated module, :mod:`mecatrail.estimation.compiled`), and writes the same bytes. The
first replay compiles nothing for the train either: it runs the train's ``rhs`` on the tape
interpreter of the shared loop (:mod:`mecatrail.estimation.taped`), compiled once per cache.

Checked by what the process did, not by how long it took: a numba listener records every
function numba compiles, and the derivation's memo (:func:`mecatrail.constraints.derive.derived`)
shows whether SymPy derived the train. A damaged module is made again, and a train with other
parameter values reuses the module with its own numbers.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mecatrail.estimation import odometry
from mecatrail.model.presets import preset
from mecatrail.simulation.simulator import simulate

#: Runs the CLI, then prints what numba compiled and whether the train was derived.
PROBE = """
import sys
from numba.core import event

compiled = []

class Record(event.Listener):
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].py_func.__name__)

    def on_end(self, ev):
        pass

event.register("numba:compile", Record())
from mecatrail.cli import main

status = main(sys.argv[1:])
from mecatrail.constraints.derive import derived

print("compiled=" + ",".join(compiled))
print("derived=" + str(derived.cache_info().currsize))
raise SystemExit(status)
"""


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A log of the four-Mecanum robot and its trailer without the hitch column."""
    traj = simulate("four-mecanum-trailer", t_end=2.0, dt=0.01)
    path = tmp_path_factory.mktemp("log") / "wheels.csv"
    names = ("t", "phi1", "phi2", "phi3", "phi4")
    rows = [",".join(repr(float(traj[n][k])) for n in names) for k in range(traj.t.size)]
    path.write_text(",".join(names) + "\n" + "\n".join(rows) + "\n")
    return path


def _replay(log: Path, output: Path, env: dict[str, str]) -> dict[str, str]:
    command = [sys.executable, "-c", PROBE, "odometry", "four-mecanum-trailer", "--log",
               str(log), "--output", str(output)]  # fmt: skip
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = [line.split("=", 1) for line in done.stdout.splitlines() if "=" in line]
    return {key: value for key, value in lines if key in ("compiled", "derived")}


@pytest.mark.slow
def test_a_second_replay_derives_and_compiles_nothing(log: Path, tmp_path: Path) -> None:
    env = dict(
        os.environ,
        MECATRAIL_CACHE_DIR=str(tmp_path / "cache"),
        NUMBA_CACHE_DIR=str(tmp_path / "numba"),
    )
    cold = _replay(log, tmp_path / "first.csv", env)
    compiled = cold["compiled"].split(",")
    assert "rhs" not in compiled, "the first replay must not compile the train's integrator"
    assert "rk4" in compiled, "the first replay compiles the shared loop (once per cache)"
    assert cold["derived"] == "1", "the first replay must derive the train"
    warm = _replay(log, tmp_path / "second.csv", env)
    assert warm == {"compiled": "", "derived": "0"}, f"the warm replay did work: {warm}"
    assert (tmp_path / "first.csv").read_bytes() == (tmp_path / "second.csv").read_bytes()
    modules = list((tmp_path / "cache" / "odometry").glob("mecatrail_odometry_*.py"))
    assert len(modules) == 1


@pytest.mark.slow
def test_a_damaged_module_is_made_again(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from mecatrail.estimation import compiled

    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    scenario = preset("four-mecanum-trailer")
    traj = simulate(scenario, t_end=1.0, dt=0.01)
    log = {n: traj[n] for n in ("t", "phi1", "phi2", "phi3", "phi4")}
    compiled._LOADED.clear()
    compiled._code.cache_clear()
    first = odometry(scenario, log)
    path = compiled.odometry_code(scenario.train, scenario.independent).path
    header = path.read_text().splitlines()[0]
    path.write_text(header + "\nthis is not Python\n")
    compiled._LOADED.clear()
    compiled._code.cache_clear()
    sys.modules.pop(path.stem, None)
    again = odometry(scenario, log)
    assert compiled.odometry_code(scenario.train, scenario.independent).origin == "generated"
    np.testing.assert_array_equal(first.q, again.q)
    assert float(np.abs(again.q - traj.q).max()) < 1e-6


def test_other_parameter_values_share_the_module_with_their_own_numbers() -> None:
    from mecatrail.estimation import compiled

    scenario = preset("four-mecanum-trailer")
    longer = scenario.train.with_parameters({"b_S": 0.2, "R_C": 0.06})
    a = compiled.odometry_code(scenario.train, scenario.independent)
    b = compiled.odometry_code(longer, scenario.independent)
    assert a.path == b.path
    values = longer.parameter_values
    x = b.positions({"x_C": np.array(1.0), "y_C": np.array(0.0), "psi": np.array(0.0),
                     "alpha": np.array(math.pi / 2)})  # fmt: skip
    # eq. 23 by hand: S = C - b_C e(psi) - b_S e(psi + alpha)
    assert float(x["x_S"]) == pytest.approx(1.0 - values["b_C"], abs=1e-15)
    assert float(x["y_S"]) == pytest.approx(-values["b_S"], abs=1e-15)
    assert float(b.bodies[0].c[0]) != float(a.bodies[0].c[0])
