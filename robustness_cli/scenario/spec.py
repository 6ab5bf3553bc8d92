"""The scenario format declared once: each section's keys and what each key holds.

A :class:`Table` is one section (``object``, a contact, ``settings`` ...): its keys in order, a
*kind* per key (a number, a 3-vector, a choice, a nested section ...) and *rules* between keys
(rules.py: exactly one of position, face or line; mass or density ...). The section validators check keys,
values and rules through these objects; ``robustness_cli.schemas`` builds the JSON Schema from the
same tables, so the two cannot drift. Kinds and rules have ``check`` (raises through the
document, with the validator's message) and ``schema`` (their JSON Schema fragment).

Every number of a kind has a kind of quantity (limits.Range: a length, a mass, ... or any number)
and every list that can grow a size limit (limits.MAX_*): the validator checks both, and the
schema says the largest magnitude and the most items, so that what the schema refuses the
validator refuses too (the validator also refuses nonzero magnitudes below the range, which the
schema leaves to it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .. import limits
from . import fields
from .rules import Required, run

NUMBER = {"type": "number"}


def number_schema(quantity: limits.Range = limits.NUMBER, minimum: float | None = None,
                  strict: bool = False) -> dict:
    """A number of ``quantity``'s range: at most its largest magnitude, and at least ``minimum``."""
    out = dict(NUMBER)
    if minimum is None or minimum < -quantity.largest:
        out["minimum"] = -quantity.largest
    else:
        out["exclusiveMinimum" if strict else "minimum"] = minimum
    out["maximum"] = quantity.largest
    return out


def _at_most(schema: dict, most: int | None) -> dict:
    return {**schema, "maxItems": most} if most is not None else schema


def _described(schema: dict, about: str) -> dict:
    return {**schema, "description": about} if about else schema


# --------------------------------------------------------------------------------------------
# kinds: what one value holds

@dataclass(frozen=True)
class Number:
    """A number of the kind ``quantity`` (limits.py: its range of magnitudes)."""

    about: str = ""
    minimum: float | None = None
    strict: bool = False  # greater than the minimum, not equal to it
    quantity: limits.Range = limits.NUMBER

    def check(self, doc, path, v):
        return fields.number(doc, path, v, minimum=self.minimum, strict=self.strict, quantity=self.quantity)

    def schema(self) -> dict:
        return number_schema(self.quantity, self.minimum, self.strict)


@dataclass(frozen=True)
class Whole:
    """A whole number of at least ``minimum`` and at most ``maximum`` (a limit of limits.py)."""

    about: str = ""
    minimum: int = 0
    maximum: int | None = None

    def check(self, doc, path, v):
        return fields.whole(doc, path, v, self.minimum, self.maximum)

    def schema(self) -> dict:
        out = {"type": "integer", "minimum": self.minimum}
        if self.maximum is not None:
            out["maximum"] = self.maximum
        return out


@dataclass(frozen=True)
class Boolean:
    about: str = ""

    def check(self, doc, path, v):
        return fields.boolean(doc, path, v)

    def schema(self) -> dict:
        return {"type": "boolean"}


@dataclass(frozen=True)
class Text:
    """Any text; ``what`` names it in the message (``expected a name, got a number``)."""

    about: str = ""
    what: str = "text"

    def check(self, doc, path, v):
        if not isinstance(v, str):
            doc.error(path, f"expected {self.what}, got {fields.kind(v)}")
        return v

    def schema(self) -> dict:
        return {"type": "string"}


@dataclass(frozen=True)
class Name:
    """A non-empty name of a contact, a plane ...; ``what`` is what needs it."""

    about: str = ""
    what: str = "contact"

    def check(self, doc, path, v):
        return fields.name(doc, path, v, self.what)

    def schema(self) -> dict:
        return {"type": "string", "pattern": r"\S"}


@dataclass(frozen=True)
class FileName:
    """The path of a file (not empty)."""

    about: str = ""

    def check(self, doc, path, v):
        if not isinstance(v, str) or not v.strip():
            doc.error(path, f"expected the path of a file, got {fields.kind(v)}")
        return v

    def schema(self) -> dict:
        return {"type": "string", "minLength": 1}


@dataclass(frozen=True)
class Choice:
    options: tuple
    about: str = ""

    def check(self, doc, path, v):
        return fields.choice(doc, path, v, self.options)

    def schema(self) -> dict:
        return {"enum": list(self.options)}

    def fits(self, v) -> bool:
        return isinstance(v, str)


