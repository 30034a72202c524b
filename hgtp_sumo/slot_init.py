"""A faster ``__init__`` for frozen, slotted dataclasses built on every simulation step.

A frozen dataclass's generated ``__init__`` sets each field with ``object.__setattr__`` (its own
``__setattr__`` refuses), about 100 ns a field in CPython 3.11. :func:`slot_init` replaces it with
one of the same signature (the same parameters, defaults and ``default_factory`` calls) that writes
each field through its slot's descriptor, about half the cost. Everything else of the dataclass
(frozenness, equality, hashing, ``repr``, ``dataclasses.replace``, pickling) is left as it is.
"""

from __future__ import annotations

import dataclasses
from typing import TypeVar

T = TypeVar("T", bound=type)

_FACTORY = object()  # marks a parameter whose default comes from its field's default_factory


def slot_init(cls: T) -> T:
    """``cls`` (a ``@dataclass(frozen=True, slots=True)`` class) with the faster ``__init__``.

    Only plain fields are supported (no ``init=False``, keyword-only fields or ``__post_init__``):
    anything else raises ``TypeError`` at import, so the replacement never differs from the
    dataclass's own ``__init__``."""
    if not dataclasses.is_dataclass(cls) or "__slots__" not in cls.__dict__ or not cls.__dataclass_params__.frozen:
        raise TypeError(f"slot_init: {cls.__name__} is not a frozen, slotted dataclass")
    if hasattr(cls, "__post_init__"):
        raise TypeError(f"slot_init: {cls.__name__} has a __post_init__")
    ns: dict[str, object] = {"_FACTORY": _FACTORY}
    params: list[str] = []
    body: list[str] = []
    for f in dataclasses.fields(cls):
        if not f.init or f.kw_only:
            raise TypeError(f"slot_init: field {cls.__name__}.{f.name} is not a plain positional field")
        name = f.name
        ns[f"_set_{name}"] = cls.__dict__[name].__set__
        if f.default is not dataclasses.MISSING:
            ns[f"_default_{name}"] = f.default
            params.append(f"{name}=_default_{name}")
        elif f.default_factory is not dataclasses.MISSING:
            ns[f"_factory_{name}"] = f.default_factory
            params.append(f"{name}=_FACTORY")
            body.append(f"    if {name} is _FACTORY:\n        {name} = _factory_{name}()")
        else:
            params.append(name)
        body.append(f"    _set_{name}(self, {name})")
    src = f"def __init__(self, {', '.join(params)}):\n" + "\n".join(body or ["    pass"]) + "\n"
    exec(compile(src, f"<slot_init {cls.__qualname__}>", "exec"), ns)  # noqa: S102 - built from the field names only
    init = ns["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__module__ = cls.__module__
    init.__doc__ = cls.__init__.__doc__
    init.__annotations__ = dict(cls.__init__.__annotations__)
    cls.__init__ = init
    return cls
