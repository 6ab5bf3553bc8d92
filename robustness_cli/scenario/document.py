"""YAML read with safe loading into plain data, with the line of every value.

A :class:`Document` is what validation reports errors against: the data, the line of every
value keyed by its path (``("contacts", 1, "mode")``), and the paths that ``--set`` overrides
replaced. An error at or under an overridden path names the override, never a line of the file.

The plain data is built from YAML's events, one at a time, within the limits of limits.py: the
text's size, the number of values (an alias counts as all the values it stands for), the depth
of nesting and the length of a number. Plain scalars are read as YAML 1.2's core schema reads
them, which is how JSON reads numbers: ``1e-3`` is a number, ``true`` and ``false`` are the
booleans, ``yes`` and ``on`` are text. Tags other than the core ones (``!!str``, ``!!int``,
``!!float``, ``!!bool``, ``!!null``, ``!!seq``, ``!!map``) and merge keys (``<<``) are errors.
"""

from __future__ import annotations

import copy
import math
import re

import yaml

from .. import limits
from ..errors import InputError

#: libyaml's parser where PyYAML has it (about 20 times faster), else PyYAML's own.
_LOADER = getattr(yaml, "CSafeLoader", None) or yaml.SafeLoader

_CORE = "tag:yaml.org,2002:"
#: The core schema's numbers (one alternative each, the name says which).
_NUMBER = re.compile(r"(?P<int>[-+]?[0-9]+)|(?P<oct>0o[0-7]+)|(?P<hex>0x[0-9a-fA-F]+)"
                     r"|(?P<float>[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?)"
                     r"|(?P<inf>[-+]?\.(?:inf|Inf|INF))|(?P<nan>\.(?:nan|NaN|NAN))")
_NUMBER_START = frozenset("0123456789+-.")
_NULL = ("", "~", "null", "Null", "NULL")
_TRUE = ("true", "True", "TRUE")
_FALSE = ("false", "False", "FALSE")
_SUPPORTED = "a scenario holds numbers, text, true or false, null, lists and mappings"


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
    """YAML text -> (plain data, {path tuple: line}); keys must be names and appear once.

    An empty document is an empty mapping.
    """
    value, lines = _read(text, file)
    return ({} if value is _EMPTY else value), lines


def read_value(text: str):
    """One value written in YAML (a ``--set`` value): the same reading and limits as a file."""
    value, _ = _read(text, None)
    return None if value is _EMPTY else value


# --------------------------------------------------------------------------------------------
# scalars

def _tag_text(tag: str) -> str:
    return "!!" + tag[len(_CORE):] if tag.startswith(_CORE) else tag


def _short(text: str) -> str:
    return repr(text if len(text) <= 40 else text[:40] + "...")


def _number(text: str):
    """(what the core schema reads ``text`` as: int, oct, hex, float, inf or nan, or None; the number)."""
    m = _NUMBER.fullmatch(text) if text and text[0] in _NUMBER_START else None
    if m is None:
        return None, None
    what = m.lastgroup
    if len(text) > limits.MAX_NUMBER_CHARS:
        raise ValueError(f"a number of {len(text)} characters is too long (at most {limits.MAX_NUMBER_CHARS})")
    if what == "int":
        return what, int(text)
    if what in ("oct", "hex"):
        return what, int(text[2:], 8 if what == "oct" else 16)
    if what == "inf":
        return what, -math.inf if text[0] == "-" else math.inf
    if what == "nan":
        return what, math.nan
    v = float(text)
    if math.isinf(v):
        raise ValueError(f"{text} is beyond the range of float64 numbers (at most {limits.FLOAT_MAX:.4g} in magnitude)")
    if v == 0 and any(c in "123456789" for c in re.split("[eE]", text)[0]):
        raise ValueError(f"{text} is too small to be a float64 number (at least {limits.FLOAT_MIN:.4g} in magnitude, "
                         "or 0)")
    return what, v


_WORDS = {**{w: None for w in _NULL}, **{w: True for w in _TRUE}, **{w: False for w in _FALSE}}


def _plain(text: str):
    """A plain (unquoted, untagged) scalar as the YAML 1.2 core schema resolves it."""
    if text in _WORDS:
        return _WORDS[text]
    what, v = _number(text)
    return text if what is None else v