@dataclass(frozen=True)
class Vector:
    """``n`` numbers of the kind ``quantity``."""

    n: int = 3
    about: str = ""
    nonzero: bool = False
    quantity: limits.Range = limits.NUMBER

    def check(self, doc, path, v):
        return fields.vector(doc, path, v, self.n, nonzero=self.nonzero, quantity=self.quantity)

    def schema(self) -> dict:
        return {"type": "array", "items": number_schema(self.quantity), "minItems": self.n, "maxItems": self.n}

    def fits(self, v) -> bool:
        return isinstance(v, list) and bool(v) and not isinstance(v[0], list)


@dataclass(frozen=True)
class Matrix:
    """A matrix of numbers: ``rows`` x ``cols`` (None: any number), of at most ``most_rows`` rows
    and ``most_cols`` columns when those are free (limits of limits.py, named ``rows_what`` and
    ``cols_what`` in the message)."""

    rows: int | None = None
    cols: int | None = None
    about: str = ""
    most_rows: int | None = None
    most_cols: int | None = None
    rows_what: str = "rows"
    cols_what: str = "columns"

    def check(self, doc, path, v):
        if self.most_rows is not None:
            fields.at_most(doc, path, v, self.most_rows, self.rows_what)
        m = fields.matrix(doc, path, v, self.rows, self.cols)
        if self.most_cols is not None and m.shape[1] > self.most_cols:
            doc.error(path, f"at most {self.most_cols} {self.cols_what}, got {m.shape[1]}")
        return m

    def schema(self) -> dict:
        row = {"type": "array", "items": number_schema(), "minItems": self.cols or 1}
        if self.cols:
            row["maxItems"] = self.cols
        elif self.most_cols is not None:
            row["maxItems"] = self.most_cols
        out = {"type": "array", "items": row, "minItems": self.rows or 1}
        if self.rows:
            out["maxItems"] = self.rows
        elif self.most_rows is not None:
            out["maxItems"] = self.most_rows
        return out


@dataclass(frozen=True)
class Points:
    """A list of 3-D points (lengths), at most ``most`` of them (named ``what`` in the message)."""

    about: str = ""
    most: int | None = None
    what: str = "points"

    def check(self, doc, path, v):
        if self.most is not None:
            fields.at_most(doc, path, v, self.most, self.what)
        return fields.points(doc, path, v)

    def schema(self) -> dict:
        return _at_most({"type": "array", "items": Vector(3, quantity=limits.LENGTH).schema()}, self.most)


@dataclass(frozen=True)
class IndexLists:
    """A non-empty list of lists of vertex indices (a polyhedron's faces; bodies.py checks each),
    at most ``most`` of them."""

    about: str = ""
    most: int | None = None

    def check(self, doc, path, v):
        if not isinstance(v, list) or not v:
            doc.error(path, f"expected a list of faces (lists of vertex indices), got {fields.kind(v)}")
        if self.most is not None:
            fields.at_most(doc, path, v, self.most, "faces")
        return v

    def schema(self) -> dict:
        return _at_most({"type": "array", "minItems": 1,
                         "items": {"type": "array", "minItems": 3, "items": {"type": "integer", "minimum": 0}}},
                        self.most)


@dataclass(frozen=True)
class Either:
    """One of several kinds, told apart by the value's shape (the first kind that ``fits`` it;
    otherwise the last kind checks it and says what is wrong)."""

    kinds: tuple
    about: str = ""

    def pick(self, v):
        for k in self.kinds[:-1]:
            if k.fits(v):
                return k
        return self.kinds[-1]

    def check(self, doc, path, v):
        return self.pick(v).check(doc, path, v)

    def schema(self) -> dict:
        return {"anyOf": [k.schema() for k in self.kinds]}


@dataclass(frozen=True)
class OneOrList:
    """One item, or a list of at most ``most`` items (``expect:`` cases, ``sweep.methods``): the
    section checks each item with ``item``, and the count with :meth:`items`."""

    item: object
    about: str = ""
    nonempty: bool = False
    most: int | None = None
    what: str = "items"

    def items(self, doc, path, v) -> list:
        """``v`` as a list of items, at most ``most`` of them."""
        items = v if isinstance(v, list) else [v]
        if self.most is not None:
            fields.at_most(doc, path, items, self.most, self.what)
        return items

    def schema(self) -> dict:
        many = _at_most({"type": "array", "items": self.item.schema()}, self.most)
        if self.nonempty:
            many["minItems"] = 1
        return {"anyOf": [self.item.schema(), many]}


@dataclass(frozen=True)
class Section:
    """A nested section: a mapping with the keys of ``table``."""

    table: Table
    about: str = ""

    def check(self, doc, path, v):
        return self.table.check(doc, path, v)

    def schema(self) -> dict:
        return {"$ref": f"#/$defs/{self.table.name}"}


