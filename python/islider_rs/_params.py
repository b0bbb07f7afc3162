"""Mechanism parameters (docs/model.md §1), checked by the Rust core.

The fields are the core's table (``params_table!`` in
rust/islider-core/src/model/params.rs: names, units, defaults); their types are
written here for type checkers, as the class's annotations and as
:class:`ParamsKw`, and tests/test_params.py checks both against the table.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, TypedDict

from . import _core
from ._vocab import PARAMS
from .units import quantities_to_si, warn_implausible

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    from typing_extensions import Unpack

FIELDS: tuple[str, ...] = tuple(PARAMS)
UNITS: dict[str, str] = {name: f.unit for name, f in PARAMS.items()}
_DEFAULTS: dict[str, float] = {name: f.default for name, f in PARAMS.items()}


class ParamsKw(TypedDict, total=False):
    """The fields as keywords of ``Params(...)`` and ``p.replace(...)``
    [m, kg, m/s², 1, N/m, Pa]."""

    l1: float
    l2: float
    l3: float
    ls: float
    d: float
    e: float
    m1: float
    m2: float
    m3: float
    m4: float
    ms: float
    g: float
    mu: float
    k: float
    gr: float
    pc: float
    bore: float


class Params:
    """Parameters of the intermittent slider–crank (SI units).

    ``Params()`` gives the paper's section 5 values; keyword arguments
    override them. Construction checks the rules that hold for every
    mechanism (finite values, positive lengths and gear ratio, non-negative
    masses, friction and stiffness): a ``DesignError`` (``ValueError``)
    names the parameter and the rule, a ``TypeError`` a value that is not a
    real number, an ``UnknownNameError`` a misspelt field. The stop rules
    (on d and e) belong to the intermittent mechanism and are checked where
    it is used (``simulate``, ``kinematics``, ``critical_angles``, ...), or
    at once with :meth:`check`.

    Fields: l1, l2, l3 (crank, rod AB, rod CD) [m]; ls (cylinder free length)
    [m]; d, e (right and left stop, x_D = l1 + d, l1 + e) [m]; m1, m2, m3, m4,
    ms (crank, AB, CD, slider, cylinder) [kg]; g [m/s²]; mu (slider friction)
    [-]; k (spring) [N/m]; gr (gear ratio) [-]; pc (supply pressure, gauge)
    [Pa] and bore [m] of the pressure cylinder (``cylinder="pressure"``). A
    ``pint.Quantity`` (``l1=Q_(65, "mm")``) is converted to SI; a bare number
    far outside this mechanism's conventions (``l1=65``, 65 m) warns
    (``PlausibilityWarning``) naming the unit probably meant.
    """

    __slots__ = FIELDS
    l1: float
    l2: float
    l3: float
    ls: float
    d: float
    e: float
    m1: float
    m2: float
    m3: float
    m4: float
    ms: float
    g: float
    mu: float
    k: float
    gr: float
    pc: float
    bore: float

    def __init__(self, **kwargs: Unpack[ParamsKw]) -> None:
        typed: dict[str, Any] = dict(kwargs)
        values = {**_DEFAULTS, **quantities_to_si(typed, UNITS)}  # pint.Quantity too
        _core.validate_params(values)  # unknown names too (UnknownNameError)
        warn_implausible(typed, UNITS)  # Params(l1=65): mm? (bare numbers only)
        for name, value in values.items():
            object.__setattr__(self, name, float(value))

    def check(self, mechanism: str = "intermittent") -> Params:
        """Check every rule of ``mechanism`` (docs/model.md §3) and return
        self; DesignError names the parameter and the rule."""
        _core.validate_params(self.to_dict(), mechanism)
        return self

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("Params is immutable: use p.replace(name=value)")

    def replace(self, **kwargs: Unpack[ParamsKw]) -> Params:
        """A new Params with some fields changed."""
        values: dict[str, Any] = {**self.to_dict(), **kwargs}
        return Params(**values)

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

    def __reduce__(self) -> tuple[Any, tuple[dict[str, float]]]:  # picklable for Dask
        return (_params_from_dict, (self.to_dict(),))


def _params_from_dict(d: dict[str, float]) -> Params:
    return Params(**d)


def params_or_default(base: Any, name: str = "base") -> Params:
    """``base``, or the paper's design for None; TypeError for anything else."""
    if base is None:
        return Params()
    if not isinstance(base, Params):
        raise TypeError(f"{name} must be islider_rs.Params, not {type(base).__name__}")
    return base