def _scalar(ev):
    """The value of a scalar event; ValueError says why it has none."""
    tag = ev.tag
    if tag is None or tag == "!":  # untagged: plain scalars resolve, quoted ones are text
        return _plain(ev.value) if tag is None and ev.implicit[0] else ev.value
    text = ev.value
    name = tag[len(_CORE):] if tag.startswith(_CORE) else None
    if name == "str":
        return text
    if name == "null" and text in _NULL:
        return None
    if name == "bool" and text in _TRUE + _FALSE:
        return text in _TRUE
    if name in ("int", "float"):
        what, v = _number(text)
        if name == "int" and what in ("int", "oct", "hex"):
            return v
        if name == "float" and what is not None:
            return float(v)
    if name in ("null", "bool", "int", "float"):
        raise ValueError(f"cannot read {_short(text)} as {_tag_text(tag)}")
    raise ValueError(f"the tag {_tag_text(tag)} is not supported: {_SUPPORTED}")


# --------------------------------------------------------------------------------------------
# the document, event by event

_EMPTY = object()  # an empty stream
_NO_KEY = object()
_OPEN = object()  # an anchor whose value is still being read


class _BeyondLimit(InputError):
    """A document beyond a limit of limits.py: reported at once, the rest left unread."""


class _Frame:
    """A list or mapping being read: its path, its anchor, where its lines and values start."""

    __slots__ = ("container", "is_map", "path", "anchor", "first_line", "first_node", "key")

    def __init__(self, container, path, anchor, first_line, first_node):
        self.container = container
        self.is_map = isinstance(container, dict)
        self.path = path  # a tuple
        self.anchor = anchor
        self.first_line = first_line
        self.first_node = first_node
        self.key = _NO_KEY


def _read(text: str, file):
    if len(text) > limits.MAX_INPUT_BYTES or len(text.encode("utf-8", "surrogatepass")) > limits.MAX_INPUT_BYTES:
        raise InputError(f"more than {limits.MAX_INPUT_BYTES} bytes: too large for a scenario", file)
    loader = _LOADER(text)
    try:
        try:
            return _Reader(file).read(loader)
        except _BeyondLimit:
            raise
        except InputError:
            while loader.check_event():  # text that is not valid YAML is reported as that first
                loader.get_event()
            raise
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = " ".join(str(exc.problem or exc).split())
        raise InputError(f"not valid YAML: {problem}", file, None, mark.line + 1 if mark else None) from None
    except yaml.YAMLError as exc:  # a character YAML does not allow (the reader's error has a position)
        position = getattr(exc, "position", None)
        line = text.count("\n", 0, position) + 1 if isinstance(position, int) else None
        problem = (str(exc).splitlines() or ["unreadable"])[0]
        raise InputError(f"not valid YAML: {problem}", file, None, line) from None
    finally:
        loader.dispose()


