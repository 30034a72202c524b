"""slot_init: the value types' faster __init__ behaves as the dataclass's own."""

from __future__ import annotations

import copy
import dataclasses
import inspect
import math
import pickle
from dataclasses import dataclass, field

import pytest

from hgtp_sumo.slot_init import slot_init
from hgtp_sumo.types import Command, Observation, Plan, ReplanInfo, ShieldInfo, VehicleState


def _kind():
    @dataclass(frozen=True, slots=True)
    class Kind:
        a: float
        b: str = "x"
        c: list = field(default_factory=list)

    return Kind


_Plain = _kind()
_Fast = slot_init(_kind())


def test_same_signature_values_and_defaults_as_the_dataclass_init():
    fast, plain = inspect.signature(_Fast).parameters, inspect.signature(_Plain).parameters
    assert [(p.name, p.kind) for p in fast.values()] == [(p.name, p.kind) for p in plain.values()]
    assert fast["b"].default == plain["b"].default == "x" and fast["a"].default is inspect.Parameter.empty
    for args, kwargs in (((1.0,), {}), ((1.0, "y"), {}), ((), {"a": 2.0, "c": [3]}), ((1.0,), {"b": "z"})):
        assert dataclasses.astuple(_Fast(*args, **kwargs)) == dataclasses.astuple(_Plain(*args, **kwargs))
    one, two = _Fast(1.0), _Fast(1.0)
    assert one.c == [] and one.c is not two.c  # the factory runs per instance
    with pytest.raises(TypeError, match="missing 1 required positional argument: 'a'"):
        _Fast()
    with pytest.raises(TypeError):
        _Fast(1.0, "y", [], 4)


def test_value_types_stay_frozen_equal_hashable_and_picklable():
    st = VehicleState(1.0, 2.0, 0.1, 25.0, 4.5, 1.8)
    assert st == VehicleState(s_m=1.0, d_m=2.0, heading_rad=0.1, speed_mps=25.0, length_m=4.5, width_m=1.8)
    assert hash(st) == hash(VehicleState(1.0, 2.0, 0.1, 25.0, 4.5, 1.8)) and st.car_following is None
    with pytest.raises(dataclasses.FrozenInstanceError):
        st.s_m = 3.0  # type: ignore[misc]
    cmd = Command(1.0, 2.0, 0.0, 3.0)
    assert math.isnan(cmd.accel_mps2) and cmd.predictions == {} and cmd.predictions is not Command(1, 2, 0, 3).predictions
    assert dataclasses.replace(cmd, s_m=5.0).s_m == 5.0
    back = pickle.loads(pickle.dumps(Command(1.0, 2.0, 0.0, 3.0, 0.5, 0.0, shield=ShieldInfo("cap_accel", "r"))))
    assert (back.s_m, back.accel_mps2, back.shield.kind, back.shield.reason) == (1.0, 0.5, "cap_accel", "r")
    assert type(st) is VehicleState and copy.copy(st) == st and copy.deepcopy(cmd) == cmd
    assert type(copy.deepcopy(st)) is VehicleState
    obs = Observation(0.5, 5, 0.1, "ego", {"ego": st})
    assert obs.commands == {} and obs.vehicles["ego"] is st
    assert ReplanInfo(1.0, 3, True).series is None and Plan("ego", 0.0, 0.1, None, None).vehicle_id == "ego"


def test_refuses_what_it_cannot_reproduce():
    @dataclass(frozen=True)
    class NoSlots:
        a: float

    @dataclass(frozen=True, slots=True)
    class PostInit:
        a: float

        def __post_init__(self):
            pass

    @dataclass(frozen=True, slots=True)
    class KwOnly:
        a: float = field(kw_only=True)

    @dataclass(frozen=True, slots=True)
    class Derived(_Plain):
        d: float = 0.0

    for cls in (NoSlots, PostInit, KwOnly, Derived):
        with pytest.raises(TypeError, match="slot_init"):
            slot_init(cls)
