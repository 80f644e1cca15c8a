"""Write the example train files of this folder (run from the repository root).

The paper's systems are the presets, written as ``mecatrail preset NAME --output`` would;
five trains not in the paper are composed from parts here. The writer keeps no comments;
:data:`NOTES` are put above a table of a file (:func:`text`).

    .venv/bin/python examples/build.py
"""

from __future__ import annotations

import math
from pathlib import Path

from mecatrail.model import parts
from mecatrail.io import trainfile
from mecatrail.model.geometry import Body, Parameter, Train, mecanum, omni
from mecatrail.model.presets import PRESETS, Scenario

HERE = Path(__file__).parent

#: The tug's mass parameters. It is no real product, so they are estimates for a machine of
#: its size, each from a uniform body: the tug a 0.70 m x 0.60 m box of 80 kg (wheels, drives
#: and batteries included), J = m (a^2 + b^2) / 12; each cart a 1.2 m x 0.8 m platform cart of
#: 50 kg (lightly loaded) centred on its axle; a 152 mm Mecanum wheel a 1.2 kg disc and a
#: 100 mm cart wheel a 0.4 kg disc, J_w = m R^2 / 2. No wheel friction (c_w = 0).
TUG_MASSES = {
    "m_C": 80.0,
    "J_C": 80.0 * (0.70**2 + 0.60**2) / 12,
    "J_wC": 1.2 * 0.076**2 / 2,
    **{
        name: value
        for k in (1, 2)
        for name, value in (
            (f"m_S{k}", 50.0),
            (f"J_S{k}", 50.0 * (1.2**2 + 0.8**2) / 12),
            (f"J_wS{k}", 0.4 * 0.05**2 / 2),
        )
    },
}

#: Comments above a table of a written file: ``{file stem: {table header: comment}}``.
NOTES = {
    "warehouse-tug": {
        "[masses]": (
            "# Estimated masses (the tug is no real product; examples/build.py, TUG_MASSES):\n"
            "# the tug a uniform 0.70 m x 0.60 m box of 80 kg, J_C = m (a^2 + b^2) / 12; each\n"
            "# cart a 1.2 m x 0.8 m platform cart of 50 kg centred on its axle; wheels discs,\n"
            "# J_w = m R^2 / 2, of 1.2 kg (152 mm Mecanum) and 0.4 kg (100 mm cart wheel).\n"
        )
    }
}


def text(name: str, scenario: Scenario) -> str:
    """The train file of ``scenario`` as written to ``name.toml``: the writer's text, with
    the :data:`NOTES` of ``name`` above their tables."""
    written = trainfile.dumps(scenario)
    for header, note in NOTES.get(name, {}).items():
        written = written.replace(f"\n{header}\n", f"\n{note}{header}\n", 1)
    return written


def warehouse_tug() -> Scenario:
    """Four Mecanum wheels with 30-degree rollers pulling two carts."""
    values = {
        "R_C": 0.076,
        "rho": 0.25,
        "l_C": 0.22,
        "delta": math.pi / 6,
        "b_C": 0.40,
        "b_S1": 0.60,
        "l_S1": 0.30,
        "R_S1": 0.05,
        "b_T2": 0.45,
        "b_S2": 0.60,
        "l_S2": 0.30,
        "R_S2": 0.05,
    }
    # outlines: the tug a 0.70 m x 0.60 m box about C, each cart a 1.0 m x 0.8 m platform
    # about its axle (short of the hitch 0.60 m ahead and clear of the next cart)
    tug = parts.four_mecanum(outline=parts.rectangle(0.70, 0.60))
    carts = parts.trailers(2, parts.rectangle(1.0, 0.8))
    train = parts.train(tug, carts, values, "warehouse-tug")
    return Scenario(
        train,
        ("phi1_dot", "phi2_dot", "phi3_dot"),
        (("phi1_dot", 4.0), ("phi2_dot", 6.0), ("phi3_dot", 5.0)),
        (("psi", 0.0), ("alpha1", 0.0), ("alpha2", 0.0)),
        60.0,
        "warehouse tug: four Mecanum wheels with 30 deg rollers pulling two carts",
        tuple(TUG_MASSES.items()),
    )


def _hexagon(radius: float) -> parts.Outline:
    """A regular hexagon of circumradius ``radius`` about the reference point, a vertex
    ahead: the outline of a round base."""
    return parts.polygon(
        [
            (round(radius * math.cos(k * math.pi / 3), 9), round(radius * math.sin(k * math.pi / 3), 9))
            for k in range(6)
        ]
    )


