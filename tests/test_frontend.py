"""The package's front end: the bugs of the 0.1 layout, each with a test that failed then.

* ``mt.simulate`` is the function every time (the module no longer shadows it);
* ``simulate_batch(train, n)`` works with a bare train;
* ``analyze``, ``solve``, ``wheel_rates`` take a scenario or a preset name;
* ``mt.parts`` works first thing in a fresh process;
* ``simulate`` and ``simulate_batch`` validate times through one function;
* ``simulate(..., backend="compiled")`` gives the batch path's numbers for one trajectory;
* a run that crosses a singular configuration stops there, naming the factor;
* old import paths alias the new modules or name the new path.
"""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

import mecatrail as mt
from mecatrail.core.errors import MecatrailError

FOUR = "four-mecanum-trailer"


def test_simulate_is_the_function_every_time() -> None:
    first = mt.simulate
    import mecatrail.simulation.simulator  # noqa: F401  (importing the module changes nothing)

    assert mt.simulate is first and callable(mt.simulate)
    assert mt.simulate("two-mecanum", t_end=1.0, dt=0.5).t.tolist() == [0.0, 0.5, 1.0]


def test_batch_with_a_bare_train() -> None:
    train = mt.preset(FOUR).train
    result = mt.simulate_batch(train, 3, inputs={"phi1_dot": 1.0, "phi2_dot": 2.0, "phi3_dot": 1.0})
    assert len(result) == 3 and result.ok.all()
    with pytest.raises(MecatrailError, match="phi1_dot: no value given"):
        mt.simulate_batch(train, 2)


def test_verbs_take_a_scenario_or_a_name() -> None:
    scenario = mt.preset("four-mecanum")
    assert mt.analyze(scenario).dof == mt.analyze("four-mecanum").dof == 3
    assert mt.solve(scenario) is mt.solve(scenario.train, scenario.independent or None)
    np.testing.assert_allclose(
        mt.wheel_rates("four-mecanum", [0.1, 0, 0]), mt.wheel_rates(scenario, [0.1, 0, 0])
    )
    with pytest.raises(MecatrailError, match=r"not a preset name, a train file .* or a Train"):
        mt.analyze(42)  # type: ignore[arg-type]


