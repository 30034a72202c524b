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
    """Accumulates the wall time [s] and the number of SUMO API calls made through its wrappers."""

    __slots__ = ("total_s", "calls")

    def __init__(self) -> None:
        self.total_s = 0.0
        self.calls = 0

    def reset(self) -> None:
        self.total_s = 0.0
        self.calls = 0

    def wrap(self, fn: Callable) -> Callable:
        """``fn`` timed: the same arguments, result and exceptions."""
        clock = time.perf_counter
        timer = self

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

    def __init__(self, target: Any, timer: CallTimer, depth: int) -> None:
        self._target, self._timer, self._depth = target, timer, depth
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
            out = _Proxy(value, self._timer, 1)  # a domain: libsumo's are classes, TraCI's objects
        elif callable(value) and not isinstance(value, type):
            out = self._timer.wrap(value)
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