@dataclass(frozen=True)
class ListOf:
    """A non-empty list of at most ``most`` items; ``what`` names them in the message. ``empty_ok``:
    a rule of the section says when it may be empty (the schema then leaves that to the rule)."""

    item: object
    what: str
    about: str = ""
    empty_ok: bool = False
    most: int | None = None

    def check(self, doc, path, v):
        if not isinstance(v, list) or not v:
            doc.error(path, f"expected a non-empty list of {self.what}")
        if self.most is not None:
            fields.at_most(doc, path, v, self.most, self.what)
        return v

    def schema(self) -> dict:
        out = _at_most({"type": "array", "items": self.item.schema()}, self.most)
        if not self.empty_ok:
            out["minItems"] = 1
        return out


@dataclass(frozen=True)
class Overrides:
    """A mapping of dotted scenario paths to values (``expect: set:``)."""

    about: str = ""

    def check(self, doc, path, v):
        return fields.mapping(doc, path, v)

    def schema(self) -> dict:
        return {"type": "object"}


@dataclass(frozen=True)
class Grid:
    """``sweep.parameters``: dotted paths to a range (``ranges``, a table) or a list of single values."""

    ranges: Table
    about: str = ""
    message: str = ("expected a mapping of dotted paths to ranges ({start, stop, step}) or lists of values")

    def check(self, doc, path, v):
        if not isinstance(v, dict) or not v:
            doc.error(path, self.message)
        return v

    def schema(self) -> dict:
        single = {"type": ["number", "string", "boolean"]}
        return {"type": "object", "minProperties": 1,
                "additionalProperties": {"anyOf": [Section(self.ranges).schema(),
                                                   {"type": "array", "minItems": 1, "items": single}]}}


@dataclass(frozen=True)
class Nullable:
    """A key that may also be written empty (``settings:`` with nothing after it): as if absent."""

    kind: object

    @property
    def about(self) -> str:
        return self.kind.about

    def check(self, doc, path, v):
        return self.kind.check(doc, path, v)

    def schema(self) -> dict:
        return {"anyOf": [self.kind.schema(), {"type": "null"}]}


# --------------------------------------------------------------------------------------------
# a section

_MISSING = object()


@dataclass(frozen=True, eq=False)
class Table:
    """One section of the format: ``fields`` maps each key, in order, to its kind."""

    name: str  # the JSON Schema definition's name
    about: str
    fields: dict
    rules: tuple = ()
    extra: dict = field(default_factory=dict)  # more of the schema, for rules no Rule above says

    @property
    def keys(self) -> tuple:
        return tuple(self.fields)

    def check(self, doc, path, m) -> dict:
        """``m`` is a mapping whose keys are all of this table (the unknown one named otherwise)."""
        fields.mapping(doc, path, m)
        fields.keys(doc, path, m, self.keys)
        return m

    def value(self, doc, path, m, key, default=_MISSING):
        """The value of ``key`` in ``m``, checked by its kind (``default`` when absent, also checked)."""
        v = m.get(key, default) if default is not _MISSING else m[key]
        return self.fields[key].check(doc, list(path) + [key], v)

    def rule(self, doc, path, m, rule):
        """Check one of this table's rules (which must be declared in it, to be in the schema)."""
        assert rule in self.rules or any(rule in getattr(r, "then", ()) + getattr(r, "otherwise", ())
                                         for r in self.rules), rule
        return run(rule, doc, path, m, self)

    def schema(self) -> dict:
        props = {k: _described(kind.schema(), kind.about) for k, kind in self.fields.items()}
        out = {"type": "object", "description": self.about, "properties": props, "additionalProperties": False}
        required = [r.key for r in self.rules if isinstance(r, Required)]
        if required:
            out["required"] = required
        others = [r.schema() for r in self.rules if not isinstance(r, Required)]
        if others:
            out["allOf"] = others
        out.update(self.extra)
        return out


def tables(root: Table) -> list:
    """Every table reachable from ``root``, ``root`` first, each once."""
    out, todo = [], [root]
    while todo:
        t = todo.pop(0)
        if any(t is o for o in out):
            continue
        out.append(t)
        for kind in t.fields.values():
            todo += list(_nested(kind))
    return out


def _nested(kind):
    if isinstance(kind, Section):
        yield kind.table
    elif isinstance(kind, Grid):
        yield kind.ranges
    for attr in ("kind", "item"):
        if hasattr(kind, attr):
            yield from _nested(getattr(kind, attr))
    for k in getattr(kind, "kinds", ()):
        yield from _nested(k)
