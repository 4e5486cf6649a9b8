"""Plain Python values -> rosbags message objects, checked against the message definitions.

A message is given as a mapping (field name -> value) or a dataclass instance (its fields; a rosbags
message object is one). Every field is required except these, filled in when missing:

* ``std_msgs/msg/Header``: stamp = the write time ``t_ns``, empty ``frame_id``;
* ``builtin_interfaces/msg/Time``: the write time ``t_ns`` (e.g. ``rosgraph_msgs/msg/Clock.clock``);
* ``std_msgs/msg/MultiArrayLayout``: an empty layout (no dimensions, offset 0).

A ``Time`` field also accepts an integer number of nanoseconds. Numeric arrays and sequences take
any array-like (numpy arrays included) and are stored with the field's exact dtype.
"""
from __future__ import annotations

import dataclasses
import operator
from collections.abc import Mapping
from typing import Any

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys.store import Typestore

HEADER = "std_msgs/msg/Header"
TIME = "builtin_interfaces/msg/Time"
LAYOUT = "std_msgs/msg/MultiArrayLayout"

_DTYPES: dict[str, type] = {
    "bool": np.bool_, "byte": np.uint8, "char": np.uint8,
    "int8": np.int8, "uint8": np.uint8, "int16": np.int16, "uint16": np.uint16,
    "int32": np.int32, "uint32": np.uint32, "int64": np.int64, "uint64": np.uint64,
    "float32": np.float32, "float64": np.float64,
}
_NS = 1_000_000_000


class ConversionError(ValueError):
    """A value does not fit its field; ``where`` is the dotted field path."""

    def __init__(self, where: str, problem: str) -> None:
        self.where = where
        self.problem = problem
        super().__init__(f"{where}: {problem}" if where else problem)


def to_message(store: Typestore, msgtype: str, value: Any, t_ns: int) -> object:
    """Build the rosbags message ``msgtype`` from ``value``; missing stamps come from ``t_ns``."""
    return _message(store, msgtype, value, t_ns, "")


def _fields_of(value: Any, where: str) -> dict[str, Any]:
    if isinstance(value, Mapping):
        return dict(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: getattr(value, f.name)
                for f in dataclasses.fields(value) if not f.name.startswith("__")}
    raise ConversionError(where, f"expected a mapping or a dataclass, got {type(value).__name__}")


def _message(store: Typestore, msgtype: str, value: Any, t_ns: int, where: str) -> object:
    if msgtype == TIME and is_integer(value):
        return _time(store, operator.index(value), where)
    given = _fields_of(value, where)
    _, fielddefs = store.fielddefs[msgtype]
    unknown = sorted(set(given) - {name for name, _ in fielddefs})
    if unknown:
        names = ", ".join(name for name, _ in fielddefs)
        raise ConversionError(where, f"unknown field(s) {unknown} for {msgtype} (fields: {names})")
    args = []
    for name, (nodetype, detail) in fielddefs:
        path = f"{where}.{name}" if where else name
        if name in given:
            args.append(_field(store, nodetype, detail, given[name], t_ns, path))
        elif nodetype == Nodetype.NAME and detail in (HEADER, TIME, LAYOUT):
            args.append(_default(store, detail, t_ns, path))
        else:
            raise ConversionError(path, f"missing field of {msgtype}")
    return store.types[msgtype](*args)


def _default(store: Typestore, msgtype: str, t_ns: int, where: str) -> object:
    if msgtype == TIME:
        return _time(store, t_ns, where)
    if msgtype == HEADER:
        return store.types[HEADER](_time(store, t_ns, where), "")
    return store.types[LAYOUT]([], 0)


def _time(store: Typestore, ns: int, where: str) -> object:
    sec, nanosec = divmod(ns, _NS)
    return store.types[TIME](_scalar("int32", sec, where), nanosec)


def _field(store: Typestore, nodetype: int, detail: Any, value: Any, t_ns: int, where: str) -> Any:
    if nodetype == Nodetype.BASE:
        return _scalar(detail[0], value, where)
    if nodetype == Nodetype.NAME:
        return _message(store, detail, value, t_ns, where)
    (subtype, subdetail), length = detail
    fixed = nodetype == Nodetype.ARRAY
    if subtype == Nodetype.BASE and subdetail[0] in _DTYPES:
        return _numeric_array(subdetail[0], value, length if fixed else None, where)
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__len__"):
        raise ConversionError(where, f"expected a sequence, got {type(value).__name__}")
    if fixed and len(value) != length:
        raise ConversionError(where, f"expected {length} elements, got {len(value)}")
    return [_field(store, subtype, subdetail, item, t_ns, f"{where}[{i}]")
            for i, item in enumerate(value)]


def _numeric_array(basetype: str, value: Any, length: int | None, where: str) -> np.ndarray:
    dtype = np.dtype(_DTYPES[basetype])
    if isinstance(value, (str, bytes, Mapping)):
        raise ConversionError(where, f"expected an array of {basetype}, got {type(value).__name__}")
    if isinstance(value, (list, tuple)) and any(isinstance(v, (list, tuple, np.ndarray)) for v in value):
        raise ConversionError(where, f"expected a flat array of {basetype}, got nested sequences")
    try:
        source = np.asarray(value)
    except (TypeError, ValueError) as err:
        raise ConversionError(where, f"expected an array of {basetype}: {err}") from None
    if source.ndim != 1 or (length is not None and source.shape[0] != length):
        expected = f"({length},)" if length is not None else "1-D"
        raise ConversionError(where, f"expected shape {expected}, got {source.shape}")
    if source.size and source.dtype.kind not in "biuf":
        raise ConversionError(where, f"expected numbers ({basetype}), got dtype {source.dtype}")
    if dtype.kind in "iu" and source.size:
        info = np.iinfo(dtype)
        if source.dtype.kind == "f" or source.min() < info.min or source.max() > info.max:
            raise ConversionError(where, f"values must be integers in [{info.min}, {info.max}]")
    return source.astype(dtype)


def is_integer(value: Any) -> bool:
    """True for Python and numpy integers, False for bools."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def _scalar(basetype: str, value: Any, where: str) -> Any:
    if basetype == "string":
        if not isinstance(value, str):
            raise ConversionError(where, f"expected str, got {type(value).__name__}")
        return value
    if basetype == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise ConversionError(where, f"expected bool, got {type(value).__name__}")
        return bool(value)
    if basetype in ("float32", "float64"):
        if not isinstance(value, (int, float, np.integer, np.floating)):
            raise ConversionError(where, f"expected a real number, got {type(value).__name__}")
        return float(value)
    if not is_integer(value):
        raise ConversionError(where, f"expected an integer ({basetype}), got {value!r}")
    info = np.iinfo(_DTYPES[basetype])
    if not info.min <= value <= info.max:
        raise ConversionError(where, f"{value} is out of range for {basetype}")
    return int(value)
