"""One motor of a catalogue (docs/motor_selection.md): its columns (the
drives' constants as :class:`~islider_rs.DcMotor` and
:class:`~islider_rs.PmServo` take them, the ratings of
:class:`~islider_rs.MotorLimits`, mass and price; units and texts from the
drives' field table and the core's limits) and what a row runs as: its
drive and its limits."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from .._drives import FIELD_HELP, DcMotor, PmServo
from .._motor import MotorLimits
from .._vocab import MOTOR_LIMITS

#: The motor kinds a catalogue row may have, and what each runs as.
KINDS = {
    "dc": "DcMotor at its rated voltage vt",
    "pm": "PmServo under its PI speed loop, held at the crank speed the designer gives",
}

RATINGS = ("torque_cont", "torque_peak", "current_cont", "current_peak", "speed_max")
DC_COLUMNS = ("kt", "kb", "ra", "la", "jm", "bm", "vt")
PM_COLUMNS = ("kt", "jm", "bm")
PM_LOOP = ("iq_max", "kp", "ki")


def _columns() -> dict[str, tuple[str, str, str]]:
    """column -> (SI unit, what it is, who needs it); units and texts from
    the drives' field table and the core's motor limits."""
    cols: dict[str, tuple[str, str, str]] = {
        "name": ("", "the motor's name, unique in the catalogue", "every row"),
        "kind": ("", "; ".join(f"{k}: {v}" for k, v in KINDS.items()), "every row"),
    }
    for name in ("kt", "kb", "ra", "la", "jm", "bm", "vt"):
        unit, text = FIELD_HELP[name]
        need = "dc and pm" if name in PM_COLUMNS else "dc (a pm row may give it; not used)"
        cols[name] = (unit, text + (" (the rated voltage)" if name == "vt" else ""), need)
    for name in PM_LOOP:
        unit, text = FIELD_HELP[name]
        cols[name] = (unit, text, "pm, optional (default: docs/motor_selection.md)")
    for name in RATINGS:
        lim = MOTOR_LIMITS[name]
        cols[name] = (lim.unit, lim.definition.split(":")[0], "every row")
    lim = MOTOR_LIMITS["inertia_ratio_max"]
    cols["inertia_ratio_max"] = (lim.unit, lim.definition, "optional")
    cols["mass"] = ("kg", "the motor's mass", "optional")
    cols["price"] = ("1", "the motor's price, in any one currency (a bare number)", "optional")
    return cols


#: The catalogue's columns: name -> (SI unit, what it is, which rows need it).
COLUMNS: dict[str, tuple[str, str, str]] = _columns()


class CatalogueError(ValueError):
    """A bad catalogue: one line naming the file, the row (``row``: its
    line in a CSV file, its position among the TOML ``[[motor]]`` tables,
    1-based) and the column (``column``)."""

    def __init__(self, message: str, row: int | None = None, column: str | None = None) -> None:
        super().__init__(message)
        self.row = row
        self.column = column


@dataclass(frozen=True)
class Motor:
    """One catalogue row, in SI units (None: not given). The fields are the
    catalogue's columns (:data:`COLUMNS`)."""

    name: str
    kind: str
    kt: float
    jm: float
    bm: float
    torque_cont: float
    torque_peak: float
    current_cont: float
    current_peak: float
    speed_max: float
    kb: float | None = None
    ra: float | None = None
    la: float | None = None
    vt: float | None = None
    iq_max: float | None = None
    kp: float | None = None
    ki: float | None = None
    inertia_ratio_max: float | None = None
    mass: float | None = None
    price: float | None = None

    def drive(self, crank_speed: float | None = None) -> DcMotor | PmServo:
        """The drive this row runs as: a ``dc`` row the DcMotor at its rated
        voltage ``vt``; a ``pm`` row the PmServo whose PI speed loop holds
        the crank at ``crank_speed`` [rad/s] (required for a pm row), with
        the row's ``iq_max``, ``kp``, ``ki`` or, where blank, the defaults:
        iq_max = min(current_peak, torque_peak / kt) (the drive limits the
        current to what the motor's peak ratings allow), kp = iq_max /
        crank_speed (the limit at a 100 % speed error), ki = kp · 4 ·
        crank_speed / 2π (an integral time of a quarter of a cycle)."""
        if self.kind == "dc":
            return DcMotor(
                kt=self.kt,
                kb=self.kb,  # type: ignore[arg-type]  # a dc row has them (checked when read)
                ra=self.ra,  # type: ignore[arg-type]
                la=self.la,  # type: ignore[arg-type]
                jm=self.jm,
                bm=self.bm,
                vt=self.vt,  # type: ignore[arg-type]
            )
        if crank_speed is None:
            raise TypeError(
                f"motor {self.name!r} is a pm motor: its speed loop needs crank_speed "
                "(the target cycle rate [rad/s], e.g. '600 rpm')"
            )
        w = float(crank_speed)
        if self.iq_max is None:
            iq_max = min(self.current_peak, self.torque_peak / abs(self.kt))
        else:
            iq_max = self.iq_max
        kp = iq_max / abs(w) if self.kp is None else self.kp
        ki = kp * 4.0 * abs(w) / (2.0 * math.pi) if self.ki is None else self.ki
        return PmServo(kt=self.kt, bm=self.bm, jm=self.jm, speed_ref=w, kp=kp, ki=ki, iq_max=iq_max)

    def limits(self, inertia_ratio_max: float | None = None) -> MotorLimits:
        """The row's ratings as MotorLimits; ``inertia_ratio_max`` applies
        where the row gives none."""
        ratio = self.inertia_ratio_max if self.inertia_ratio_max is not None else inertia_ratio_max
        return MotorLimits(
            torque_cont=self.torque_cont,
            torque_peak=self.torque_peak,
            current_cont=self.current_cont,
            current_peak=self.current_peak,
            speed_max=self.speed_max,
            inertia_ratio_max=ratio,
        )

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)
