"""Why the contact model lagged under torque, and that it no longer does.

The energy of a contact-model run is accounted term by term and closes; the missing work goes
into the contacts of two rollers on the floor at once; a contact model that lets only one
roller per wheel touch (``changeover="single"``) agrees with the ideal dynamics -- with the
rollers' own resistance (hinge damping and spin inertia, from the contact model's parameters,
:func:`~mecatrail.validation.dynamics.contact_resistance`) -- in every torque plan, and the
old one (both rollers) fails the same check.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp

from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.dynamics.equations import torque_name
from mecatrail.model.presets import preset
from mecatrail.simulation.dynamic.resistance import wheel_loads
from mecatrail.simulation.dynamic.start import split_parameters
from mecatrail.simulation.times import sample_times
from mecatrail.validation.dynamics import (
    DYNAMIC_OPTIONS,
    TREAD_SCRUB_SHARE,
    compare_dynamics,
    contact_resistance,
    torque_plan,
    tread_scrub_share,
)
from mecatrail.validation.energy import EnergyMeter
from mecatrail.validation.engine import compile_model, run
from mecatrail.validation.inertial import split_masses
from mecatrail.validation.mjcf import TREAD
from mecatrail.validation.options import PhysicsOptions

#: The issue's bound on wheel rates, v and omega, in percent of the ideal model's peak.
_BOUND = 10.0
_OVERLAP = dataclasses.replace(DYNAMIC_OPTIONS, changeover="overlap")


def _worst(comparison: object) -> dict[str, float]:
    out = {}
    for d in comparison.deviations:  # type: ignore[attr-defined]
        if d.percent is not None and (d.quantity.endswith("_dot") or d.quantity in ("v", "omega")):
            out[d.quantity] = d.percent
    return out


def _balance(options: PhysicsOptions, plan: str, t_end: float) -> object:
    train, masses = split_parameters(preset("four-mecanum"), None)
    pm = compile_model(train, options, masses=split_masses(train, masses, options))
    names = [torque_name(w) for w in pm.driven]
    times = sample_times(t_end, 0.01)
    plan_torques = torque_plan(tuple(names), plan, 0.1, 1.0)
    schedule = {
        n: np.array([f(float(t)) if callable(f) else f for t in times])
        for n, f in plan_torques.items()
    }
    meter = EnergyMeter(pm)
    run(pm, times, schedule, {}, controls=names, observer=meter)
    return meter.balance()


def test_the_energy_accounting_closes_and_finds_the_double_contacts() -> None:
    """Measured (0.5 s, ``constant``): closure 1e-4 of the work; with both rollers touching
    the contacts take 0.05 of the work (0.01 along the roller axis), with one roller 0.002."""
    both = _balance(_OVERLAP, "constant", 0.5)
    one = _balance(DYNAMIC_OPTIONS, "constant", 0.5)
    for b in (both, one):
        assert b.closure < 0.01  # type: ignore[attr-defined]
        assert b.motors > 0.1  # type: ignore[attr-defined]
    # the balance is not trivially closed: leaving out the contacts would miss it by far
    assert abs(both.residual - both.contacts) > 0.02 * both.motors  # type: ignore[attr-defined]
    assert -both.contacts > 5 * -one.contacts  # type: ignore[attr-defined]


def test_the_energy_accounting_misses_no_term() -> None:
    """``varying`` (0.5 s), where every term is large: the balance closes to 1e-3 of the work
    (measured 7e-5 with one roller per wheel, 2e-4 with every roller), and each term is larger
    than that, so leaving any one out (or getting its sign wrong) fails. Measured, one roller:
    along 0.4 %, across 1.4 %, normal 0.6 %, roller damping 4.6 %, gravity 1.0 % of the work
    (every roller: 27 %, 1.1 %, 13 %, 5.1 %, gravity 0.2 %, not checked)."""
    terms_of = ("along", "across", "normal", "roller_damping")
    for options, names in ((DYNAMIC_OPTIONS, (*terms_of, "gravity")), (_OVERLAP, terms_of)):
        b = _balance(options, "varying", 0.5)
        assert b.closure < 1e-3, b.as_dict()  # type: ignore[attr-defined]
        terms = b.as_dict()  # type: ignore[attr-defined]
        for name in names:
            assert abs(terms[name]) > 2e-3 * abs(terms["motors"]), (name, terms)


@pytest.mark.parametrize(
    ("train", "plan"),
    [
        ("four-mecanum", "equal"),
        ("four-mecanum", "constant"),
        ("four-mecanum", "varying"),
    ],
)
def test_every_torque_plan_agrees_with_one_roller_per_wheel(train: str, plan: str) -> None:
    scenario = preset(train)
    resistance = contact_resistance(scenario.train, DYNAMIC_OPTIONS)
    worst = _worst(compare_dynamics(scenario, plan, t_end=1.0, resistance=resistance))
    assert worst and max(worst.values()) < _BOUND, worst


def test_the_rollers_resistance_is_what_is_left_at_a_high_torque() -> None:
    """``constant`` at 0.3 N m (measured): without the resistance v 10.9 %, with it 1.9 %."""
    scenario = preset("four-mecanum")
    plain = compare_dynamics(scenario, "constant", level=0.3, t_end=1.0)
    resistance = contact_resistance(scenario.train, DYNAMIC_OPTIONS)
    better = compare_dynamics(
        scenario, "constant", level=0.3, t_end=1.0, resistance=resistance, reuse=plain
    )
    assert plain.deviation("v").percent > 7.0  # type: ignore[operator]
    assert better.deviation("v").percent < 0.5 * plain.deviation("v").percent  # type: ignore[operator]


@pytest.mark.slow
def test_the_trailer_agrees_with_its_tread_scrub() -> None:
    """``four-mecanum-trailer``, ``equal``, 0.1 N m (measured): with the resistance wheel
    rates 0.6-2.4 %, v 0.2 %, omega 1.7 % (the case the share was identified on); with the
    full Coulomb moment of equally loaded
    edges (share 1, smoothing 0.05 rad/s, the resistance before the share was identified)
    omega 10.8 %; without any tread scrub omega 70.8 %."""
    scenario = preset("four-mecanum-trailer")
    resistance = contact_resistance(scenario.train, DYNAMIC_OPTIONS)
    assert resistance.tread_scrub == DYNAMIC_OPTIONS.friction * TREAD_SCRUB_SHARE < 1.0
    right = compare_dynamics(scenario, "equal", t_end=1.0, resistance=resistance)
    full = dataclasses.replace(resistance, tread_scrub=DYNAMIC_OPTIONS.friction, yaw_smoothing=0.05)
    coulomb = _worst(compare_dynamics(scenario, "equal", t_end=1.0, resistance=full, reuse=right))
    plain = _worst(compare_dynamics(scenario, "equal", t_end=1.0, reuse=right))
    worst = _worst(right)
    assert max(worst.values()) < _BOUND, worst
    assert worst["omega"] < 0.5 * _BOUND, worst
    assert coulomb["omega"] > _BOUND, coulomb
    assert plain["omega"] > 4 * _BOUND, plain


@pytest.mark.slow
def test_the_trailers_constant_plan_agrees_with_its_tread_scrub() -> None:
    """Measured: wheel rates 1.1-2.9 %, v 0.5 %, omega 1.3 % (share 1: 1.2-3.4 %, 0.9 %,
    3.1 %; without the resistance 5.0-30.0 %, 30.7 %, 36.7 %)."""
    scenario = preset("four-mecanum-trailer")
    resistance = contact_resistance(scenario.train, DYNAMIC_OPTIONS)
    worst = _worst(compare_dynamics(scenario, "constant", t_end=1.0, resistance=resistance))
    assert max(worst.values()) < _BOUND, worst


@pytest.mark.slow
@pytest.mark.parametrize("plan", ["constant", "varying"])
def test_the_trailer_agrees_at_a_torque_level_it_was_not_set_on(plan: str) -> None:
    """0.3 N m (measured, with the resistance): ``constant`` 0.9-3.7 % / 0.4 % / 1.3 %,
    ``varying`` 1.3-3.3 % / 1.4 % / 7.8 %; without it 5.9-13.9 / 16.0 / 11.6 and
    2.6-19.7 / 16.7 / 23.9 (each above 10 %: the check can fail)."""
    scenario = preset("four-mecanum-trailer")
    resistance = contact_resistance(scenario.train, DYNAMIC_OPTIONS)
    right = compare_dynamics(scenario, plan, level=0.3, t_end=1.0, resistance=resistance)
    plain = _worst(compare_dynamics(scenario, plan, level=0.3, t_end=1.0, reuse=right))
    worst = _worst(right)
    assert max(worst.values()) < _BOUND, worst
    assert max(plain.values()) > _BOUND, plain


@pytest.mark.slow
@pytest.mark.parametrize(
    ("plan", "level"),
    [("varying", 0.1), ("follow", 0.1), ("reverse-follow", 0.1), ("equal", 0.2)],
)
def test_every_trailer_plan_agrees_with_its_tread_scrub(plan: str, level: float) -> None:
    """The trailer's other plans at 0.1 N m, and 0.2 N m, a level nothing was identified or
    chosen on (measured, with the resistance; without it, in brackets): ``varying`` 2.6-4.2 /
    3.3 / 7.2 % (omega 13.6 %), ``follow`` (a follow plan's torques, forwards) 0.6-2.4 / 1.0 /
    1.9 % (omega 63.1 %), ``reverse-follow`` 0.7-2.3 / 1.0 / 3.0 % (omega 23.9 %), ``equal``
    at 0.2 N m 0.5-2.4 / 0.5 / 4.1 %; each fails the bound without the resistance."""
    scenario = preset("four-mecanum-trailer")
    resistance = contact_resistance(scenario.train, DYNAMIC_OPTIONS)
    right = compare_dynamics(scenario, plan, level=level, t_end=1.0, resistance=resistance)
    plain = _worst(compare_dynamics(scenario, plan, level=level, t_end=1.0, reuse=right))
    worst = _worst(right)
    assert max(worst.values()) < _BOUND, worst
    assert max(plain.values()) > _BOUND, plain


@pytest.mark.slow
def test_below_the_tested_levels_the_wheels_roller_count_decides_not_the_friction() -> None:
    """The trailer's ``varying`` plan at 0.03 N m fails with 12 rollers per wheel (omega
    79.8 %, measured), the same with both models' friction at 0.5 or 2 (79.8 %: not a
    friction threshold), and holds to 10 % with 24 rollers (1.3-1.8 / 1.0 / 5.1 %; 16
    rollers: omega 38.1 %): the low-torque failure is the contact model's coarse wheel
    (docs/validation.md, Part 3, 7.; found by the review of issue 24)."""
    scenario = preset("four-mecanum-trailer")

    def worst(**change: object) -> dict[str, float]:
        options = dataclasses.replace(DYNAMIC_OPTIONS, **change)  # type: ignore[arg-type]
        resistance = contact_resistance(scenario.train, options)
        found = compare_dynamics(
            scenario, "varying", options, level=0.03, t_end=1.0, resistance=resistance
        )
        return _worst(found)

    twelve = worst()
    assert twelve["omega"] > 50.0, twelve
    slippery = worst(friction=0.5)
    assert abs(slippery["omega"] - twelve["omega"]) < 1.0, (slippery, twelve)
    fine = worst(rollers=24)
    assert max(fine.values()) < _BOUND, fine


def test_two_rollers_on_the_floor_fail_the_same_check() -> None:
    """The old contact model (every roller may touch): ``constant`` omega 61 % (measured)."""
    worst = _worst(compare_dynamics(preset("four-mecanum"), "constant", _OVERLAP, t_end=1.0))
    assert worst["omega"] > 4 * _BOUND


def test_changeover_is_checked() -> None:
    with pytest.raises(MecatrailError, match="changeover"):
        PhysicsOptions(changeover="both")


def test_a_contact_run_of_another_experiment_is_not_reused() -> None:
    """``reuse`` takes the contact run of the same plan, level, duration and options only: a
    run at 0.1 N m compared with the ideal model at 0.3 N m was a silently wrong table."""
    scenario = preset("four-mecanum")
    first = compare_dynamics(scenario, "equal", level=0.1, t_end=0.2)
    again = compare_dynamics(scenario, "equal", level=0.1, t_end=0.2, reuse=first)
    assert again.deviations == first.deviations
    for change in ({"level": 0.3}, {"plan": "constant"}, {"t_end": 0.1}, {"options": _OVERLAP}):
        kwargs = {"plan": "equal", "level": 0.1, "t_end": 0.2} | change
        with pytest.raises(MecatrailError, match="reuse"):
            compare_dynamics(scenario, reuse=first, **kwargs)  # type: ignore[arg-type]


def test_the_energy_meter_refuses_a_pyramidal_cone() -> None:
    """A pyramidal cone's constraint rows are not normal and tangential forces: the split
    read them as such (along-axis friction doing +0.015 J of work, closure 3.7 %)."""
    options = dataclasses.replace(DYNAMIC_OPTIONS, cone="pyramidal")
    train, masses = split_parameters(preset("four-mecanum"), None)
    pm = compile_model(train, options, masses=split_masses(train, masses, options))
    with pytest.raises(MecatrailError, match="cone"):
        EnergyMeter(pm)


@pytest.mark.slow
def test_the_tread_resists_the_yaw_with_the_identified_share() -> None:
    """The contact model's tread-scrub moment (``EnergyMeter``: the tyres' patch spin over
    their yaw turn) on the motion the share was identified on (``equal``, 0.1 N m, 1 s): the
    two tyres' moment is ``TREAD_SCRUB_SHARE`` (0.95) of ``mu N t R / 2`` to 0.01 (measured
    0.950), not the full Coulomb moment of two equally loaded edges. Measured on the others
    (not checked): ``equal`` 0.03 / 0.3 N m 0.970 / 0.921, ``constant`` 0.03 / 0.1 / 0.3 N m
    0.977 / 0.948 / 0.933."""
    scenario = preset("four-mecanum-trailer")
    train, masses = split_parameters(scenario, None)
    options = DYNAMIC_OPTIONS
    pm = compile_model(train, options, masses=split_masses(train, masses, options))
    names = [torque_name(w) for w in pm.driven]
    times = sample_times(1.0, 0.01)
    schedule = {n: np.full(times.size, 0.1) for n in names}
    start = {name: value for name, value in scenario.initial}
    meter = EnergyMeter(pm)
    run(pm, times, schedule, start, controls=names, observer=meter)
    balance = meter.balance()
    loads = wheel_loads(train, masses)
    values = {symbol(p.name): p.value for p in train.parameters}
    moment = coulomb = 0.0  # the cart's two tyres: the load moving between them cancels
    for wheel in train.bodies[1].wheels:
        radius = float(sp.sympify(wheel.radius).subs(values))
        coulomb += options.friction * loads[wheel.name] * TREAD * radius / 2
        moment += balance.scrub_moment(wheel.name)
    assert balance.closure < 1e-3, balance.as_dict()
    assert abs(moment / coulomb - TREAD_SCRUB_SHARE) < 0.01, (moment, coulomb)
    assert moment / coulomb < 0.97, (moment, coulomb)


@pytest.mark.slow
def test_the_tread_share_follows_the_tread_width(monkeypatch: pytest.MonkeyPatch) -> None:
    """The contact model with its tyres' tread doubled (``t`` = 1, the generator's and the
    ideal model's): the share ``1 - k_t t`` = 0.90 (identified at ``t`` = 0.5) holds the
    trailer's ``equal`` plan at 0.1 N m to 10 % (measured 0.5-5.0 / 0.2 / 4.0 %, with the
    static moment; 0.3-5.5 / 0.4 / 4.4 % without it); the share of the narrow tread (0.95)
    misses it (omega 20.8 %)."""
    import mecatrail.validation.dynamics as dynamics
    import mecatrail.validation.mjcf as mjcf

    monkeypatch.setattr(mjcf, "TREAD", 1.0)
    monkeypatch.setattr(dynamics, "TREAD", 1.0)
    scenario = preset("four-mecanum-trailer")
    resistance = contact_resistance(scenario.train, DYNAMIC_OPTIONS)
    assert resistance.tread == 1.0
    assert resistance.tread_scrub == pytest.approx(DYNAMIC_OPTIONS.friction * 0.9)
    right = compare_dynamics(scenario, "equal", t_end=1.0, resistance=resistance)
    narrow = dataclasses.replace(resistance, tread_scrub=DYNAMIC_OPTIONS.friction * 0.95)
    wrong = _worst(compare_dynamics(scenario, "equal", t_end=1.0, resistance=narrow, reuse=right))
    worst = _worst(right)
    assert max(worst.values()) < _BOUND, worst
    assert wrong["omega"] > 1.5 * _BOUND, wrong


def test_a_tread_share_outside_its_range_is_refused() -> None:
    assert tread_scrub_share(0.5) == pytest.approx(0.95)
    for bad in (0.0, -0.5, 10.0, float("nan")):
        with pytest.raises(MecatrailError, match="tread"):
            tread_scrub_share(bad)


@pytest.mark.slow
def test_the_treads_static_moment_brings_the_trailer_closer_at_a_low_torque() -> None:
    """``equal`` at 0.03 N m -- the case ``TREAD_STRIBECK`` was chosen on (0.1 / 0.3 / 1.0
    rad/s were tried here), so a regression check, not a validation. Measured: with the
    tread's full moment at rest (``tread_static``) wheel rates 2.5-8.1 %, v 3.0 %, omega
    9.9 %; with the sliding moment at every yaw rate 3.6-10.5 %, 3.9 %, 9.8 %: every wheel
    rate and v 0.9-2.4 points closer (checked: 0.5), omega alike. Omega sits at the bound
    and is checked to 11 % only: the 10 % at 0.03 N m is an isolated point (``equal`` at
    0.02 / 0.04 / 0.05 / 0.06 N m: omega 63 / 12 / 29 / 10 %, docs/validation.md)."""
    scenario = preset("four-mecanum-trailer")
    resistance = contact_resistance(scenario.train, DYNAMIC_OPTIONS)
    assert resistance.tread_static == pytest.approx(1 / TREAD_SCRUB_SHARE)
    right = compare_dynamics(scenario, "equal", level=0.03, t_end=1.0, resistance=resistance)
    sliding = dataclasses.replace(resistance, tread_static=1.0)
    wrong = _worst(
        compare_dynamics(scenario, "equal", level=0.03, t_end=1.0, resistance=sliding, reuse=right)
    )
    worst = _worst(right)
    closer = {k: wrong[k] - v for k, v in worst.items() if k != "omega"}
    assert min(closer.values()) > 0.5, (worst, wrong)
    assert max(v for k, v in worst.items() if k != "omega") < 9.0, worst
    assert worst["omega"] < 1.1 * _BOUND, worst


def test_a_tread_shares_message_shows_a_plain_number() -> None:
    with pytest.raises(MecatrailError, match="tread") as info:
        tread_scrub_share(np.float64(20.0))
    assert "tread: 20.0 is not" in str(info.value), str(info.value)
    with pytest.raises(MecatrailError, match="tread"):
        tread_scrub_share(True)
