"""The one finite difference (``numeric/difference.py``): exact for parabolas on an uneven
grid, the numbers of ``numpy.gradient(edge_order=2)``, first order with two samples."""

from __future__ import annotations

import numpy as np

from mecatrail.numeric.difference import gradient


def test_a_parabola_is_differentiated_exactly_on_an_uneven_grid() -> None:
    t = np.cumsum(np.r_[0.0, np.random.default_rng(3).uniform(0.01, 0.2, 40)])
    q = np.column_stack([3.0 - 2.0 * t + 0.7 * t**2, np.full_like(t, 5.0)])
    rates = gradient(q, t)
    np.testing.assert_allclose(rates[:, 0], -2.0 + 1.4 * t, rtol=0, atol=1e-11)
    np.testing.assert_allclose(rates[:, 1], 0.0, rtol=0, atol=1e-12)


def test_it_gives_numpys_numbers() -> None:
    rng = np.random.default_rng(8)
    t = np.cumsum(rng.uniform(0.001, 0.05, 200))
    q = np.column_stack([np.sin(7 * t), np.exp(t), t**3])
    expected = np.gradient(q, t, axis=0, edge_order=2)
    np.testing.assert_allclose(gradient(q, t), expected, rtol=1e-12, atol=1e-12)


def test_two_samples_give_the_difference_quotient() -> None:
    rates = gradient(np.array([[1.0, 0.0], [2.0, -3.0]]), np.array([0.5, 0.75]))
    assert rates.tolist() == [[4.0, -12.0], [4.0, -12.0]]
