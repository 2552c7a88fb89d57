"""Wire format of every dompi message: typed fields, msgpack, one error type.

A message is a msgpack map ``{"_t": type name, "_v": schema version, "stamp", "seq", ...fields}``.
Numpy arrays travel as ``{"dtype": "<f4", "shape": [n, ...], "data": raw little-endian bytes}`` so a
scan costs one memcpy, not 800 msgpack floats. Each field carries a spec that both ``encode`` and
``decode`` check, so a publisher cannot send what a subscriber would reject; whatever is wrong with
a payload surfaces as one :class:`DecodeError` with a reason a person can read.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import msgpack
import numpy as np

SCHEMA_VERSION = 1
MAX_PAYLOAD_BYTES = 64 * 1024 * 1024
_MAX_LIST = 100_000


class DecodeError(ValueError):
    """A payload that is not a valid message of the expected type; the text says why."""


class EncodeError(ValueError):
    """A message whose fields break their own spec; raised before anything is sent."""


# --------------------------------------------------------------------------- field specs


class Spec:
    """How one field is checked and converted between Python and msgpack."""

    def to_wire(self, value: Any, path: str) -> Any:
        return self.check(value, path)

    def from_wire(self, value: Any, path: str) -> Any:
        return self.check(value, path)

    def check(self, value: Any, path: str) -> Any:  # pragma: no cover - interface
        raise NotImplementedError


class _FieldError(Exception):
    """Internal: a field check failed; mapped to Encode/DecodeError by the caller."""

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: {reason}" if path else reason)
        self.path = path


def _fail(path: str, reason: str) -> None:
    raise _FieldError(path, reason)


def _qualified(cls: type, exc: _FieldError) -> str:
    return f"{cls.__name__}.{exc}" if exc.path else f"{cls.__name__}: {exc}"


@dataclass(frozen=True)
class Float(Spec):
    lo: float = -math.inf
    hi: float = math.inf
    optional: bool = False

    def check(self, value, path):
        if value is None and self.optional:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            _fail(path, f"expected a number, got {type(value).__name__}")
        value = float(value)
        if not math.isfinite(value):
            _fail(path, f"must be finite, got {value}")
        if not self.lo <= value <= self.hi:
            _fail(path, f"must be in [{self.lo}, {self.hi}], got {value}")
        return value


@dataclass(frozen=True)
class Int(Spec):
    lo: int = -(2**63)
    hi: int = 2**64 - 1

    def check(self, value, path):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            _fail(path, f"expected an integer, got {type(value).__name__}")
        value = int(value)
        if not self.lo <= value <= self.hi:
            _fail(path, f"must be in [{self.lo}, {self.hi}], got {value}")
        return value


@dataclass(frozen=True)
class Bool(Spec):
    def check(self, value, path):
        if not isinstance(value, (bool, np.bool_)):
            _fail(path, f"expected true/false, got {type(value).__name__}")
        return bool(value)


@dataclass(frozen=True)
class Str(Spec):
    max_len: int = 256
    choices: tuple[str, ...] = ()

    def check(self, value, path):
        if not isinstance(value, str):
            _fail(path, f"expected a string, got {type(value).__name__}")
        if len(value) > self.max_len:
            _fail(path, f"longer than {self.max_len} characters")
        if self.choices and value not in self.choices:
            _fail(path, f"must be one of {list(self.choices)}, got {value!r}")
        return value


@dataclass(frozen=True)
class Array(Spec):
    """A numpy array of one dtype; ``shape`` entries of None match any length.

    ``allow_inf`` admits +inf (a scan's "no return") while still refusing NaN; ``lo``/``hi`` bound
    every finite element.
    """

    dtype: str
    shape: tuple[int | None, ...]
    lo: float = -math.inf
    hi: float = math.inf
    allow_inf: bool = False

    def _check_array(self, arr: np.ndarray, path: str) -> np.ndarray:
        if arr.ndim != len(self.shape) or any(
            want is not None and got != want for got, want in zip(arr.shape, self.shape)
        ):
            want = "×".join("N" if s is None else str(s) for s in self.shape)
            _fail(path, f"expected shape {want}, got {'×'.join(map(str, arr.shape)) or 'scalar'}")
        if arr.dtype.kind in "fc":
            if self.allow_inf:
                if np.isnan(arr).any() or np.isneginf(arr).any():
                    _fail(path, "contains NaN or -inf")
                finite = arr[np.isfinite(arr)]
            else:
                if not np.isfinite(arr).all():
                    _fail(path, "contains NaN or inf")
                finite = arr
        else:
            finite = arr
        if finite.size and (self.lo > -math.inf or self.hi < math.inf):
            if finite.min() < self.lo or finite.max() > self.hi:
                _fail(path, f"values must lie in [{self.lo}, {self.hi}]")
        return arr

    def to_wire(self, value, path):
        try:
            arr = np.ascontiguousarray(value, dtype=np.dtype(self.dtype))
        except (TypeError, ValueError) as exc:
            _fail(path, f"cannot be converted to {self.dtype}: {exc}")
        self._check_array(arr, path)
        return {"dtype": arr.dtype.str, "shape": list(arr.shape), "data": arr.tobytes()}

    def from_wire(self, value, path):
        if not isinstance(value, dict) or set(value) != {"dtype", "shape", "data"}:
            _fail(path, "expected an array map with dtype, shape and data")
        dtype, shape, data = value["dtype"], value["shape"], value["data"]
        if dtype != np.dtype(self.dtype).str:
            _fail(path, f"expected dtype {np.dtype(self.dtype).str}, got {dtype!r}")
        if not isinstance(shape, list) or not all(
            isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in shape
        ):
            _fail(path, "shape must be a list of non-negative integers")
        if not isinstance(data, bytes):
            _fail(path, "data must be bytes")
        itemsize = np.dtype(self.dtype).itemsize
        if math.prod(shape) * itemsize != len(data):
            _fail(path, f"shape {shape} needs {math.prod(shape) * itemsize} bytes, got {len(data)}")
        arr = np.frombuffer(data, dtype=np.dtype(self.dtype)).reshape(shape).copy()
        return self._check_array(arr, path)

    def check(self, value, path):  # used only through to_wire/from_wire
        return self._check_array(np.asarray(value), path)


@dataclass(frozen=True)
class ListOf(Spec):
    """A list of :class:`Record` items, e.g. the tracks in a Tracks message."""

    item: type
    max_len: int = 10_000

    def to_wire(self, value, path):
        if not isinstance(value, (list, tuple)):
            _fail(path, f"expected a list, got {type(value).__name__}")
        if len(value) > self.max_len:
            _fail(path, f"more than {self.max_len} items")
        out = []
        for i, item in enumerate(value):
            if not isinstance(item, self.item):
                _fail(f"{path}[{i}]", f"expected {self.item.__name__}, got {type(item).__name__}")
            out.append(item._to_map(f"{path}[{i}]"))
        return out

    def from_wire(self, value, path):
        if not isinstance(value, list):
            _fail(path, f"expected a list, got {type(value).__name__}")
        if len(value) > self.max_len:
            _fail(path, f"more than {self.max_len} items")
        return [self.item._from_map(v, f"{path}[{i}]") for i, v in enumerate(value)]


# --------------------------------------------------------------------------- field helpers


def _field(spec: Spec, default: Any = dataclasses.MISSING, factory: Any = dataclasses.MISSING):
    kwargs: dict[str, Any] = {"metadata": {"spec": spec}}
    if factory is not dataclasses.MISSING:
        kwargs["default_factory"] = factory
    else:
        kwargs["default"] = default
    return field(**kwargs)


def f64(default: float = 0.0, lo: float = -math.inf, hi: float = math.inf):
    return _field(Float(lo, hi), default)


def opt_f64(lo: float = -math.inf, hi: float = math.inf):
    """A float that may be None (``nil`` on the wire), e.g. a goal with any final heading."""
    return _field(Float(lo, hi, optional=True), None)


def i64(default: int = 0, lo: int = -(2**63), hi: int = 2**64 - 1):
    return _field(Int(lo, hi), default)


def boolean(default: bool = False):
    return _field(Bool(), default)


def text(default: str = "", choices: tuple[str, ...] = (), max_len: int = 256):
    return _field(Str(max_len, choices), default)


def array(dtype: str, shape: tuple[int | None, ...], lo=-math.inf, hi=math.inf, allow_inf=False):
    spec = Array(dtype, shape, lo, hi, allow_inf)
    empty_shape = tuple(0 if s is None else s for s in shape)
    return _field(spec, factory=lambda: np.zeros(empty_shape, dtype=dtype))


def records(item: type, max_len: int = 10_000):
    return _field(ListOf(item, max_len), factory=list)


# --------------------------------------------------------------------------- records and messages


class Record:
    """A dataclass whose fields all carry a spec; converts to and from a checked msgpack map."""

    _specs: ClassVar[dict[str, Spec]]

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        # Specs are collected lazily: the dataclass decorator runs after __init_subclass__.
        cls._specs = None  # type: ignore[assignment]

    @classmethod
    def _field_specs(cls) -> dict[str, Spec]:
        if cls._specs is None:
            cls._specs = {f.name: f.metadata["spec"] for f in dataclasses.fields(cls)}
        return cls._specs

    def _consistency(self) -> str | None:
        """Cross-field rules (e.g. one intensity per range); a reason when broken, else None."""
        return None

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        for name in self._field_specs():
            a, b = getattr(self, name), getattr(other, name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if not (np.shape(a) == np.shape(b) and np.array_equal(a, b)):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # mutable, like a dataclass with eq

    def _to_map(self, path: str) -> dict[str, Any]:
        out = {
            name: spec.to_wire(getattr(self, name), f"{path}.{name}" if path else name)
            for name, spec in self._field_specs().items()
        }
        reason = self._consistency()
        if reason:
            _fail(path, reason)
        return out

    @classmethod
    def _from_map(cls, data: Any, path: str, skip: frozenset[str] = frozenset()):
        if not isinstance(data, dict):
            _fail(path, f"expected a map, got {type(data).__name__}")
        specs = cls._field_specs()
        extra = set(data) - set(specs) - skip
        if extra:
            _fail(path, f"unknown field(s) {sorted(map(str, extra))}")
        missing = set(specs) - set(data)
        if missing:
            _fail(path, f"missing field(s) {sorted(missing)}")
        values = {
            name: spec.from_wire(data[name], f"{path}.{name}" if path else name)
            for name, spec in specs.items()
        }
        built = cls(**values)
        reason = built._consistency()
        if reason:
            _fail(path, reason)
        return built


class Message(Record):
    """A top-level message: a Record with a header (stamp, seq) and a wire type tag.

    ``stamp`` is wall-clock seconds when the data was taken (not when it was sent); ``seq`` counts
    messages per publisher and topic, so a subscriber can tell a gap from silence.
    """

    TOPIC: ClassVar[str] = ""

    def encode(self) -> bytes:
        """Check every field and pack; raises :class:`EncodeError` naming the bad field."""
        try:
            body = self._to_map("")
        except _FieldError as exc:
            raise EncodeError(_qualified(type(self), exc)) from None
        body["_t"] = type(self).__name__
        body["_v"] = SCHEMA_VERSION
        return msgpack.packb(body, use_bin_type=True)

    @classmethod
    def decode(cls, payload: bytes | bytearray | memoryview):
        """Unpack and check a payload; anything wrong raises :class:`DecodeError` only.

        ``Message.decode`` itself accepts any registered type (what ``dompi echo`` needs)."""
        if cls is Message:  # "any message": pick the type from the tag
            return decode_any(payload)
        body = _unpack(payload)
        tag = body.get("_t")
        if tag != cls.__name__:
            raise DecodeError(f"expected a {cls.__name__} message, got type tag {tag!r}")
        return _build(cls, body)


MESSAGE_TYPES: dict[str, type[Message]] = {}


def record(cls):
    """Class decorator for a nested record: a keyword-only dataclass with array-aware equality."""
    return dataclass(kw_only=True, eq=False)(cls)


def message(cls):
    """Class decorator for a message: a record that :func:`decode_any` knows by its type tag."""
    cls = record(cls)
    MESSAGE_TYPES[cls.__name__] = cls
    return cls


def decode_any(payload: bytes | bytearray | memoryview) -> Message:
    """Decode a payload of any registered type, chosen by its type tag."""
    body = _unpack(payload)
    tag = body.get("_t")
    cls = MESSAGE_TYPES.get(tag) if isinstance(tag, str) else None
    if cls is None:
        raise DecodeError(f"unknown message type tag {tag!r}")
    return _build(cls, body)


def _unpack(payload) -> dict:
    if not isinstance(payload, (bytes, bytearray, memoryview)):
        raise DecodeError(f"payload must be bytes, got {type(payload).__name__}")
    if len(payload) > MAX_PAYLOAD_BYTES:
        raise DecodeError(f"payload of {len(payload)} bytes exceeds {MAX_PAYLOAD_BYTES}")
    try:
        body = msgpack.unpackb(
            payload,
            raw=False,
            use_list=True,
            strict_map_key=True,
            max_array_len=_MAX_LIST,
            max_map_len=1_000,
        )
    except Exception as exc:  # msgpack raises several unrelated types; all mean "not msgpack"
        raise DecodeError(f"not a msgpack payload ({type(exc).__name__}: {exc})") from None
    if not isinstance(body, dict):
        raise DecodeError(f"expected a msgpack map, got {type(body).__name__}")
    return body


def _build(cls: type[Message], body: dict) -> Message:
    version = body.get("_v")
    if version != SCHEMA_VERSION:
        raise DecodeError(
            f"{cls.__name__}: schema version {version!r}, this build understands {SCHEMA_VERSION}"
        )
    try:
        return cls._from_map(body, "", skip=frozenset({"_t", "_v"}))
    except _FieldError as exc:
        raise DecodeError(_qualified(cls, exc)) from None
    except (TypeError, ValueError) as exc:  # e.g. reshape of a hostile shape
        raise DecodeError(f"{cls.__name__}: {exc}") from None
