"""Plain data in a file that cannot run code: the format of the sweep cache's files
(:mod:`waterrunner.execution`).

*Plain data* is a tree of ``None``, ``bool``, ``int``, ``float``, ``complex``, ``str``,
``bytes``, ``list``, ``tuple`` and ``dict`` (any plain keys), numpy arrays of booleans,
integers, floats, complex numbers or unicode strings (not of objects) and numpy scalars of
those. :func:`dumps` writes such a tree as an ``.npz`` archive (numpy's zip of ``.npy``
arrays) of two kinds of members: ``plain.json``, the tree as JSON (ASCII, as a ``uint8``
array), and ``a0``, ``a1``, … the arrays, the numpy scalars (as 0-d arrays) and the bytes (as
``uint8`` arrays) it refers to. :func:`loads` reads it back equal, every type, dtype, shape
and bit kept: the JSON's floats are Python's shortest round-tripping ``repr``, non-finite ones
tagged (``{"$float": "nan"}``), the arrays numpy's raw bytes. It reads the arrays with
``allow_pickle=False`` and makes nothing but the types above, so a file of any content can
only fail to load (:class:`PlainDataError`), never run code.

The JSON of a tree: ``None``, ``bool``, ``int``, ``str``, finite floats and lists as they are;
a dict whose keys are strings none of which starts with ``$`` as a JSON object; anything else
as an object of one ``$`` key: ``{"$float": "inf"}``, ``{"$complex": [re, im]}``,
``{"$tuple": [...]}``, ``{"$dict": [[key, value], ...]}``, ``{"$array": "a0"}``,
``{"$scalar": "a1"}``, ``{"$bytes": "a2"}``.

>>> import numpy as np
>>> tree = {"x": (1, 0.1, float("nan")), "a": np.arange(3.0), (1, 2): b"\\x00"}
>>> back = loads(dumps(tree))
>>> back["x"][:2], back["a"], back[(1, 2)]
((1, 0.1), array([0., 1., 2.]), b'\\x00')
"""

from __future__ import annotations

import io
import json
import math
import zipfile
from typing import Any

import numpy as np

__all__ = ["PlainDataError", "dumps", "loads"]

#: The dtype kinds of the arrays kept: bool, int, uint, float, complex, unicode.
ARRAY_KINDS = "biufcU"
_TREE = "plain.json"
_NON_FINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


class PlainDataError(ValueError):
    """Data that is not plain (writing), or a file that is not a plain-data archive or holds
    something else than plain data (reading)."""


def _plain_array(a: np.ndarray, where: str) -> np.ndarray:
    if a.dtype.kind not in ARRAY_KINDS or a.dtype.fields is not None:
        raise PlainDataError(f"{where}: an array of dtype {a.dtype} is not plain data")
    return a


def dumps(tree: Any) -> bytes:
    """``tree`` (plain data, see the module docs) as the bytes of an ``.npz`` archive.

    Raises:
        PlainDataError: something in ``tree`` is not plain data (the message says where).
    """
    arrays: dict[str, np.ndarray] = {}

    def ref(a: np.ndarray) -> str:
        name = f"a{len(arrays)}"
        arrays[name] = a
        return name

    def enc(obj: Any, where: str) -> Any:
        if obj is None or type(obj) in (bool, int, str):
            return obj
        if type(obj) is float:
            if math.isfinite(obj):
                return obj
            return {"$float": "nan" if math.isnan(obj) else ("inf" if obj > 0 else "-inf")}
        if type(obj) is complex:
            return {"$complex": [enc(obj.real, where), enc(obj.imag, where)]}
        if type(obj) is bytes:
            return {"$bytes": ref(np.frombuffer(obj, dtype=np.uint8))}
        if type(obj) is list:
            return [enc(v, f"{where}[{i}]") for i, v in enumerate(obj)]
        if type(obj) is tuple:
            return {"$tuple": [enc(v, f"{where}[{i}]") for i, v in enumerate(obj)]}
        if type(obj) is dict:
            if all(type(k) is str and not k.startswith("$") for k in obj):
                return {k: enc(v, f"{where}[{k!r}]") for k, v in obj.items()}
            return {"$dict": [[enc(k, where), enc(v, f"{where}[{k!r}]")] for k, v in obj.items()]}
        if type(obj) is np.ndarray:
            return {"$array": ref(_plain_array(obj, where))}
        if isinstance(obj, np.generic):
            return {"$scalar": ref(_plain_array(np.asarray(obj), where))}
        raise PlainDataError(f"{where}: {type(obj).__name__} is not plain data")

    try:
        text = json.dumps(enc(tree, "result"), allow_nan=False)
    except RecursionError:
        raise PlainDataError("result: nested too deeply") from None
    arrays[_TREE] = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)  # every array checked above: none pickles
    return buffer.getvalue()