def omni_cart() -> Scenario:
    """A three-wheel omni base (wheels 120 degrees apart) with an off-axle cart."""
    base = Body(
        "C",
        "psi",
        tuple(
            omni(
                f"phi{k + 1}",
                (f"r_C*cos({a})", f"r_C*sin({a})"),
                "R_C",
                heading=f"{a} + pi/2",
            )
            for k, a in enumerate(("0", "2*pi/3", "4*pi/3"))
        ),
        _hexagon(0.30),  # a round base over its wheels (0.20 m out, radius 0.05 m)
    )
    ((hitch, cart),) = parts.trailers(1, parts.rectangle(0.6, 0.6))  # a cart about its axle
    values = {"R_C": 0.05, "b_C": 0.30, "b_S": 0.50, "l_S": 0.25, "R_S": 0.06}
    params = (
        *parts.parameters(values),
        Parameter("r_C", 0.20, "m", "distance of the omni wheels from C"),
    )
    train = Train((base, cart), (hitch,), params, "omni-cart")
    return Scenario(
        train,
        ("phi1_dot", "phi2_dot", "phi3_dot"),
        (("phi1_dot", 2.0), ("phi2_dot", -1.0), ("phi3_dot", 0.5)),
        (("psi", 0.0), ("alpha", 0.3)),
        30.0,
        "three-wheel omni base (wheels 120 deg apart) with an off-axle cart",
    )


def kiwi_mecanum() -> Scenario:
    """Three Mecanum wheels 120 degrees apart (positions with sqrt(3)), roller angle
    ``delta`` kept symbolic: the robot of issue 14, part 3."""
    corners = (("r_C", "0"), ("-r_C/2", "sqrt(3)*r_C/2"), ("-r_C/2", "-sqrt(3)*r_C/2"))
    headings = ("pi/2", "7*pi/6", "11*pi/6")
    base = Body(
        "C",
        "psi",
        tuple(
            mecanum(f"phi{k + 1}", corner, "R_C", "delta", heading=heading)
            for k, (corner, heading) in enumerate(zip(corners, headings, strict=True))
        ),
        _hexagon(0.30),
    )
    params = (
        *parts.parameters({"R_C": 0.05, "delta": math.pi / 4}),
        Parameter("r_C", 0.20, "m", "distance of the wheels from C"),
    )
    return Scenario(
        Train((base,), (), params, "kiwi-mecanum"),
        ("phi1_dot", "phi2_dot", "phi3_dot"),
        (("phi1_dot", 2.0), ("phi2_dot", -1.0), ("phi3_dot", 0.5)),
        (("psi", 0.0),),
        5.0,
        "three Mecanum wheels 120 deg apart, roller angle delta symbolic",
    )


def six_mecanum() -> Scenario:
    """Six Mecanum wheels in three axles at ``x = rho, 0, -rho``, the rollers alternating
    from axle to axle: front-left ``-delta``, front-right ``+delta`` (as in the paper), the
    middle axle the other way round, the rear axle like the front."""
    wheels = []
    for k, x in enumerate(("rho", "0", "-rho")):
        sign = "-" if k % 2 == 0 else ""
        other = "" if k % 2 == 0 else "-"
        wheels.append(mecanum(f"phi{2 * k + 1}", (x, "l_C"), "R_C", f"{sign}delta"))
        wheels.append(mecanum(f"phi{2 * k + 2}", (x, "-l_C"), "R_C", f"{other}delta"))
    values = {"R_C": 0.05, "rho": 0.3, "l_C": 0.25, "delta": math.pi / 4}
    body = Body("C", "psi", tuple(wheels), parts.rectangle(0.74, 0.56))
    train = Train((body,), (), parts.parameters(values), "six-mecanum")
    return Scenario(
        train,
        ("phi1_dot", "phi2_dot", "phi3_dot"),
        (("phi1_dot", 4.0), ("phi2_dot", 6.0), ("phi3_dot", 5.0)),
        (("psi", 0.0),),
        10.0,
        "six Mecanum wheels in three axles, rollers alternating",
    )


def three_trailer() -> Scenario:
    """The paper's four-Mecanum robot pulling three off-axle trailers."""
    values = {"R_C": 0.05, "rho": 0.3, "l_C": 0.25, "delta": math.pi / 4, "b_C": 0.4}
    for k in range(1, 4):
        values |= {f"b_S{k}": 0.5, f"l_S{k}": 0.25, f"R_S{k}": 0.06}
        if k > 1:
            values[f"b_T{k}"] = 0.35
    lead = parts.four_mecanum(outline=parts.rectangle(0.74, 0.56))
    carts = parts.trailers(3, parts.rectangle(0.6, 0.6))
    train = parts.train(lead, carts, values, "three-trailer")
    return Scenario(
        train,
        ("phi1_dot", "phi2_dot", "phi3_dot"),
        (("phi1_dot", 4.0), ("phi2_dot", 6.0), ("phi3_dot", 5.0)),
        (("psi", 0.0), ("alpha1", 0.1), ("alpha2", -0.1), ("alpha3", 0.05)),
        20.0,
        "four Mecanum wheels pulling three off-axle trailers",
    )


def main() -> None:
    """Write every example file."""
    for name, scenario in PRESETS.items():
        trainfile.write(scenario, HERE / f"{name}.toml")
    for name, make in BUILT.items():
        (HERE / f"{name}.toml").write_text(text(name, make()), encoding="utf-8")


#: The trains not in the paper, by file stem.
BUILT = {
    "warehouse-tug": warehouse_tug,
    "omni-cart": omni_cart,
    "kiwi-mecanum": kiwi_mecanum,
    "six-mecanum": six_mecanum,
    "three-trailer": three_trailer,
}


if __name__ == "__main__":
    main()
