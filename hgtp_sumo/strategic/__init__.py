"""Strategic level: the feedback Stackelberg dynamic program (Fisac et al. 2019, Algorithm 1).

Public API: :func:`solve` (config -> :class:`ValueTable`), :func:`get_or_build` (content-addressed
cache), :class:`ValueTable` (value + gradient look-ups, one-step Boltzmann queries) and
:func:`interp_value_grad` (numba-callable multilinear interpolation). Settings live in
:class:`hgtp_sumo.config.strategic.StrategicConfig`. Importing this package compiles nothing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from .cache import get_or_build
    from .interp import interp_value_grad
    from .solve import solve
    from .table import ValueTable

__all__ = ["ValueTable", "get_or_build", "interp_value_grad", "solve"]


def __getattr__(name: str) -> Any:
    # lazy: importing hgtp_sumo.strategic must not import numba kernels
    if name == "solve":
        from .solve import solve
        return solve
    if name == "get_or_build":
        from .cache import get_or_build
        return get_or_build
    if name == "ValueTable":
        from .table import ValueTable
        return ValueTable
    if name == "interp_value_grad":
        from .interp import interp_value_grad
        return interp_value_grad
    raise AttributeError(name)