def loads(data: bytes) -> Any:
    """The tree :func:`dumps` wrote to ``data``; never unpickles, imports or calls anything of
    the file's choosing.

    Raises:
        PlainDataError: ``data`` is not such an archive, or holds something else.
    """
    if not data.startswith(b"PK\x03\x04"):
        raise PlainDataError("not a plain-data archive (an .npz)")
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            members = {name: archive[name] for name in archive.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as err:
        raise PlainDataError(f"not a readable .npz: {err}") from None
    text = members.pop(_TREE, None)
    if text is None or text.dtype != np.uint8 or text.ndim != 1:
        raise PlainDataError(f"no {_TREE} in the archive")
    try:
        tree = json.loads(text.tobytes().decode("ascii"), parse_constant=_no_constant)
    except (UnicodeDecodeError, ValueError, RecursionError) as err:
        raise PlainDataError(f"{_TREE} is not JSON: {err}") from None
    for name, a in members.items():
        _plain_array(a, name)

    def array(name: Any) -> np.ndarray:
        if not isinstance(name, str) or name not in members:
            raise PlainDataError(f"a reference to a missing array {name!r}")
        return members[name]

    def dec(node: Any) -> Any:
        if node is None or type(node) in (bool, int, float, str):
            return node
        if type(node) is list:
            return [dec(v) for v in node]
        if type(node) is not dict:
            raise PlainDataError(f"unexpected JSON {node!r}")
        if len(node) != 1 or not next(iter(node)).startswith("$"):
            if any(k.startswith("$") for k in node):
                raise PlainDataError(f"a bad tag in {sorted(node)}")
            return {k: dec(v) for k, v in node.items()}
        ((tag, value),) = node.items()
        if tag == "$float" and value in _NON_FINITE:
            return _NON_FINITE[value]
        if tag == "$complex" and type(value) is list and len(value) == 2:
            re, im = (dec(v) for v in value)
            if type(re) is float and type(im) is float:
                return complex(re, im)
        if tag == "$tuple" and type(value) is list:
            return tuple(dec(v) for v in value)
        if tag == "$dict" and type(value) is list:
            if all(type(p) is list and len(p) == 2 for p in value):
                pairs = [(dec(k), dec(v)) for k, v in value]
                try:
                    return dict(pairs)
                except TypeError:  # an unhashable key
                    raise PlainDataError("a dict key that is not hashable") from None
        if tag == "$array":
            return array(value)
        if tag == "$scalar":
            a = array(value)
            if a.ndim == 0:
                return a[()]
        if tag == "$bytes":
            a = array(value)
            if a.dtype == np.uint8 and a.ndim == 1:
                return a.tobytes()
        raise PlainDataError(f"a bad {tag} entry")

    try:
        return dec(tree)
    except RecursionError:
        raise PlainDataError(f"{_TREE} is nested too deeply") from None


def _no_constant(name: str) -> Any:
    raise PlainDataError(f"{name} in JSON (dumps tags non-finite floats)")
