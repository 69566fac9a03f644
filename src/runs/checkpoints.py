"""Checkpoints as data: a run's state in one .npz of arrays plus a JSON header, never a pickle.

Loading a pickle runs whatever code it names, so a checkpoint from a cloned repository or a shared
cluster folder must not be one. Here a checkpoint holds only numbers and text: every numpy array of the
run's objects (agent, its policy, critic, optimisers, actor rule, normalisers, the compiled path's noise
block, and the run's bookkeeping) as an entry of the .npz, and every scalar, string, list and RNG state in a
JSON header stored as one uint8 entry. It is read with ``numpy.load(allow_pickle=False)``.

Restoring never builds objects from the file: the run builds a fresh agent from its spec (the code defines
the structure), and ``restore`` copies the saved values into it field by field, refusing any field that is
missing, unknown, of another kind, shape or dtype. Arrays are copied in place, so views (a policy's W and b
inside theta, a critic's layers inside its flat parameters) stay bound, and an array referenced twice (say,
by the agent and by a dict of its parameters) is saved once and restored as one shared array again.

Three class attributes, each class listing its own names (a subclass inherits its parents'), say what is not state:
``_VIEWS`` (views into the class's own arrays), ``HOOKS`` (the methods compiled.attach replaces on an instance to
put it on the compiled path: code, skipped; a function anywhere else is refused) and ``RETIRED_FIELDS`` (scratch
an older version kept: a checkpoint written by it still holds them, and restore ignores them).
"""
from __future__ import annotations

import functools
import inspect
import io
import json
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Required, TypedDict, TypeGuard, cast

import numpy as np

from runs.folders import atomic_write_bytes

SCHEMA_VERSION = 1
SKIPPED = frozenset({"env", "config"})
"""Attributes rebuilt from the spec, not saved."""
_HEADER = "__header__"


class RunFields(TypedDict):
    """What a run adds to its checkpoint's header (experiment._save_checkpoint): the config it belongs to, each env's
    RNG state between episodes (numpy's bit-generator state, JSON) and the BLAS kernel of every segment so far."""

    config_hash: str
    train_env_rng: Mapping[str, Any]
    eval_env_rng: Mapping[str, Any]
    blas_cores: list[str]


class Header(RunFields, total=False):
    """A checkpoint's JSON header as load returns it: the run's fields, the schema, and per saved object its tree
    (capture: nested JSON, so typed loosely). Typed as this code writes it; read from a file, so a caller still
    checks what it uses: ``blas_cores`` is missing in checkpoints older than that record (load_checkpoint reads it
    with a default), and load_checkpoint turns a KeyError or TypeError into a one-line error."""

    schema_version: Required[int]
    objects: Required[dict[str, Any]]


class CheckpointError(ValueError):
    """A checkpoint file that is not one of this run's (foreign, truncated, tampered or of another schema)."""


def _declared(obj: object, name: str) -> frozenset[str]:
    """The names every class of ``obj``'s hierarchy lists in its attribute ``name`` (_VIEWS, HOOKS,
    RETIRED_FIELDS): each class lists its own, a subclass inherits its parents'."""
    return frozenset(field for cls in type(obj).__mro__ for field in vars(cls).get(name, ()))


def _skipped(obj: object) -> frozenset[str]:
    """Not saved, not compared: SKIPPED, a class's views of its own arrays (``_VIEWS``) and the methods the compiled
    path puts on an instance (``HOOKS``, compiled.attach): code, not state."""
    return SKIPPED | _declared(obj, "_VIEWS") | _declared(obj, "HOOKS")


def _is_plain(value: object) -> TypeGuard[bool | int | float | str | None]:
    return value is None or isinstance(value, (bool, int, float, str))


def capture(obj: object, prefix: str, arrays: dict[str, np.ndarray], seen: dict[int, str] | None = None) -> object:
    """The JSON-ready tree of ``obj``'s state; its arrays go into ``arrays`` under dotted paths (an array met
    again, by identity, is referred to by its first path)."""
    seen = {} if seen is None else seen
    if isinstance(obj, np.ndarray):
        if id(obj) not in seen:
            seen[id(obj)], arrays[prefix] = prefix, obj
        return {"array": seen[id(obj)]}
    if isinstance(obj, np.random.Generator):
        return {"generator": obj.bit_generator.state}
    if isinstance(obj, np.generic):
        return {"scalar": obj.dtype.str, "value": obj.item()}
    if _is_plain(obj):
        return obj
    if inspect.isroutine(obj) or isinstance(obj, functools.partial):
        raise TypeError(f"{prefix}: a function is code, not state (a method the compiled path puts on an instance "
                        "belongs in its class's HOOKS)")
    if isinstance(obj, (list, tuple)):
        return {"list" if isinstance(obj, list) else "tuple":
                [capture(v, f"{prefix}.{i}", arrays, seen) for i, v in enumerate(obj)]}
    if isinstance(obj, dict):
        if not all(isinstance(k, str) for k in obj):
            raise TypeError(f"{prefix}: only string keys can be saved")
        return {"dict": {k: capture(v, f"{prefix}.{k}", arrays, seen) for k, v in obj.items()}}
    if hasattr(obj, "__dict__"):
        skip = _skipped(obj)
        return {"object": type(obj).__name__,
                "fields": {k: capture(v, f"{prefix}.{k}", arrays, seen) for k, v in sorted(vars(obj).items())
                           if k not in skip}}
    raise TypeError(f"{prefix}: cannot save a {type(obj).__name__}")


