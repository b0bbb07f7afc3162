"""Mechanism parameters (MODEL.md section 1), validated by the Rust core."""

from __future__ import annotations

from typing import Any

from . import _core

FIELDS: tuple[str, ...] = tuple(_core.param_fields())
UNITS: dict[str, str] = dict(zip(FIELDS, _core.param_units(), strict=True))
_DEFAULTS: dict[str, float] = dict(_core.default_params())


def _real(name: str, value: Any) -> float:
    """The value as a float, or TypeError naming the parameter."""
    if isinstance(value, bool) or not hasattr(value, "__float__"):
        raise TypeError(f"{name} must be a real number, not {type(value).__name__}")
    try:
        return float(value)
    except (TypeError, ValueError) as exc:  # e.g. complex
        raise TypeError(f"{name} must be a real number, not {type(value).__name__}") from exc


class Params:
    """Parameters of the intermittent slider–crank (SI units).

    ``Params()`` gives the paper's section 5 values; keyword arguments
    override them and the result is validated (MODEL.md section 3): a
    ``ValueError`` names the parameter and the rule it breaks, a
    ``TypeError`` a value that is not a real number.

    Fields: l1, l2, l3 (crank, rod AB, rod CD) [m]; ls (cylinder free length)
    [m]; d, e (right and left stop, x_D = l1 + d, l1 + e) [m]; m1, m2, m3, m4,
    ms (crank, AB, CD, slider, cylinder) [kg]; g [m/s²]; mu (slider friction)
    [-]; k (spring) [N/m]; gr (gear ratio) [-].

    The rules checked are those of the intermittent mechanism (the stops
    included); ``mechanism="conventional"`` runs use the same Params and
    ignore d and e.
    """

    __slots__ = FIELDS

    def __init__(self, **kwargs: float) -> None:
        unknown = set(kwargs) - set(FIELDS)
        if unknown:
            name = sorted(unknown)[0]
            raise TypeError(
                f"Params got an unknown parameter '{name}': the fields are {', '.join(FIELDS)}"
            )
        values = dict(_DEFAULTS)
        for name, value in kwargs.items():
            values[name] = _real(name, value)
        _core.validate_params(values, "intermittent")
        for name, value in values.items():
            object.__setattr__(self, name, value)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("Params is immutable: use p.replace(name=value)")

    def replace(self, **kwargs: float) -> Params:
        """A new, validated Params with some fields changed."""
        return Params(**{**self.to_dict(), **kwargs})

    def to_dict(self) -> dict[str, float]:
        """The fields as a dict (``Params(**p.to_dict())`` round-trips)."""
        return {name: getattr(self, name) for name in FIELDS}

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Params) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(tuple(self.to_dict().values()))

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self.to_dict().items())
        return f"Params({inner})"

    def __reduce__(self):  # picklable for Dask
        return (_params_from_dict, (self.to_dict(),))


def _params_from_dict(d: dict[str, float]) -> Params:
    return Params(**d)
