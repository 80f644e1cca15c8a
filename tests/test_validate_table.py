"""The text table of ``mecatrail validate``: the train's name as written, and columns that
stay aligned for long quantity names (a two-cart train's ``theta1_1_dot``) and long values."""

from __future__ import annotations

import dataclasses

import mecatrail as mt
from mecatrail.validation.compare import Deviation, compare
from mecatrail.validation.options import PhysicsOptions


def test_the_table_keeps_the_name_and_its_columns_aligned() -> None:
    scenario = mt.preset("four-mecanum-trailer")
    renamed = dataclasses.replace(scenario.train, name="my-tug")
    scenario = dataclasses.replace(scenario, train=renamed)
    result = compare(scenario, "sideways", PhysicsOptions(rollers=4), t_end=0.1)
    long = (
        Deviation("theta12_34_dot", "rad/s", 0.8034, 0.05, 0.0003324, None),
        Deviation("C", "m", 0.008444, 0.1, 0.0084441234, 55.85),
        Deviation("psi", "rad", 0.0003324, 0.1, 0.0003324, None),
    )
    lines = dataclasses.replace(result, deviations=long).table().splitlines()
    assert lines[0].startswith("my-tug / sideways: ")
    header, rows = lines[1], lines[2:5]
    assert all(len(row) == len(header) for row in rows), [header, *rows]  # right-aligned
    for row in rows:  # each field ends where its heading ends
        for heading in ("max deviation", "at [s]", "final"):
            end = header.index(heading) + len(heading)
            assert row[end - 1] != " " and (end == len(row) or row[end] == " "), (heading, row)
