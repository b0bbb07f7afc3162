"""The drives (docs/model.md §5). Values in SI units; the paper's DC motor
values (section 5.2) are the defaults where the paper gives them."""

from __future__ import annotations

from dataclasses import asdict, dataclass

from . import _core
from .units import quantities_to_si, warn_implausible

#: The drives' fields: name -> (SI unit, what it is). (The core's vocabulary has
#: no table of drive fields yet; which drives take a field, and its default,
#: come from the classes.) Used for help texts and for values given with units.
FIELD_HELP: dict[str, tuple[str, str]] = {
    "omega": ("rad/s", "crank speed"),
    "kt": ("N m/A", "torque constant"),
    "kb": ("V s/rad", "back-emf constant"),
    "ra": ("ohm", "armature resistance"),
    "la": ("H", "armature inductance"),
    "jm": ("kg m^2", "rotor inertia"),
    "bm": ("N m s/rad", "viscous damping of the motor"),
    "vt": ("V", "armature voltage"),
    "iq": ("A", "constant q-axis current"),
    "speed_ref": ("rad/s", "speed-loop reference"),
    "kp": ("A s/rad", "speed-loop proportional gain"),
    "ki": ("A/rad", "speed-loop integral gain"),
    "iq_max": ("A", "speed-loop current limit"),
}


def _si(drive: ConstantSpeed | DcMotor | PmServo) -> None:
    """A drive's pint.Quantity fields converted to SI, in place."""
    units = {k: v[0] for k, v in FIELD_HELP.items()}
    given = asdict(drive)
    for name, value in quantities_to_si(given, units).items():
        object.__setattr__(drive, name, value)
    warn_implausible(given, units, stacklevel=5)  # ConstantSpeed(600): rpm?


@dataclass(frozen=True)
class ConstantSpeed:
    """Constant crank speed θ(t) = θ0 + ω t (paper section 5.1).

    omega [rad/s]; kt [N m/A] and bm [N m s/rad] turn the inverse-dynamics
    torque into the current the motor must draw, i = (τa/gr + gr bm ω)/kt.
    """

    omega: float = 4.0
    kt: float = 0.678
    bm: float = 0.226

    def __post_init__(self) -> None:
        _si(self)
        _core.validate_drive(self._spec())

    def _spec(self) -> dict:
        return {"kind": "constant_speed", **asdict(self)}


@dataclass(frozen=True)
class DcMotor:
    """Separately excited DC motor (eq. 45): La dia/dt = vt − kb gr θ̇ − ra ia.

    kt [N m/A], kb [V s/rad], ra [Ω], la [H], jm (rotor) [kg m²],
    bm [N m s/rad], vt (armature voltage) [V]. Starts with ia(0) = 0.
    """

    kt: float = 0.678
    kb: float = 0.678
    ra: float = 0.4
    la: float = 0.05
    jm: float = 0.0565
    bm: float = 0.226
    vt: float = 60.0

    def __post_init__(self) -> None:
        _si(self)
        _core.validate_drive(self._spec())

    def _spec(self) -> dict:
        return {"kind": "dc", **asdict(self)}


@dataclass(frozen=True)
class PmServo:
    """PM synchronous servo (eq. 31): τa = gr (kt iq − gr bm θ̇).

    Either a constant current ``iq`` [A], or a PI speed loop
    iq = clamp(kp (speed_ref − θ̇) + ki ∫(speed_ref − θ̇) dt, ±iq_max) with
    speed_ref [rad/s], kp [A s/rad], ki [A/rad], iq_max [A] (None: no limit;
    the integral pauses while the output is saturated). kt [N m/A],
    bm [N m s/rad], jm (rotor) [kg m²]; defaults are the paper's DC values.
    """

    kt: float = 0.678
    bm: float = 0.226
    jm: float = 0.0565
    iq: float | None = None
    speed_ref: float | None = None
    kp: float | None = None
    ki: float | None = None
    iq_max: float | None = None

    def __post_init__(self) -> None:
        _si(self)
        _core.validate_drive(self._spec())

    def _spec(self) -> dict:
        return {"kind": "pm", **asdict(self)}


Drive = ConstantSpeed | DcMotor | PmServo


def drive_spec(drive: object) -> dict:
    """The spec dict the core reads, or TypeError."""
    if not isinstance(drive, (ConstantSpeed, DcMotor, PmServo)):
        raise TypeError(
            f"drive must be ConstantSpeed, DcMotor or PmServo, not {type(drive).__name__}"
        )
    return drive._spec()


def drive_or_default(drive: object) -> Drive:
    """``drive``, or the paper's DC motor for None; TypeError for a non-drive."""
    if drive is None:
        return DcMotor()
    drive_spec(drive)
    return drive  # type: ignore[return-value]
