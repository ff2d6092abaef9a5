"""A scene given as a dict, written as TOML text, so that Scene.from_dict goes through the
same parser, schema and messages as a scene file.

Dicts at the top level become [table] headers and lists of dicts [[array]] tables, at any
depth; a dict deeper down whose values are plain (numbers, strings, lists of them) is
written inline, as the scene files write `region = { ... }`, and one that holds tables gets
a header of its own. Floats are written in Python's shortest form that reads back to the same double.
"""
import math
import numbers
import re
from collections.abc import Mapping

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _where(path):
    return "".join(f"[{k!r}]" for k in path) or "the scene"


def _key(k, path):
    if not isinstance(k, str):
        raise TypeError(f"{_where(path)}: the key {k!r} is not a string")
    return k if _BARE_KEY.match(k) else _string(k)


def _string(s):
    out = []
    for c in s:
        if c in _ESCAPES:
            out.append(_ESCAPES[c])
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def _is_table_list(v):
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(e, Mapping) for e in v)


def _as_list(v):
    """Lists, tuples and anything with tolist() (NumPy arrays), else None."""
    if isinstance(v, (list, tuple)):
        return list(v)
    tolist = getattr(v, "tolist", None)
    if callable(tolist) and getattr(v, "ndim", 0) > 0:
        return tolist()
    return None


def _plain(v):
    """True for what can be written inline without a header of its own."""
    if isinstance(v, Mapping):
        return all(_plain(x) for x in v.values())
    items = _as_list(v)
    if items is not None:
        return all(not isinstance(x, Mapping) or _plain(x) for x in items)
    return True


def _value(v, path):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_key(k, path)} = {_value(x, path + [k])}" for k, x in v.items()) + " }" \
            if v else "{}"
    items = _as_list(v)
    if items is not None:
        return "[" + ", ".join(_value(x, path + [i]) for i, x in enumerate(items)) + "]"
    if v is None:
        raise TypeError(f"{_where(path)}: None has no TOML form; leave the key out for its default")
    raise TypeError(f"{_where(path)}: {type(v).__name__} has no TOML form (numbers, strings, booleans, "
                    f"lists and dicts do)")


def _table(lines, path, names, table, header):
    """Writes `table` under `header` ('[a.b]', '[[a.b]]' or None at the top): its plain keys
    first, since every key after a header belongs to it, then its sub-tables."""
    if header:
        if lines:
            lines.append("")
        lines.append(header)
    nested = []
    for k, v in table.items():
        name = _key(k, path)
        if _is_table_list(v) or (isinstance(v, Mapping) and (not path or not _plain(v))):
            nested.append((k, name, v))
        else:
            lines.append(f"{name} = {_value(v, path + [k])}")
    for k, name, v in nested:
        dotted = ".".join(names + [name])
        if isinstance(v, Mapping):
            _table(lines, path + [k], names + [name], v, f"[{dotted}]")
        else:
            for i, e in enumerate(v):
                _table(lines, path + [k, i], names + [name], e, f"[[{dotted}]]")


def to_toml(scene):
    """The TOML text of a scene given as a dict (the schema of data/scenes/demo.toml: table
    names as keys, lists of dicts for [[material]], [[shape]] and the other arrays of
    tables). Raises TypeError, naming the key path, for a value TOML cannot hold (None, an
    object); the scene's own checks come when Scene.from_toml reads the text."""
    if not isinstance(scene, Mapping):
        raise TypeError(f"a scene is a dict of tables, not {type(scene).__name__}")
    lines = []
    _table(lines, [], [], scene, None)
    return "\n".join(lines) + "\n"