def _rebuild(tree: Any, arrays: dict[str, np.ndarray], where: str, live: dict[str, np.ndarray]) -> object:
    """A saved tree as plain values (lists, tuples, dicts, arrays); objects are not rebuilt here."""
    if _is_plain(tree):
        return tree
    if not isinstance(tree, dict) or len(tree) not in (1, 2):
        raise CheckpointError(f"{where}: not a saved value")
    kind = next(iter(tree))
    if kind == "scalar":
        try:
            return np.dtype(tree["scalar"]).type(tree["value"])
        except (TypeError, ValueError, KeyError) as err:
            raise CheckpointError(f"{where}: not a numpy scalar ({err})") from None
    if kind == "array":
        if tree["array"] not in arrays:
            raise CheckpointError(f"{where}: array {tree['array']!r} is missing")
        return live.get(tree["array"], arrays[tree["array"]])      # a shared array: the one restored already
    if kind == "list":
        return [_rebuild(v, arrays, f"{where}[{i}]", live) for i, v in enumerate(tree["list"])]
    if kind == "tuple":
        return tuple(_rebuild(v, arrays, f"{where}[{i}]", live) for i, v in enumerate(tree["tuple"]))
    if kind == "dict":
        return {k: _rebuild(v, arrays, f"{where}.{k}", live) for k, v in tree["dict"].items()}
    raise CheckpointError(f"{where}: a {kind!r} can only be restored into an existing object")


def restore(target: object, tree: Any, arrays: dict[str, np.ndarray], where: str = "checkpoint",
            live: dict[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
    """Copy a captured tree into ``target`` (an object built from the run's spec), field by field.

    Returns (and extends) ``live``: saved path -> the array now holding it, which later calls share."""
    live = {} if live is None else live
    if not (isinstance(tree, dict) and tree.get("object") == type(target).__name__ and "fields" in tree):
        raise CheckpointError(f"{where}: expected the state of a {type(target).__name__}")
    retired = _declared(target, "RETIRED_FIELDS")                       # scratch an older checkpoint may hold
    saved = {k: v for k, v in tree["fields"].items() if k not in retired}
    skip = _skipped(target)
    current = {k: v for k, v in vars(target).items() if k not in skip}
    if set(saved) != set(current):
        extra, missing = sorted(set(saved) - set(current)), sorted(set(current) - set(saved))
        raise CheckpointError(f"{where}: fields differ from this code's (unknown {extra}, missing {missing})")
    for name in sorted(saved):
        value, now, path = saved[name], current[name], f"{where}.{name}"
        if isinstance(now, np.random.Generator):
            if not (isinstance(value, dict) and "generator" in value):
                raise CheckpointError(f"{path}: expected an RNG state")
            try:
                now.bit_generator.state = value["generator"]
            except (TypeError, ValueError, KeyError) as err:
                raise CheckpointError(f"{path}: not a valid RNG state ({err})") from None
        elif isinstance(now, np.ndarray):
            array = _rebuild(value, arrays, path, live)
            if not isinstance(array, np.ndarray) or array.dtype != now.dtype or array.shape != now.shape:
                raise CheckpointError(f"{path}: expected a {now.dtype} array of shape {now.shape}")
            now[...] = array                             # in place: views into it stay bound
            live[value["array"]] = now
        elif hasattr(now, "__dict__") and not _is_plain(now) and not isinstance(now, (list, tuple, dict)):
            restore(now, value, arrays, path, live)
        else:
            rebuilt = _rebuild(value, arrays, path, live)
            numbers = (int, float, np.number)
            same_kind = (isinstance(now, numbers) and isinstance(rebuilt, numbers)) or isinstance(rebuilt, type(now))
            if now is not None and rebuilt is not None and not same_kind:
                raise CheckpointError(f"{path}: expected {type(now).__name__}, found {type(rebuilt).__name__}")
            setattr(target, name, rebuilt)
    return live


def save(path: Path, header: RunFields, objects: dict[str, object]) -> None:
    """Write ``objects`` (name -> object) and ``header`` as one .npz, atomically (folders.atomic_write_bytes)."""
    arrays: dict[str, np.ndarray] = {}
    seen: dict[int, str] = {}                  # shared across the objects: the book refers to agent arrays
    trees = {name: capture(obj, name, arrays, seen) for name, obj in objects.items()}
    text = json.dumps({"schema_version": SCHEMA_VERSION, **header, "objects": trees}, sort_keys=True)
    buffer = io.BytesIO()
    entries: dict[str, Any] = {_HEADER: np.frombuffer(text.encode(), dtype=np.uint8), **arrays}
    np.savez_compressed(buffer, **entries)
    atomic_write_bytes(path, buffer.getvalue())


def load(path: Path) -> tuple[Header, dict[str, np.ndarray]]:
    """(header, arrays) of a checkpoint file; CheckpointError if it is not a readable one of this schema."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
        header = json.loads(arrays.pop(_HEADER).tobytes().decode())
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, UnicodeDecodeError, EOFError) as err:
        raise CheckpointError(f"{path} is corrupt or not a checkpoint ({type(err).__name__})") from None
    if not isinstance(header, dict) or header.get("schema_version") != SCHEMA_VERSION:
        found = header.get("schema_version") if isinstance(header, dict) else "?"
        raise CheckpointError(f"{path} has checkpoint schema {found}, "
                              f"this code reads {SCHEMA_VERSION}")
    return cast(Header, header), arrays
