"""The faster ``__init__`` of the hot frozen dataclasses (sslenv._fast) builds what the generated one builds."""

from __future__ import annotations

import copy
import dataclasses
import inspect
import pickle

import pytest

import experiments  # noqa: F401  (imports every module that uses fast_init)
import playbook_agent.team  # noqa: F401
from playbook_agent.motion import MotionTarget
from playbook_agent.skills.base import MotionRequest
from sslenv._fast import _FAST, fast_init


class _Token:
    """A distinct, hashable, comparable argument per field."""

    def __init__(self, name: str, k: int) -> None:
        self.name, self.k = name, k

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Token) and (self.name, self.k) == (other.name, other.k)

    def __hash__(self) -> int:
        return hash((self.name, self.k))

    def __repr__(self) -> str:
        return f"<{self.name}{self.k}>"


def _no_post_init(cls: type):
    """The class without its validation, so that tokens may stand for every field."""
    return type(f"_{cls.__name__}", (cls,), {"__post_init__": lambda self: None, "__slots__": ()})


def test_every_hot_dataclass_uses_it():
    names = {cls.__name__ for cls in _FAST}
    for expected in ("RobotState", "WorldModel", "TrackedRobot", "MotionTarget", "MotionRequest", "PlanResult"):
        assert expected in names


@pytest.mark.parametrize("cls", _FAST, ids=lambda c: c.__name__)
def test_fast_init_builds_what_the_dataclass_init_builds(cls):
    fields = dataclasses.fields(cls)
    generated = cls.__init__.dataclass_init
    assert inspect.signature(cls.__init__) == inspect.signature(generated)
    target = _no_post_init(cls) if hasattr(cls, "__post_init__") else cls
    for k in range(2):
        args = [_Token(f.name, k) for f in fields]
        fast, slow = object.__new__(target), object.__new__(target)
        cls.__init__(fast, *args)
        generated(slow, *args)
        assert [getattr(fast, f.name) for f in fields] == args == [getattr(slow, f.name) for f in fields]
        assert fast == slow and repr(fast) == repr(slow)
        kwargs = {f.name: a for f, a in zip(fields, args)}
        by_name = object.__new__(target)
        cls.__init__(by_name, **kwargs)
        assert by_name == slow
    required = [f for f in fields if f.default is dataclasses.MISSING]
    defaults_fast, defaults_slow = object.__new__(target), object.__new__(target)
    cls.__init__(defaults_fast, *[_Token(f.name, 9) for f in required])
    generated(defaults_slow, *[_Token(f.name, 9) for f in required])
    assert [getattr(defaults_fast, f.name) for f in fields] == [getattr(defaults_slow, f.name) for f in fields]
    with pytest.raises(TypeError):
        cls.__init__(object.__new__(target), *[None] * (len(fields) + 1))


def test_instances_stay_frozen_hashable_replaceable_and_picklable():
    t = MotionTarget(0.1, 0.2, 0.3)
    assert t == MotionTarget(0.1, 0.2, 0.3, 0.0) and hash(t) == hash(MotionTarget(0.1, 0.2, 0.3))
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.x = 1.0  # type: ignore[misc]
    assert dataclasses.replace(t, speed=1.5) == MotionTarget(0.1, 0.2, 0.3, 1.5)
    assert pickle.loads(pickle.dumps(t)) == t and copy.deepcopy(t) == t
    request = MotionRequest(t, kick=2.0)
    assert pickle.loads(pickle.dumps(request)) == request


def test_post_init_still_checks():
    with pytest.raises(ValueError, match="kick must be"):
        MotionRequest(MotionTarget(0.0, 0.0, 0.0), kick=-1.0)
    with pytest.raises(ValueError, match="defense_areas"):
        MotionRequest(MotionTarget(0.0, 0.0, 0.0), defense_areas="mine")


def test_what_it_does_not_take_is_refused():
    @dataclasses.dataclass
    class Mutable:
        x: int

    @dataclasses.dataclass(frozen=True)
    class Factory:
        x: list = dataclasses.field(default_factory=list)

    @dataclasses.dataclass(frozen=True)
    class Later:
        x: int
        y: int = dataclasses.field(init=False, default=0)

    for cls in (Mutable, Factory, Later, int):
        with pytest.raises(TypeError):
            fast_init(cls)
