"""A faster constructor for frozen, slotted dataclasses built on every simulation step.

A frozen dataclass's generated ``__init__`` sets each field with ``object.__setattr__`` (its own
``__setattr__`` refuses), about 100 ns a field in CPython 3.11. :func:`slot_init` gives the class a
``__new__`` of the same signature (the same parameters, defaults and ``default_factory`` calls)
that fills a new object of a plain class with the same slots -- the same memory layout, whose
attributes are set by plain stores, a few ns a field -- and then makes it an instance of the
class (one ``__class__`` assignment, which CPython allows between classes of one layout);
``__init__`` is ``object``'s. Everything else of the dataclass (frozenness, equality, hashing,
``repr``, ``dataclasses.replace``, pickling and copying: ``__getnewargs__`` hands the fields to
the new ``__new__``) is left as it is.
"""

from __future__ import annotations

import dataclasses
from typing import TypeVar

T = TypeVar("T", bound=type)

_FACTORY = object()  # marks a parameter whose default comes from its field's default_factory


def slot_init(cls: T) -> T:
    """``cls`` (a ``@dataclass(frozen=True, slots=True)`` class deriving from ``object`` only) with
    the faster constructor.

    Only plain fields are supported (no ``init=False``, keyword-only fields or ``__post_init__``):
    anything else raises ``TypeError`` at import, so the replacement never differs from the
    dataclass's own ``__init__``."""
    if not dataclasses.is_dataclass(cls) or "__slots__" not in cls.__dict__ or not cls.__dataclass_params__.frozen:
        raise TypeError(f"slot_init: {cls.__name__} is not a frozen, slotted dataclass")
    if hasattr(cls, "__post_init__"):
        raise TypeError(f"slot_init: {cls.__name__} has a __post_init__")
    if cls.__bases__ != (object,):
        raise TypeError(f"slot_init: {cls.__name__} derives from {cls.__bases__}, not from object only")
    fill = type(f"_{cls.__name__}Fill", (), {"__slots__": cls.__slots__, "__module__": cls.__module__})
    probe = object.__new__(fill)
    probe.__class__ = cls  # raises TypeError here, at import, if the layouts differed
    ns: dict[str, object] = {"_FACTORY": _FACTORY, "_new": object.__new__, "_fill": fill, "_cls": cls}
    params: list[str] = []
    body: list[str] = ["    self = _new(_fill)"]
    names: list[str] = []
    for f in dataclasses.fields(cls):
        if not f.init or f.kw_only:
            raise TypeError(f"slot_init: field {cls.__name__}.{f.name} is not a plain positional field")
        name = f.name
        names.append(name)
        if f.default is not dataclasses.MISSING:
            ns[f"_default_{name}"] = f.default
            params.append(f"{name}=_default_{name}")
        elif f.default_factory is not dataclasses.MISSING:
            ns[f"_factory_{name}"] = f.default_factory
            params.append(f"{name}=_FACTORY")
            body.append(f"    if {name} is _FACTORY:\n        {name} = _factory_{name}()")
        else:
            params.append(name)
        body.append(f"    self.{name} = {name}")
    body.append("    self.__class__ = _cls")
    body.append("    return self")
    src = f"def __new__(cls, {', '.join(params)}):\n" + "\n".join(body) + "\n"
    src += f"def __getnewargs__(self):\n    return ({''.join(f'self.{n}, ' for n in names)})\n"
    exec(compile(src, f"<slot_init {cls.__qualname__}>", "exec"), ns)  # noqa: S102 - built from the field names only
    new = ns["__new__"]
    new.__qualname__ = f"{cls.__qualname__}.__new__"
    new.__module__ = cls.__module__
    new.__doc__ = cls.__init__.__doc__
    new.__annotations__ = {k: v for k, v in cls.__init__.__annotations__.items() if k != "return"}
    getnewargs = ns["__getnewargs__"]
    getnewargs.__qualname__ = f"{cls.__qualname__}.__getnewargs__"
    getnewargs.__module__ = cls.__module__
    cls.__new__ = staticmethod(new)
    cls.__init__ = object.__init__
    cls.__getnewargs__ = getnewargs
    return cls