class _Reader:
    """Plain data from YAML's events, one at a time, counting values and depth as it goes."""

    def __init__(self, file):
        self.file = file
        self.lines = []  # (path tuple, line), in document order
        self.anchors = {}  # name -> (value, [(relative path, line)], values) or _OPEN
        self.nodes = 0
        self.stack = []
        self.root = _EMPTY
        self.documents = 0

    def fail(self, message, path, line, error=InputError):
        raise error(message, self.file, key_name(path) or None, line)

    def count(self, n, path, line):
        self.nodes += n
        if self.nodes > limits.MAX_NODES:
            self.fail(f"more than {limits.MAX_NODES} values (lists, mappings and scalars, an alias counting as "
                      "all it stands for): too large for a scenario", path, line, _BeyondLimit)

    def read(self, loader):
        scalar, alias, ends = yaml.ScalarEvent, yaml.AliasEvent, (yaml.SequenceEndEvent, yaml.MappingEndEvent)
        starts = (yaml.SequenceStartEvent, yaml.MappingStartEvent)
        while loader.check_event():
            ev = loader.get_event()
            kind = type(ev)
            if kind is scalar or kind is alias or kind in starts:
                self.node(ev, kind, ev.start_mark.line + 1)
            elif kind in ends:
                self.close()
            elif kind is yaml.DocumentStartEvent:
                self.documents += 1
                if self.documents > 1:
                    self.fail("expected one document, found another (---)", (), ev.start_mark.line + 1)
        return self.root, dict(self.lines)

    def node(self, ev, kind, line):
        stack = self.stack
        if stack:
            top = stack[-1]
            if top.is_map:
                if top.key is _NO_KEY:
                    self.key(ev, kind, top, line)
                    return
                path = top.path + (top.key,)
            else:
                path = top.path + (len(top.container),)
        else:
            top, path = None, ()
        if kind is yaml.AliasEvent:
            self.attach(top, self.alias(ev, path, line))
            return
        self.nodes += 1
        if self.nodes > limits.MAX_NODES:
            self.count(0, path, line)
        self.lines.append((path, line))
        if kind is yaml.ScalarEvent:
            value = self.scalar(ev, path, line)
            if ev.anchor is not None:
                self.anchors[ev.anchor] = (value, [((), line)], 1)
            self.attach(top, value)
            return
        is_map = kind is yaml.MappingStartEvent
        if ev.tag not in (None, "!", _CORE + ("map" if is_map else "seq")):
            self.fail(f"the tag {_tag_text(ev.tag)} is not supported on a {'mapping' if is_map else 'list'}: "
                      f"{_SUPPORTED}", path, line)
        if len(stack) >= limits.MAX_DEPTH:
            self.fail(f"lists and mappings nested more than {limits.MAX_DEPTH} deep: too deep for a scenario",
                      path, line, _BeyondLimit)
        container = {} if is_map else []
        self.attach(top, container)
        if ev.anchor is not None:
            self.anchors[ev.anchor] = _OPEN
        stack.append(_Frame(container, path, ev.anchor, len(self.lines) - 1, self.nodes - 1))

    def close(self):
        f = self.stack.pop()
        if f.anchor is not None:
            depth = len(f.path)
            self.anchors[f.anchor] = (f.container, [(p[depth:], ln) for p, ln in self.lines[f.first_line:]],
                                      self.nodes - f.first_node)

    def attach(self, top, value):
        if top is None:
            self.root = value
        elif top.is_map:
            top.container[top.key] = value
            top.key = _NO_KEY
        else:
            top.container.append(value)

    def scalar(self, ev, path, line):
        tag = ev.tag
        if tag is None and ev.implicit[0]:  # the common case, plain and untagged
            text = ev.value
            if text in _WORDS:
                return _WORDS[text]
            if not text or text[0] not in _NUMBER_START:
                return text
        try:
            return _scalar(ev)
        except ValueError as exc:
            self.fail(str(exc), path, line)

    def alias(self, ev, path, line):
        """A copy of the anchored value (overrides may change one place, not the other)."""
        found = self.anchors.get(ev.anchor)
        if found is None:
            self.fail(f"the alias *{ev.anchor} has no anchor &{ev.anchor} before it", path, line)
        if found is _OPEN:
            self.fail(f"the alias *{ev.anchor} is inside the value it names (a recursive structure)", path, line)
        value, lines, nodes = found
        self.count(nodes, path, line)
        self.lines.extend((path + rel, ln) for rel, ln in lines)
        return copy.deepcopy(value)

    def key(self, ev, kind, top, line):
        if kind is yaml.SequenceStartEvent or kind is yaml.MappingStartEvent:
            what = "a mapping" if kind is yaml.MappingStartEvent else "a list"
            self.fail(f"keys must be names, not {what}", top.path, line)
        self.count(1, top.path, line)
        if kind is yaml.AliasEvent:
            found = self.anchors.get(ev.anchor)
            if found is None or found is _OPEN:
                self.fail(f"the alias *{ev.anchor} has no anchor &{ev.anchor} before it", top.path, line)
            key = found[0]
        else:
            if ev.tag is None and ev.implicit[0] and ev.value == "<<":
                self.fail("merge keys (<<) are not supported: write the keys out", top.path, line)
            key = self.scalar(ev, top.path, line)
            if ev.anchor is not None:
                self.anchors[ev.anchor] = (key, [((), line)], 1)
        if not isinstance(key, (str, int)) or isinstance(key, bool):
            self.fail(f"keys must be names, not {key!r}", top.path, line)
        key = str(key)
        if key in top.container:
            self.fail("duplicate key", top.path + (key,), line)
        top.key = key
