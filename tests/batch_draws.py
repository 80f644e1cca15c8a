"""Random batches of a scenario and the mixed error of the batch tests (test_reduce, test_lift)."""

from __future__ import annotations

import numpy as np

from mecatrail.model.presets import Scenario


def mixed_error(q: np.ndarray, ref: np.ndarray) -> float:
    """``max |q - ref| / max(1, |ref|)``: absolute below 1, relative above (wheel angles)."""
    return float(np.max(np.abs(q - ref) / np.maximum(1.0, np.abs(ref))))


def random_draws(scenario: Scenario, n: int, seed: int) -> dict[str, dict[str, np.ndarray]]:
    """``n`` rows around ``scenario``: lengths and inputs +-20 %, angles shifted +-0.4 rad."""
    rng = np.random.default_rng(seed)
    train = scenario.train
    return {
        "parameters": {
            p.name: p.value * rng.uniform(0.8, 1.2, n) for p in train.parameters if p.unit == "m"
        },
        "inputs": {k: v * rng.uniform(0.8, 1.2, n) + 0.5 for k, v in scenario.inputs},
        "initial": {
            k: v + rng.uniform(-0.4, 0.4, n)
            for k, v in scenario.initial
            if k not in train.coordinates or not k.startswith(("x_S", "y_S"))
        },
    }