def test_parts_first_in_a_fresh_process() -> None:
    code = "import mecatrail as mt; print(mt.parts.four_mecanum().name)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "C"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"t_end": -1.0}, "t_end: -1.0 s must be a finite time >= 0"),
     ({"t_end": math.inf}, "t_end: inf s must be a finite time >= 0"),
     ({"t_eval": [0.0, 0.5, 0.5]}, "t_eval: must be a non-empty increasing"),
     ({"t_eval": [0.0, 20.0]}, "t_eval: times must lie in")],
)  # fmt: skip
def test_one_validation_for_both_paths(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(MecatrailError) as single:
        mt.simulate(FOUR, **kwargs)  # type: ignore[arg-type]
    with pytest.raises(MecatrailError) as batch:
        mt.simulate_batch(FOUR, **kwargs)  # type: ignore[arg-type]
    assert message in str(single.value) and str(single.value) == str(batch.value)


def test_compiled_backend_is_a_batch_row() -> None:
    t = np.linspace(0, 10, 11)
    scipy_run = mt.simulate(FOUR, t_eval=t)
    compiled = mt.simulate(FOUR, t_eval=t, backend="compiled")
    row = mt.simulate_batch(FOUR, t_eval=t)
    np.testing.assert_array_equal(compiled.q, row.q[0])
    assert np.abs(compiled.q - scipy_run.q).max() < 1e-7
    assert compiled.columns == scipy_run.columns
    with pytest.raises(MecatrailError, match="constant inputs"):
        mt.simulate(FOUR, {"phi1_dot": "cos(t)"}, backend="compiled")
    with pytest.raises(MecatrailError, match="backend: 'numba' is not one of scipy, compiled"):
        mt.simulate(FOUR, backend="numba")


def _turn_through_the_singular_heading(backend: str) -> pytest.ExceptionInfo[MecatrailError]:
    """The differential train driven by ``x_C_dot`` while it turns through psi = pi/2."""
    with pytest.raises(MecatrailError) as info:
        mt.simulate(
            "differential-trailer",
            {"x_C_dot": 0.1, "psi_dot": 0.5},
            initial={"psi": 0.0, "alpha": 0.0},
            t_end=5.0,
            backend=backend,
        )
    return info


def test_singular_crossing_names_the_factor() -> None:
    """Driving a differential train by x_C_dot: G has cos(psi) in a denominator. Turning
    through psi = pi/2 is stopped at the crossing, with the factor, the time and the state,
    not by SciPy's step-size failure."""
    info = _turn_through_the_singular_heading("scipy")
    message = str(info.value)
    assert "singular configuration cos(psi) = 0" in message
    assert "t = 3.14" in message and "psi=1.5707" in message
    assert info.value.field == "state"
    # psi = 0.5 t reaches |cos(psi)| = 1e-4 at t = 2 (pi/2 - 1e-4)
    assert abs(float(info.value.value) - 2 * (math.pi / 2 - 1e-4)) < 1e-6  # type: ignore[arg-type]


def test_compiled_singular_crossing_names_the_factor() -> None:
    """The same crossing on the compiled backend: it stops by step-size failure, and the
    message says, as the SciPy backend does, that the state reaches the singular
    configuration, with the factor, the time and the state (issue 20, item 17)."""
    info = _turn_through_the_singular_heading("compiled")
    message = str(info.value)
    assert "the state reaches the singular configuration cos(psi) = 0" in message
    assert "(the compiled integrator: step size too small after" in message
    assert "psi=1.5708" in message and info.value.field == "state"
    # the time: psi = 0.5 t reaches pi/2 at t = pi (read off the state, not the integrator)
    assert message.startswith("simulate: stopped at t = 3.14159")
    assert float(info.value.value) == pytest.approx(math.pi, abs=1e-4)  # type: ignore[arg-type]


def test_compiled_failure_far_from_singular_names_no_factor() -> None:
    """A failure away from every singular configuration (a tolerance below round-off)
    names none."""
    with pytest.raises(MecatrailError) as info:
        mt.simulate("four-mecanum-trailer", backend="compiled", rtol=1e-14, atol=1e-300,
                    t_end=1e6)  # fmt: skip
    assert "step size too small" in str(info.value) and "alpha=1.5708" in str(info.value)
    assert "singular configuration" not in str(info.value)


def test_old_import_paths() -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        from mecatrail.fast import simulate_batch  # type: ignore[import-not-found]
        from mecatrail.geometry import Train  # type: ignore[import-not-found]
    assert Train is mt.Train and simulate_batch is mt.simulate_batch
    assert any("moved to mecatrail.model.geometry" in str(w.message) for w in caught)
    with pytest.raises(ModuleNotFoundError, match="from mecatrail import simulate"):
        import mecatrail.simulate  # type: ignore[import-not-found]  # noqa: F401


def test_one_rule_for_the_inputs_of_a_file() -> None:
    """A scenario whose inputs name phi1_dot, phi2_dot and phi4_dot (no `independent`) drives
    those: analyze, simulate and the batch path all solve for that choice; a scenario whose
    inputs are too few is refused by all three alike."""
    base = mt.preset("four-mecanum")
    drives = mt.Scenario(
        base.train, inputs=(("phi1_dot", 1.0), ("phi2_dot", 2.0), ("phi4_dot", 0.5)), t_end=1.0
    )
    assert drives.drives == ("phi1_dot", "phi2_dot", "phi4_dot")
    assert mt.analyze(drives).independent == drives.drives
    traj = mt.simulate(drives, dt=0.5)
    assert traj["phi4_dot"][0] == 0.5
    batch = mt.simulate_batch(drives)
    np.testing.assert_allclose(batch.q_end[0], traj.q[-1], atol=1e-8)
    few = mt.Scenario(base.train, inputs=(("phi4_dot", 1.0),))
    messages = set()
    for verb in (mt.analyze, mt.simulate, mt.simulate_batch):
        with pytest.raises(MecatrailError, match="degrees of freedom") as info:
            verb(few)
        messages.add(str(info.value))
    assert len(messages) == 1
