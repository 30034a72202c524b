"""Time spent inside SUMO's API, apart from ours: a thin timing wrapper around the backend's API.

A :class:`CallTimer` given to a :class:`~hgtp_sumo.sim.backend.BackendSpec` (``timer=``) wraps
every function the session takes from the API object (``api.vehicle.getSpeed``, the per-step
functions of :meth:`~hgtp_sumo.sim.backend.Backend.raw`, ``simulation.step``, ...) so that each
call adds its wall time to :attr:`CallTimer.total_s` and counts in :attr:`CallTimer.calls`. Used by
the benchmarks only: without a timer the backend hands out the API's own functions, so a normal
run pays nothing. The wrapper itself costs some time per call outside the timed region
(:func:`wrapper_overhead_s` measures it, so a benchmark can charge it to neither side).
"""

from __future__ import annotations

import time
from typing import Any, Callable


class CallTimer:
    """Accumulates the wall time [s] and the number of SUMO API calls made through its wrappers.

    With ``per_step``, the wrapper of SUMO's step (``step=True`` in :meth:`wrap`) also appends
    ``(clock [s], total_s [s], calls)`` to :attr:`steps` as each step returns: the interval between
    two marks is one step of the caller's loop, and the differences of the other two its SUMO
    time and calls."""

    __slots__ = ("total_s", "calls", "steps")

    def __init__(self, per_step: bool = False) -> None:
        self.total_s = 0.0
        self.calls = 0
        self.steps: list[tuple[float, float, int]] | None = [] if per_step else None

    def reset(self) -> None:
        self.total_s = 0.0
        self.calls = 0
        if self.steps is not None:
            self.steps = []

    def wrap(self, fn: Callable, step: bool = False) -> Callable:
        """``fn`` timed: the same arguments, result and exceptions; ``step``: ``fn`` is SUMO's step
        (marked in :attr:`steps` when the timer keeps them)."""
        clock = time.perf_counter
        timer = self
        if step and self.steps is not None:
            def timed_step(*args, **kwargs):
                t0 = clock()
                try:
                    return fn(*args, **kwargs)
                finally:
                    t1 = clock()
                    timer.total_s += t1 - t0
                    timer.calls += 1
                    timer.steps.append((t1, timer.total_s, timer.calls))

            return timed_step

        def timed(*args, **kwargs):
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                timer.total_s += clock() - t0
                timer.calls += 1

        return timed

    def proxy(self, api: Any) -> Any:
        """``api`` (the libsumo module or a TraCI connection) with its domains' functions timed."""
        return _Proxy(api, self, depth=0)


_PLAIN = (int, float, str, bytes, tuple, list, dict)


class _Proxy:
    """Attribute access forwarded to the wrapped object: the domains one level down (``vehicle``,
    ``simulation``, ...: classes of static functions in libsumo, objects in TraCI) are proxied
    too, their functions timed; exceptions, classes below the domains and plain values are
    returned as they are."""

    def __init__(self, target: Any, timer: CallTimer, depth: int, domain: str = "") -> None:
        self._target, self._timer, self._depth, self._domain = target, timer, depth, domain
        self._cache: dict[str, Any] = {}

    def __getattr__(self, name: str) -> Any:
        try:
            return self._cache[name]
        except KeyError:
            pass
        value = getattr(self._target, name)
        if name.startswith("__") or (isinstance(value, type) and issubclass(value, BaseException)):
            out = value
        elif self._depth == 0 and (isinstance(value, type) or not (callable(value) or isinstance(value, _PLAIN))):
            out = _Proxy(value, self._timer, 1, name)  # a domain: libsumo's are classes, TraCI's objects
        elif callable(value) and not isinstance(value, type):
            step = (self._domain, name) == ("simulation", "step") or (self._depth == 0 and name == "simulationStep")
            out = self._timer.wrap(value, step=step)
        else:
            out = value
        self._cache[name] = out
        return out


def wrapper_overhead_s(n: int = 200_000) -> float:
    """Wall time [s] one timed call costs beyond the call itself, outside the timed region (best
    of 3 over ``n`` calls of a trivial builtin, wrapped minus bare)."""
    timer = CallTimer()
    bare = abs
    timed = timer.wrap(abs)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            bare(-1)
        t1 = time.perf_counter()
        timer.reset()
        for _ in range(n):
            timed(-1)
        t2 = time.perf_counter()
        # the timed region's share is in timer.total_s; the rest beyond the bare loop is the wrapper's
        best = min(best, ((t2 - t1) - timer.total_s - (t1 - t0)) / n)
    return max(best, 0.0)
