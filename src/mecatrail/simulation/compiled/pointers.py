"""A train's kernel functions as numba first-class function pointers, for the linked path.

The linked integrator (the template as it is, :mod:`mecatrail.simulation.compiled.shared`)
takes a :class:`KernelFunctions` as its first argument. Its numba type is the same for every
train: five ``FunctionType`` pointers with the fixed signatures below (all arrays
``float64``, one-dimensional, C-contiguous), so the integrator is compiled once and loaded
from numba's cache afterwards; a new train compiles only its own five small functions, for
exactly these signatures.

.. math::

    \\texttt{prepare}(p, u, c), \\quad \\texttt{rhs}(y, c, \\dot y), \\quad
    \\texttt{close}(q, p), \\quad \\texttt{anchor}(q, p, c), \\quad
    \\texttt{complete}(q, q_0, p, c, t)
"""

from __future__ import annotations

import warnings
from types import ModuleType
from typing import NamedTuple

from numba import types
from numba.core.errors import NumbaExperimentalFeatureWarning
from numba.core.types.function_type import CompileResultWAP
from numba.extending import typeof_impl

_VEC = types.float64[::1]

#: The signature of each kernel function (see the module docstring).
SIGNATURES = {
    "prepare": types.void(_VEC, _VEC, _VEC),
    "rhs": types.void(_VEC, _VEC, _VEC),
    "close": types.void(_VEC, _VEC),
    "anchor": types.void(_VEC, _VEC, _VEC),
    "complete": types.void(_VEC, _VEC, _VEC, _VEC, types.float64),
}

# numba marks first-class functions experimental; they are what the linked path is.
warnings.filterwarnings(
    "ignore", message="First-class function type", category=NumbaExperimentalFeatureWarning
)


class KernelFunctions(NamedTuple):
    """The five kernel functions of a train (wrapper addresses of their compiled code)."""

    prepare: CompileResultWAP
    rhs: CompileResultWAP
    close: CompileResultWAP
    anchor: CompileResultWAP
    complete: CompileResultWAP


_TYPE = types.NamedTuple([types.FunctionType(s) for s in SIGNATURES.values()], KernelFunctions)


@typeof_impl.register(KernelFunctions)
def _typeof_kernel_functions(value: KernelFunctions, context: object) -> types.Type:
    """The one numba type of every train's functions, without inspecting them per call."""
    return _TYPE


def kernel_functions(module: ModuleType) -> KernelFunctions:
    """Compile (or load from numba's cache) the kernel functions of a generated module for
    :data:`SIGNATURES` and wrap them as first-class function pointers."""
    found = {}
    for name, signature in SIGNATURES.items():
        dispatcher = getattr(module, name)
        dispatcher.compile(signature)
        found[name] = CompileResultWAP(dispatcher.get_compile_result(signature))
    return KernelFunctions(**found)
