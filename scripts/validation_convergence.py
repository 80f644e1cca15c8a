"""Convergence of the contact model: deviation against rollers, time step and friction.

Run: ``.venv/bin/python scripts/validation_convergence.py [MOTION] [T_END]``; prints a
Markdown table (the one in docs/validation.md).
"""

from __future__ import annotations

import sys
import time

from mecatrail.model.presets import preset
from mecatrail.validation.compare import compare
from mecatrail.validation.options import PhysicsOptions


def main() -> None:
    motion = sys.argv[1] if len(sys.argv) > 1 else "sideways"
    t_end = float(sys.argv[2]) if len(sys.argv) > 2 else 4.0
    scenario = preset("four-mecanum")
    cases: list[tuple[str, PhysicsOptions]] = []
    cases += [(f"rollers={n}", PhysicsOptions(rollers=n)) for n in (6, 8, 12, 16, 24)]
    cases += [
        (f"timestep={h:g}", PhysicsOptions(timestep=h, solref=(max(0.01, 2 * h), 1.0)))
        for h in (0.002, 0.0005, 0.00025)
    ]
    cases += [(f"mass_roller={m:g}", PhysicsOptions(mass_roller=m)) for m in (0.002, 0.2)]
    cases += [(f"friction={mu:g}", PhysicsOptions(friction=mu)) for mu in (0.3, 0.1, 0.05, 0.02)]
    print(f"four-mecanum, motion {motion}, {t_end:g} s at 0.2 m/s\n")
    print(
        "| case | C max [% of distance] | C final [m] | psi max [rad] | slip rms [m/s] | wall [s] |"
    )
    print("|---|---|---|---|---|---|")
    for label, options in cases:
        start = time.perf_counter()
        c = compare(scenario, motion, options, t_end=t_end)
        wall = time.perf_counter() - start
        pos, psi = c.deviation("C"), c.deviation("psi")
        slip = max(s["rms"] for s in c.slip.values())
        print(
            f"| {label} | {pos.percent:.2f} | {pos.final:.4f} | {psi.max:.4f} | {slip:.4f} "
            f"| {wall:.1f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
