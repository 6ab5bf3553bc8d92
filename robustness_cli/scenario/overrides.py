"""``--set PATH=VALUE`` overrides: one value of the scenario data by its dotted path."""

from __future__ import annotations

import yaml

from ..errors import InputError
from .document import read_value
from .fields import did_you_mean


def parse_override(text: str) -> tuple[str, object]:
    """``PATH=VALUE`` -> (PATH, value); VALUE is read as a YAML scalar or flow collection, as a
    scenario file is read (``1e-6`` is a number)."""
    if "=" not in text:
        raise InputError(f"--set expects PATH=VALUE, got {text!r}")
    path, value = text.split("=", 1)
    path = path.strip()
    if not path:
        raise InputError(f"--set expects PATH=VALUE, got {text!r}")
    try:
        parsed = read_value(value) if value.strip() else ""
    except InputError as exc:
        raise InputError(f"--set {path}: cannot read value {_short(value)}: {exc.message}") from None
    return path, parsed


def _short(text: str) -> str:
    return repr(text if len(text) <= 60 else text[:60] + "...")


def override_text(path: str, value) -> str:
    """How messages name an override: ``--set PATH=VALUE``, the value as YAML would write it."""
    text = yaml.safe_dump(value, default_flow_style=True, sort_keys=False, width=float("inf")).strip()
    if text.endswith("..."):  # a plain scalar's document end
        text = text[:-3].rstrip()
    return f"--set {path}={text}"


def apply_override(data: dict, path: str, value, file=None) -> tuple:
    """Set one value by dotted path; list items are addressed by index or by their ``name``.

    Returns the path as validation sees it: names resolved to list indices (``contacts.floor.mode``
    -> ``("contacts", 0, "mode")``).
    """
    parts = path.split(".")
    node = data
    resolved = []
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        where = ".".join(parts[: i + 1])
        if isinstance(node, list):
            if part.lstrip("-").isdigit():
                idx = int(part)
                if not -len(node) <= idx < len(node):
                    raise InputError(f"--set {path}: no item {idx} in {where.rsplit('.', 1)[0]}", file)
            else:
                names = [item.get("name") if isinstance(item, dict) else None for item in node]
                if part not in names:
                    hint = did_you_mean(part, [n for n in names if isinstance(n, str)])
                    raise InputError(f"--set {path}: no item named {part!r}{hint}", file)
                idx = names.index(part)
            resolved.append(idx % len(node))
            if last:
                node[idx] = value
            else:
                node = node[idx]
        elif isinstance(node, dict):
            resolved.append(part)
            if last:
                node[part] = value
            else:
                if part not in node or node[part] is None:
                    node[part] = {}
                node = node[part]
        else:
            raise InputError(f"--set {path}: {'.'.join(parts[:i])} is not a mapping or list", file)
    return tuple(resolved)
