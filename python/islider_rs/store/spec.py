"""What a store holds results of: the spec of its sweep or study (the JSON
attribute ``islider_rs_spec``, everything that determines the numbers),
compared when the store is resumed; a different one is refused, naming
the differences."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

SPEC_ATTR = "islider_rs_spec"


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, Mapping):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _short(v: Any) -> str:
    if isinstance(v, list):
        if len(v) <= 4:
            return repr(v)
        return f"{len(v)} values [{v[0]!r} .. {v[-1]!r}]"
    return repr(v)


def spec_differences(
    stored: dict[str, Any], wanted: dict[str, Any], kind: str = "sweep"
) -> list[str]:
    """One line per key of the two specs whose values differ (``kind``:
    "sweep" or "study", the run the lines speak of)."""
    a, b = _flatten(stored), _flatten(wanted)
    absent = "not swept now" if kind == "sweep" else f"not in this {kind} now"
    diffs = []
    for key in sorted(set(a) | set(b)):
        if key not in a:
            diffs.append(f"{key}: not in the store, {_short(b[key])} now")
        elif key not in b:
            diffs.append(f"{key}: {_short(a[key])} in the store, {absent}")
        elif a[key] != b[key]:
            diffs.append(f"{key}: {_short(a[key])} in the store, {_short(b[key])} now")
    return diffs


def check_spec(path: str, stored_json: Any, spec: Mapping[str, Any], kind: str = "sweep") -> None:
    """ValueError unless the stored spec (the store's attribute as zarr
    reads it: a JSON string, or None) is the wanted one."""
    if stored_json is None:
        raise ValueError(f"{path} exists but is not an islider_rs {kind} store (no {SPEC_ATTR})")
    stored = json.loads(stored_json)
    diffs = spec_differences(stored, json.loads(json.dumps(dict(spec))), kind)
    if diffs:
        raise ValueError(
            f"{path} holds a different {kind}; use another store or delete it. Differences: "
            + "; ".join(diffs[:6])
            + (f"; and {len(diffs) - 6} more" if len(diffs) > 6 else "")
        )
