"""YAML read with safe loading into plain data, with the line of every value.

A :class:`Document` is what validation reports errors against: the data, the line of every
value keyed by its path (``("contacts", 1, "mode")``), and the paths that ``--set`` overrides
replaced. An error at or under an overridden path names the override, never a line of the file.
"""

from __future__ import annotations

import yaml

from ..errors import InputError


def key_name(path) -> str:
    """A path as it is written in messages: ``contacts[1].mode``."""
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out


class Document:
    """Plain scenario data, the YAML line of every value, and the overridden paths."""

    def __init__(self, data, lines=None, file=None, overridden=None):
        self.data = data
        self.lines = lines or {}  # path tuple -> line
        self.file = file
        self.overridden = overridden or {}  # resolved path tuple -> "--set PATH=VALUE"

    def override_of(self, path) -> str | None:
        """The override that replaced ``path`` or one of its parents, if any."""
        path = tuple(path)
        for k in range(len(path), 0, -1):
            if path[:k] in self.overridden:
                return self.overridden[path[:k]]
        return None

    def error(self, path, message):
        override = self.override_of(path)
        line = None if override else self.lines.get(tuple(path))
        raise InputError(message, self.file, key_name(path), line, override)


def compose(text: str, file: str):
    """YAML text -> (plain data, {path tuple: line}); keys must be names and appear once."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(f"not valid YAML: {problem}", file, None, line) from None
    constructor = yaml.SafeLoader("")
    lines = {}

    def convert(n, path):
        lines[tuple(path)] = n.start_mark.line + 1
        if isinstance(n, yaml.MappingNode):
            out = {}
            for k, v in n.value:
                key = constructor.construct_object(k)
                if not isinstance(key, (str, int)) or isinstance(key, bool):
                    raise InputError(f"keys must be names, not {key!r}", file, key_name(path),
                                     k.start_mark.line + 1)
                key = str(key)
                if key in out:
                    raise InputError("duplicate key", file, key_name(path + [key]), k.start_mark.line + 1)
                out[key] = convert(v, path + [key])
            return out
        if isinstance(n, yaml.SequenceNode):
            return [convert(v, path + [i]) for i, v in enumerate(n.value)]
        try:
            return constructor.construct_object(n)
        except yaml.YAMLError as exc:
            raise InputError(f"cannot read value: {exc}", file, key_name(path), n.start_mark.line + 1) from None

    if node is None:
        return {}, lines
    return convert(node, []), lines
