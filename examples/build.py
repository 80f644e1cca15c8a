"""Write the example train files of this folder (run from the repository root).

The paper's systems are the presets, written as ``mecatrail preset NAME --output`` would;
two trains not in the paper are composed from parts here.

    .venv/bin/python examples/build.py
"""

from __future__ import annotations

import math
from pathlib import Path

from mecatrail.model import parts
from mecatrail.io import trainfile
from mecatrail.model.geometry import Body, Parameter, Train, omni
from mecatrail.model.presets import PRESETS, Scenario

HERE = Path(__file__).parent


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
    train = parts.train(parts.four_mecanum(), parts.trailers(2), values, "warehouse-tug")
    return Scenario(
        train,
        ("phi1_dot", "phi2_dot", "phi3_dot"),
        (("phi1_dot", 4.0), ("phi2_dot", 6.0), ("phi3_dot", 5.0)),
        (("psi", 0.0), ("alpha1", 0.0), ("alpha2", 0.0)),
        60.0,
        "warehouse tug: four Mecanum wheels with 30 deg rollers pulling two carts",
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
    )
    ((hitch, cart),) = parts.trailers(1)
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


def main() -> None:
    """Write every example file."""
    for name, scenario in PRESETS.items():
        trainfile.write(scenario, HERE / f"{name}.toml")
    trainfile.write(warehouse_tug(), HERE / "warehouse-tug.toml")
    trainfile.write(omni_cart(), HERE / "omni-cart.toml")


if __name__ == "__main__":
    main()
