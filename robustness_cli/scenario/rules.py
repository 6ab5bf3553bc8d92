"""The rules between the keys of one section of the scenario format (exactly one of position, face
or line; mass or density ...). Each has ``check`` (raises through the document, with the
validator's message) and ``schema`` (its JSON Schema fragment); spec.Table holds them."""

from __future__ import annotations

from dataclasses import dataclass


def required(*keys) -> dict:
    return {"required": list(keys)}


def at(path, key):
    return list(path) + ([key] if key is not None else [])


@dataclass(frozen=True)
class Required:
    key: str
    message: str

    def check(self, doc, path, m):
        if self.key not in m:
            doc.error(at(path, self.key), self.message)

    def schema(self) -> dict:
        return required(self.key)


@dataclass(frozen=True)
class OneOf:
    """Exactly one of ``keys``. ``missing`` is said at ``missing_at`` (a key, or None: the section);
    ``many`` (``{given}``: the keys given, comma-separated) at the second key given, or at the
    section when ``many_at_section``."""

    keys: tuple
    missing: str
    many: str
    missing_at: str | None = None
    many_at_section: bool = False

    def check(self, doc, path, m):
        given = [k for k in self.keys if k in m]
        if len(given) > 1:
            doc.error(list(path) if self.many_at_section else at(path, given[1]),
                      self.many.format(given=", ".join(given)))
        if not given:
            doc.error(at(path, self.missing_at), self.missing)

    def schema(self) -> dict:
        return {"oneOf": [required(k) for k in self.keys]}


@dataclass(frozen=True)
class AtMostOne:
    """At most one of ``keys``; the message (``{both}``: the keys given, joined by "and") is said
    at the second key given."""

    keys: tuple
    message: str

    def check(self, doc, path, m):
        given = [k for k in self.keys if k in m]
        if len(given) > 1:
            doc.error(at(path, given[1]), self.message.format(both=" and ".join(given)))

    def schema(self) -> dict:
        pairs = [required(a, b) for i, a in enumerate(self.keys) for b in self.keys[i + 1:]]
        return {"not": {"anyOf": pairs}}


@dataclass(frozen=True)
class AnyOf:
    """At least one of ``keys``, said at the section."""

    keys: tuple
    message: str

    def check(self, doc, path, m):
        if not any(k in m for k in self.keys):
            doc.error(list(path), self.message)

    def schema(self) -> dict:
        return {"anyOf": [required(k) for k in self.keys]}


@dataclass(frozen=True)
class Needs:
    """``key`` needs one of ``others`` beside it; said at ``key``."""

    key: str
    others: tuple
    message: str

    def check(self, doc, path, m):
        if self.key in m and not any(k in m for k in self.others):
            doc.error(at(path, self.key), self.message)

    def schema(self) -> dict:
        return {"if": required(self.key), "then": {"anyOf": [required(k) for k in self.others]}}


@dataclass(frozen=True)
class Excludes:
    """Beside ``key``, none of ``others``; said at the other key (``{key}`` in the message)."""

    key: str
    others: tuple
    message: str

    def check(self, doc, path, m):
        if self.key in m:
            for k in self.others:
                if k in m:
                    doc.error(at(path, k), self.message.format(key=k))

    def schema(self) -> dict:
        return {"not": {"anyOf": [required(self.key, k) for k in self.others]}}


@dataclass(frozen=True)
class Forbids:
    """None of ``keys`` (used as a branch of :class:`When`); ``{key}`` in the message."""

    keys: tuple
    message: str

    def check(self, doc, path, m):
        for k in self.keys:
            if k in m:
                doc.error(at(path, k), self.message.format(key=k))

    def schema(self) -> dict:
        return {"not": {"anyOf": [required(k) for k in self.keys]}}


@dataclass(frozen=True)
class When:
    """Rules that hold when ``key`` (a choice, ``default`` when absent) is ``value``, and others
    otherwise. :meth:`check` checks the key's value first, with the kind its table gives it."""

    key: str
    value: str
    default: str
    then: tuple = ()
    otherwise: tuple = ()

    def check(self, doc, path, m, table):
        v = table.value(doc, path, m, self.key, self.default)
        for rule in self.then if v == self.value else self.otherwise:
            run(rule, doc, path, m, table)
        return v

    def schema(self) -> dict:
        test = {"properties": {self.key: {"const": self.value}}}
        if self.default != self.value:
            test["required"] = [self.key]
        out = {"if": test}
        if self.then:
            out["then"] = {"allOf": [r.schema() for r in self.then]}
        if self.otherwise:
            out["else"] = {"allOf": [r.schema() for r in self.otherwise]}
        return out


def run(rule, doc, path, m, table):
    """Check one rule of ``table`` on the mapping ``m`` at ``path``."""
    return rule.check(doc, path, m, table) if isinstance(rule, When) else rule.check(doc, path, m)
