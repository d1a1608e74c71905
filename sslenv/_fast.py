"""A faster ``__init__`` for the frozen dataclasses made many times per frame.

A frozen dataclass's generated ``__init__`` sets each field through ``object.__setattr__`` (a global lookup, an
attribute lookup and a call per field): for the states, targets and commands the playbook builds — a few
hundred thousand of them in a minute of play — that was about 7 % of a playbook-vs-playbook game (py-spy).
:func:`fast_init` replaces it with one that does the same assignment in one step: the instance dictionary
made whole (``object.__setattr__(self, "__dict__", {...})``) or, for a class with ``__slots__``, each slot's
descriptor called directly. The signature, the defaults, ``__post_init__``, equality, hashing, ``repr``,
``dataclasses.replace`` and pickling are the dataclass's own; ``tests/test_fast_init.py`` holds every class
that uses it to the generated ``__init__`` (kept as ``__init__.dataclass_init``).
"""

from __future__ import annotations

import dataclasses
from typing import TypeVar

__all__ = ["fast_init"]

T = TypeVar("T", bound=type)

_FAST: list[type] = []
"""Every class given a fast ``__init__`` (for the tests)."""


def fast_init(cls: T) -> T:
    """Give the frozen dataclass ``cls`` (applied above ``@dataclass(frozen=True)``) a faster ``__init__``.

    Raises:
        TypeError: for a class that is not a frozen dataclass, or whose fields need what the generated
            ``__init__`` does beyond assignment (default factories, ``init=False``, keyword-only fields,
            ``InitVar`` pseudo-fields).
    """
    if not (dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen):  # type: ignore[attr-defined]
        raise TypeError(f"fast_init needs a frozen dataclass, got {cls!r}")
    fields = dataclasses.fields(cls)
    every = getattr(cls, "__dataclass_fields__", {})
    if len(every) != len(fields):
        raise TypeError(f"fast_init does not take InitVar or ClassVar pseudo-fields ({cls.__name__})")
    for f in fields:
        if not f.init or f.kw_only or f.default_factory is not dataclasses.MISSING:
            raise TypeError(f"fast_init takes plain fields only; {cls.__name__}.{f.name} is not one")
    names = [f.name for f in fields]
    namespace: dict[str, object] = {"_setattr": object.__setattr__}
    params = []
    for f in fields:
        if f.default is dataclasses.MISSING:
            params.append(f.name)
        else:
            namespace[f"_default_{f.name}"] = f.default
            params.append(f"{f.name}=_default_{f.name}")
    slotted = any("__slots__" in k.__dict__ and k.__dict__["__slots__"] for k in cls.__mro__ if k is not object)
    if slotted:
        lines = []
        for name in names:
            owner = next((k for k in cls.__mro__ if name in k.__dict__), None)
            if owner is None or not hasattr(owner.__dict__[name], "__set__"):
                raise TypeError(f"fast_init: {cls.__name__}.{name} is neither a slot nor in an instance dictionary")
            namespace[f"_set_{name}"] = owner.__dict__[name].__set__
            lines.append(f"    _set_{name}(self, {name})")
    else:
        lines = ["    _setattr(self, '__dict__', {" + ", ".join(f"{n!r}: {n}" for n in names) + "})"]
    if hasattr(cls, "__post_init__"):
        lines.append("    self.__post_init__()")
    source = f"def __init__(self, {', '.join(params)}):\n" + ("\n".join(lines) if lines else "    pass")
    exec(source, namespace)  # noqa: S102 - generated from the field names, as dataclasses itself does
    init = namespace["__init__"]
    original = cls.__init__
    init.__qualname__ = f"{cls.__qualname__}.__init__"  # type: ignore[attr-defined]
    init.__module__ = cls.__module__
    init.__doc__ = original.__doc__
    init.__annotations__ = dict(getattr(original, "__annotations__", {}))
    init.dataclass_init = original  # type: ignore[attr-defined]
    cls.__init__ = init  # type: ignore[misc]
    _FAST.append(cls)
    return cls
