"""C code of a train's derived model for a controller: ``NAME.h`` and ``NAME.c``.

``write_c(source, directory, prefix=None)`` writes the kinematics of ``mt.wheel_rates``,
``mt.twist``, ``simulate``'s :math:`\\dot q = G(q)\\,u` and one interval of
``mecatrail odometry`` as C99 (``libm`` only, no allocation, no globals, reentrant), printed
by SymPy's C printer from the one derivation (:mod:`mecatrail.export.cmodel`): the header
by :mod:`mecatrail.export.cheader`, the source by :mod:`mecatrail.export.csource`. The
names start with the prefix, by default the train's name as a C identifier
(``four_mecanum_trailer``). docs/export.md shows how a controller uses them.
"""

from __future__ import annotations

import os
from pathlib import Path

from mecatrail.core.errors import MecatrailError
from mecatrail.export.cheader import header
from mecatrail.export.cmodel import c_model
from mecatrail.export.cprint import c_identifier, identifier_problem
from mecatrail.export.csource import source as c_source
from mecatrail.model.source import Source, as_scenario


def check_prefix(prefix: str) -> str:
    """``prefix`` if it can begin the C names, else a :class:`MecatrailError` naming it."""
    if not isinstance(prefix, str):
        raise MecatrailError(
            f"--prefix: {prefix!r} is not a string",
            field="prefix",
            value=repr(prefix),
            allowed="a C identifier that is not a keyword",
        )
    problem = identifier_problem(prefix)
    if problem is not None:
        raise MecatrailError(
            f"--prefix: {prefix!r} {problem}; give a C identifier that is not a keyword "
            "(letters, digits and _, not starting with a digit)",
            field="prefix",
            value=prefix,
            allowed="a C identifier that is not a keyword",
        )
    return prefix


def c_code(source: Source, prefix: str | None = None) -> tuple[str, str, str]:
    """The prefix and the texts of ``NAME.h`` and ``NAME.c`` of ``source``'s train.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`.
    prefix
        The names' prefix; default the train's name as a C identifier.

    Returns
    -------
    tuple
        ``(prefix, header text, source text)``.
    """
    scenario = as_scenario(source, "export")
    name = check_prefix(prefix) if prefix is not None else c_identifier(scenario.train.name)
    for parameter in scenario.train.parameters:  # each is a member of NAME_params
        problem = identifier_problem(parameter.name)
        if problem is not None:
            raise MecatrailError(
                f"C export: parameter {parameter.name!r} {problem}, so it cannot be a member "
                "of the parameters struct; rename it in the train file",
                field="parameters",
                value=parameter.name,
                allowed="parameter names that are C identifiers and not keywords",
            )
    model = c_model(scenario)
    version = _version()
    return name, header(model, name, version), c_source(model, name, version)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("mecatrail")
    except PackageNotFoundError:  # pragma: no cover - run from a source tree
        return "(source tree)"


def write_c(
    source: Source, directory: str | os.PathLike[str], prefix: str | None = None
) -> list[Path]:
    """Write ``directory/NAME.h`` and ``directory/NAME.c``, the C code of the train's
    kinematics (module docstring; docs/export.md).

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`.
    directory
        Where to write; made if missing.
    prefix
        The C names' prefix and the files' stem; default the train's name as a C
        identifier (``four_mecanum_trailer``).

    Returns
    -------
    list of Path
        The header and the source written.

    Raises
    ------
    MecatrailError
        For a prefix that is not a C identifier or is a keyword, a parameter whose name is
        a C keyword, or a directory that cannot be made or written.
    """
    if prefix is not None:
        check_prefix(prefix)
    target = Path(directory)
    name, h_text, c_text = c_code(source, prefix)
    paths = [target / f"{name}.h", target / f"{name}.c"]
    try:
        target.mkdir(parents=True, exist_ok=True)
        for path, text in zip(paths, (h_text, c_text), strict=True):
            path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise MecatrailError(
            f"--c: cannot write to {str(directory)!r} ({exc.strerror or exc})",
            field="--c",
            value=str(directory),
            allowed="a directory that can be made and written",
        ) from exc
    return paths
