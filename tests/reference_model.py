"""Independent, slow reference implementation of the intermittent slider-crank.

Pure numpy/scipy; it never imports islider_rs. It is written from
docs/model.md, but deliberately avoids the closed-form derivative
formulas printed there:

* body positions come from the loop closure (A on the crank circle, D on the
  X axis, |AD| = r), evaluated at a complex angle;
* first derivatives d/dθ of positions (velocities per unit θ̇), of x, x_D and of
  the potential V are taken by the complex step, Im f(θ + ih)/h, exact to
  rounding;
* the reduced mass is read off the kinetic energy, M̂ = 2T/θ̇² with θ̇ = 1;
* second derivatives (M̂', x'', φ'', x_D'') are Richardson-extrapolated central
  differences of complex-step first derivatives;
* the DC-motor run is integrated by scipy's ``solve_ivp`` (DOP853, tight
  tolerances) with terminal events at the stage boundaries;
* ``conventional_torque_newton_euler`` is a Newton-Euler free-body balance of
  a plain slider-crank, not an energy method;
* ``impact_full_coordinates`` solves each stage change as a plastic impact of
  the bodies in full planar coordinates (below), not with the reduced map.

**Full-coordinate impact.** Coordinates q (17): crank, rod AB, rod CD and
the slider each (x_G, y_G, angle); the cylinder BC (x_G, y_G, angle, its
length ℓ); the rotor angle ψ.  Mass matrix 𝕄 = diag(m, m, I_G) per body
(docs/model.md §4: I_G = m l²/12, the cylinder ms ℓ²/12 about its centre,
the slider a point mass, ℓ without mass: the model leaves out ms ℓ̇²/24),
rotor jm.  The geometry at θb comes from ``positions`` (the rod bodies'
angle is −φ, their axis u).  Velocity-level constraints Φ_q v = 0, each a
row on q̇: crank pinned at O (2); A on crank = A on AB (2); B on AB = the
cylinder's end G_s − (ℓ/2)u (2, its rate includes −ℓ̇ u/2); the cylinder's
end G_s + (ℓ/2)u = C on CD (2); AB, BC, CD collinear (2 angle rates); D on
CD = slider (2); slider on the X axis, not turning (2); rotor ψ̇ = gr θ̇ (1);
and the stage's own constraint: ẋ_slider = 0 (stages 1, 2) or ℓ̇ = 0
(stage 3).  That leaves one degree of freedom, θ.  The pre-impact velocity
v⁻ solves stage a's rows with the crank rate set to θ̇⁻.  The perfectly
inelastic impact into stage b solves

    [[𝕄, −Φ_qᵀ], [Φ_q, 0]] [v⁺; λ] = [𝕄 v⁻; 0]

(𝕄(v⁺ − v⁻) = Φ_qᵀ λ, v⁺ admissible in stage b).  With the crank rate held
(constant speed, or the continuous law, which keeps θ̇) the row θ̇⁺ = θ̇⁻ is
added and its λ is the drive's angular impulse.  The engaging constraint's
row is normalised to the rate of the coordinate it fixes (x_D for a stop,
ℓ for the free length), so its λ is the impulse conjugate to that
coordinate [N s]: for any velocity field J_c that keeps every other row
satisfied with θ held and moves that coordinate at unit rate, J_cᵀ𝕄(v⁺ −
v⁻) = (Φ_q J_c)ᵀλ = λ_c.  Projecting on J_b (stage b's motion per unit θ̇)
gives J_bᵀ𝕄J_b θ̇⁺ = J_bᵀ𝕄J_a θ̇⁻, the reduced plastic map, here obtained
without it.

Stages are 1 (slider at the right stop), 2 (left stop), 3 (free slide; the
conventional mechanism uses stage 3 for every θ).
"""

from __future__ import annotations

import cmath
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

PAPER = {
    "l1": 0.065,
    "l2": 0.052,
    "l3": 0.053,
    "ls": 0.075,
    "d": 0.16,
    "e": 0.07,
    "m1": 1.311,
    "m2": 0.32,
    "m3": 0.32,
    "m4": 3.0,
    "ms": 0.5,
    "g": 9.81,
    "mu": 0.1,
    "k": 100.0,
    "gr": 1.0,
    "pc": 6.0e5,
    "bore": 0.032,
}

DC_MOTOR = {
    "kt": 0.678,
    "kb": 0.678,
    "ra": 0.4,
    "la": 0.05,
    "jm": 0.0565,
    "bm": 0.226,
    "vt": 60.0,
}

JM = 0.0565
V_EPS = 1e-3  # friction smoothing speed, m/s
CS_H = 1e-30  # complex step
FD_H = 4e-3  # largest central-difference step (radians) of the Richardson table
FD_LEVELS = 3  # h, h/2, h/4 -> O(h^6)
TWO_PI = 2.0 * math.pi

CYLINDERS = ("pneumatic", "spring", "hooke", "pressure")
IMPACTS = ("plastic", "continuous")
MECHANISMS = ("intermittent", "conventional")
SEG_STAGE = {"intermittent": (1, 3, 2, 3), "conventional": (3, 3, 3, 3)}
BODIES = ("crank", "ab", "bc", "cd", "slider")


def _params(p=None) -> dict:
    q = dict(PAPER)
    if p:
        unknown = set(p) - set(PAPER)
        if unknown:
            raise ValueError(f"unknown parameter(s): {sorted(unknown)}")
        q.update({k: float(v) for k, v in p.items()})
    return q


def _check_stage(stage):
    if stage not in (1, 2, 3):
        raise ValueError(f"stage must be 1, 2 or 3, got {stage!r}")


# ---------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------


def critical_angles(p=None) -> np.ndarray:
    """θ1..θ4 from the law of cosines on triangle O-A-D with |AD| = L."""
    q = _params(p)
    l1 = q["l1"]
    L = q["l2"] + q["l3"] + q["ls"]
    cd = l1 + q["d"]
    ce = l1 + q["e"]
    t1 = math.acos((l1 * l1 + cd * cd - L * L) / (2.0 * l1 * cd))
    t2 = math.acos((l1 * l1 + ce * ce - L * L) / (2.0 * l1 * ce))
    return np.array([t1, t2, TWO_PI - t2, TWO_PI - t1])


def stage_of(p, theta) -> np.ndarray:
    """Stage (1, 2, 3) of each angle (mod 2π), docs/model.md §2 table."""
    t1, t2, t3, t4 = critical_angles(p)
    th = np.mod(np.asarray(theta, dtype=float), TWO_PI)
    st = np.full(th.shape, 3, dtype=int)
    st[(th <= t1) | (th >= t4)] = 1
    st[(th >= t2) & (th <= t3)] = 2
    return st


def _geom(q, stage, th, xp):
    """Loop closure.  th may be complex (complex step); xp is cmath or numpy."""
    l1, l2, l3, ls = q["l1"], q["l2"], q["l3"], q["ls"]
    L = l2 + l3 + ls
    ax = l1 * xp.cos(th)
    ay = l1 * xp.sin(th)
    if stage == 1:
        xd = (l1 + q["d"]) + 0.0 * th
    elif stage == 2:
        xd = (l1 + q["e"]) + 0.0 * th
    else:
        # D on the X axis at distance L from A, to the right of A
        xd = ax + xp.sqrt(L * L - ay * ay)
    dx = xd - ax
    dy = -ay
    r = xp.sqrt(dx * dx + dy * dy)  # non-conjugated: analytic in th
    ux = dx / r
    uy = dy / r
    x = r - (l2 + l3)
    sb = l2 + 0.5 * x
    return {
        "A": (ax, ay),
        "D": (xd, 0.0 * th),
        "u": (ux, uy),
        "x": x,
        "xd": xd,
        "crank": (0.5 * ax, 0.5 * ay),
        "ab": (ax + 0.5 * l2 * ux, ay + 0.5 * l2 * uy),
        "bc": (ax + sb * ux, ay + sb * uy),
        "cd": (xd - 0.5 * l3 * ux, -0.5 * l3 * uy),
        "slider": (xd, 0.0 * th),
    }


def _reduce(theta):
    th = np.asarray(theta, dtype=float)
    return np.mod(th, TWO_PI)


def _cs(q, stage, th):
    """Complex-step evaluation at real array th: (values, derivatives) dicts."""
    g = _geom(q, stage, np.asarray(th, dtype=float) + 1j * CS_H, np)
    val, der = {}, {}
    for key, v in g.items():
        if isinstance(v, tuple):
            val[key] = tuple(np.real(c) for c in v)
            der[key] = tuple(np.imag(c) / CS_H for c in v)
        else:
            val[key] = np.real(v)
            der[key] = np.imag(v) / CS_H
    return val, der


def _phi_from_u(ux, uy):
    # u = (cos φ, -sin φ)
    return np.arctan2(-uy, ux)


def _phi_p(val, der):
    # u' = φ' n with n = (-sin φ, -cos φ) = (u_y, -u_x)
    ux, uy = val["u"]
    dux, duy = der["u"]
    return dux * uy - duy * ux


def _richardson(f, th, h=FD_H, levels=FD_LEVELS):
    """Richardson-extrapolated central difference of f at th (array).

    Steps are made exactly representable: hk = (th + h/2^k) - th.
    """
    th = np.asarray(th, dtype=float)
    cols = []
    for k in range(levels):
        hk = (th + h / 2.0**k) - th
        cols.append((f(th + hk) - f(th - hk)) / (2.0 * hk))
    for j in range(1, levels):
        fac = 4.0**j
        cols = [(fac * cols[i + 1] - cols[i]) / (fac - 1.0) for i in range(len(cols) - 1)]
    return cols[0]


def positions(p, stage, theta) -> dict:
    """Body centre positions (arrays shape theta.shape + (2,)), plus phi, x, xd.

    Keys: crank, ab, bc, cd, slider (centres of mass), A, D (joints), phi, x, xd.
    """
    _check_stage(stage)
    q = _params(p)
    th = np.asarray(theta, dtype=float)
    g = _geom(q, stage, th, np)
    out = {k: np.stack(g[k], axis=-1) for k in (*BODIES, "A", "D")}
    out["phi"] = _phi_from_u(*g["u"])
    out["x"] = np.asarray(g["x"])
    out["xd"] = np.asarray(g["xd"])
    return out


def velocity_maps(p, stage, theta, jm=JM) -> dict:
    """Velocities per unit θ̇ (d/dθ) of every body, by the complex step.

    Keys: crank, ab, bc, cd, slider (centre velocities, shape (..., 2)),
    omega_crank (1), omega_rod (φ', the rate of AB, BC, CD), omega_rotor (gr),
    x_p, xd_p, and the masses/inertias used: mass_*, inertia_*.
    """
    _check_stage(stage)
    q = _params(p)
    th = _reduce(theta)
    val, der = _cs(q, stage, th)
    out = {k: np.stack(der[k], axis=-1) for k in BODIES}
    out["omega_crank"] = np.ones_like(th)
    out["omega_rod"] = _phi_p(val, der)
    out["omega_rotor"] = q["gr"] * np.ones_like(th)
    out["x_p"] = der["x"]
    out["xd_p"] = der["xd"]
    x = val["x"]
    out["mass_crank"], out["mass_ab"], out["mass_bc"] = q["m1"], q["m2"], q["ms"]
    out["mass_cd"], out["mass_slider"] = q["m3"], q["m4"]
    out["inertia_crank"] = q["m1"] * q["l1"] ** 2 / 12.0
    out["inertia_ab"] = q["m2"] * q["l2"] ** 2 / 12.0
    out["inertia_bc"] = q["ms"] * x**2 / 12.0
    out["inertia_cd"] = q["m3"] * q["l3"] ** 2 / 12.0
    out["inertia_rotor"] = jm
    return out


def _metric_product(q, va, vb, jm):
    """J_bᵀ 𝕄 J_a from two velocity-map dicts (inertias taken from vb)."""
    s = 0.0
    for b in BODIES:
        s = s + vb["mass_" + b] * np.sum(va[b] * vb[b], axis=-1)
    s = s + vb["inertia_crank"] * va["omega_crank"] * vb["omega_crank"]
    for b in ("ab", "bc", "cd"):
        s = s + vb["inertia_" + b] * va["omega_rod"] * vb["omega_rod"]
    s = s + jm * va["omega_rotor"] * vb["omega_rotor"]
    return s


def reduced_mass(p, stage, theta, jm=JM) -> np.ndarray:
    """M̂(θ) = 2T/θ̇², T = ½ Σ (m |v_G|² + I ω²) with θ̇ = 1."""
    q = _params(p)
    v = velocity_maps(q, stage, theta, jm)
    return _metric_product(q, v, v, jm)


def reduced_mass_prime(p, stage, theta, jm=JM) -> np.ndarray:
    q = _params(p)
    return _richardson(lambda t: reduced_mass(q, stage, t, jm), _reduce(theta))


def _vk(q, stage, x, cylinder):
    if cylinder not in CYLINDERS:
        raise ValueError(f"cylinder must be one of {CYLINDERS}, got {cylinder!r}")
    k, ls = q["k"], q["ls"]
    if cylinder == "pneumatic" or stage == 3:
        return 0.0 * x
    if cylinder == "pressure":  # p·A |x − ls|, A = π bore²/4
        pa = q["pc"] * math.pi * q["bore"] ** 2 / 4.0
        return pa * (ls - x) if stage == 1 else pa * (x - ls)
    if cylinder == "spring":  # the paper's law, eq. (39)
        return 0.5 * k * (ls * ls - x * x) if stage == 1 else 0.5 * k * (x * x - ls * ls)
    return 0.5 * k * (x - ls) ** 2  # hooke


def _potential_from_geom(q, stage, g, cylinder):
    heights = (
        q["m1"] * g["crank"][1]
        + q["m2"] * g["ab"][1]
        + q["ms"] * g["bc"][1]
        + q["m3"] * g["cd"][1]
        + q["m4"] * g["slider"][1]
    )
    return q["g"] * heights + _vk(q, stage, g["x"], cylinder)


def potential(p, stage, theta, cylinder="pneumatic") -> np.ndarray:
    """V(θ) = g Σ m y_G + Vk, heights from the body positions."""
    _check_stage(stage)
    q = _params(p)
    g = _geom(q, stage, np.asarray(theta, dtype=float), np)
    return np.asarray(_potential_from_geom(q, stage, g, cylinder))


def potential_prime(p, stage, theta, cylinder="pneumatic") -> np.ndarray:
    """V'(θ) by the complex step."""
    _check_stage(stage)
    q = _params(p)
    th = _reduce(theta) + 1j * CS_H
    g = _geom(q, stage, th, np)
    return np.imag(_potential_from_geom(q, stage, g, cylinder)) / CS_H


def kinematics(p, stage, theta) -> dict:
    """x, φ, x_D and their first/second θ-derivatives, numerically.

    Keys as islider_rs.kinematics: x x_p x_pp phi phi_p phi_pp xd xd_p xd_pp.
    stage=None picks the stage of each angle (intermittent mechanism).
    """
    th = np.asarray(theta, dtype=float)
    if stage is None:
        st = stage_of(p, th)
        out = None
        for s in (1, 2, 3):
            m = st == s
            ks = kinematics(p, s, th)
            if out is None:
                out = {k: np.zeros(th.shape) for k in ks}
                out["stage"] = st
            for k, v in ks.items():
                out[k] = np.where(m, v, out[k])
        return out
    _check_stage(stage)
    q = _params(p)
    thr = _reduce(th)

    def first(t):
        val, der = _cs(q, stage, t)
        return val, der, _phi_p(val, der)

    val, der, php = first(thr)
    return {
        "x": val["x"],
        "x_p": der["x"],
        "x_pp": _richardson(lambda t: first(t)[1]["x"], thr),
        "phi": _phi_from_u(*val["u"]),
        "phi_p": php,
        "phi_pp": _richardson(lambda t: first(t)[2], thr),
        "xd": val["xd"],
        "xd_p": der["xd"],
        "xd_pp": _richardson(lambda t: first(t)[1]["xd"], thr),
    }


def plastic_ratio(p, stage_a, stage_b, theta_b, jm=JM):
    """θ̇⁺/θ̇⁻ = [J_bᵀ𝕄J_a]/[J_bᵀ𝕄J_b] at θ_b (docs/model.md §6)."""
    q = _params(p)
    va = velocity_maps(q, stage_a, theta_b, jm)
    vb = velocity_maps(q, stage_b, theta_b, jm)
    return _metric_product(q, va, vb, jm) / _metric_product(q, vb, vb, jm)


def carnot_loss(p, stage_a, stage_b, theta_b, omega_before, omega_after, jm=JM):
    """½ Σ m |v⁻ − v⁺|² + I (ω⁻ − ω⁺)²: the energy a perfectly inelastic impact loses."""
    q = _params(p)
    va = velocity_maps(q, stage_a, theta_b, jm)
    vb = velocity_maps(q, stage_b, theta_b, jm)
    diff = {}
    for b in BODIES:
        diff[b] = va[b] * omega_before - vb[b] * omega_after
    for k in ("omega_crank", "omega_rod", "omega_rotor"):
        diff[k] = va[k] * omega_before - vb[k] * omega_after
    return 0.5 * _metric_product(q, diff, {**vb, **diff}, jm)


# ---------------------------------------------------------------------------
# full-coordinate plastic impact (module docstring)
# ---------------------------------------------------------------------------

# coordinate indices: (x, y, angle) of crank, ab, bc (+ length), cd, slider; rotor
_IX = {"crank": 0, "ab": 3, "bc": 6, "cd": 10, "slider": 13}
_I_LEN = 9
_I_ROTOR = 16
_NQ = 17
CONSTRAINT_OF_STAGE = {1: "right_stop", 2: "left_stop", 3: "cylinder_free_length"}


def _full_system(q, stage, theta, jm, telescopic=False):
    """(𝕄, Φ_q, index of the stage's own row) at θ in full coordinates.

    ``telescopic=True`` keeps rods AB and CD on one axis by a prismatic joint
    between them (their angles equal; the point of CD at the cylinder's centre
    G_s moves with AB's across the axis ν) instead of tying the cylinder's
    angle to both: the cylinder is then held by its pins B and C alone, and
    the two rows' multipliers are the telescopic joint's bending moment about
    G_s and its force across the axis (the model of the loads, docs/model.md
    §10). The motion is the same either way."""
    pos = positions(q, stage, theta)
    phi, x = float(pos["phi"]), float(pos["x"])
    u = np.array([math.cos(phi), -math.sin(phi)])  # axis of AB, BC, CD (angle −φ)
    A = pos["A"]
    B = A + q["l2"] * u
    C = A + (q["l2"] + x) * u
    D = pos["D"]
    G = {b: pos[b] for b in BODIES}
    rows = []

    def point(body, P, sign=1.0, len_coef=0.0):
        """Two rows: velocity of point P of body (times sign), + len_coef·ℓ̇·u."""
        i = _IX[body]
        r = P - G[body]
        rx = np.zeros(_NQ)
        ry = np.zeros(_NQ)
        rx[i], rx[i + 2] = 1.0, -r[1]
        ry[i + 1], ry[i + 2] = 1.0, r[0]
        rx[_I_LEN] += len_coef * u[0]
        ry[_I_LEN] += len_coef * u[1]
        return sign * rx, sign * ry

    def pin(p1, p2):
        for a, b in zip(p1, p2, strict=True):
            rows.append(a + b)

    def unit(*pairs):
        r = np.zeros(_NQ)
        for i, c in pairs:
            r[i] += c
        rows.append(r)

    rows.extend(point("crank", np.zeros(2)))  # crank pinned at O
    pin(point("crank", A), point("ab", A, -1.0))  # pin A
    pin(point("ab", B), point("bc", B, -1.0, -0.5))  # pin B: −(G_s − ℓu/2)˙
    pin(point("bc", C, 1.0, +0.5), point("cd", C, -1.0))  # pin C: (G_s + ℓu/2)˙
    if telescopic:
        unit((_IX["cd"] + 2, 1.0), (_IX["ab"] + 2, -1.0))  # AB, CD parallel
        nu = np.array([-u[1], u[0]])
        gs = G["bc"]
        va, vc = point("ab", gs), point("cd", gs)  # AB's and CD's point at G_s
        rows.append(nu[0] * (vc[0] - va[0]) + nu[1] * (vc[1] - va[1]))
    else:
        unit((_IX["ab"] + 2, 1.0), (_IX["bc"] + 2, -1.0))  # collinear
        unit((_IX["bc"] + 2, 1.0), (_IX["cd"] + 2, -1.0))
    s = _IX["slider"]
    pin(point("cd", D), (-_unit_row(s), -_unit_row(s + 1)))  # pin D
    unit((s + 1, 1.0))  # slider on the X axis
    unit((s + 2, 1.0))  # slider does not turn
    unit((_I_ROTOR, 1.0), (_IX["crank"] + 2, -q["gr"]))  # gear
    own = len(rows)
    if stage in (1, 2):
        unit((s, 1.0))  # slider held: ẋ_D = 0
    else:
        unit((_I_LEN, 1.0))  # rigid cylinder: ℓ̇ = 0
    mass = np.zeros(_NQ)
    for body, m, inertia in (
        ("crank", q["m1"], q["m1"] * q["l1"] ** 2 / 12.0),
        ("ab", q["m2"], q["m2"] * q["l2"] ** 2 / 12.0),
        ("bc", q["ms"], q["ms"] * x * x / 12.0),
        ("cd", q["m3"], q["m3"] * q["l3"] ** 2 / 12.0),
        ("slider", q["m4"], 0.0),
    ):
        i = _IX[body]
        mass[i : i + 3] = (m, m, inertia)
    mass[_I_ROTOR] = jm
    return np.diag(mass), np.array(rows), own


def _unit_row(i):
    r = np.zeros(_NQ)
    r[i] = 1.0
    return r


def full_velocity(p, stage, theta, omega, jm=JM):
    """Full-coordinate velocity (17,) of a stage at θ with crank rate ω."""
    q = _params(p)
    _, phi_q, _ = _full_system(q, stage, float(theta), jm)
    K = np.vstack([phi_q, _unit_row(_IX["crank"] + 2)])
    rhs = np.zeros(_NQ)
    rhs[-1] = omega
    return np.linalg.solve(K, rhs)


def impact_full_coordinates(p, stage_a, stage_b, theta_b, omega_before, jm=JM, hold_crank=False):
    """Plastic impact a → b at θb in full coordinates (module docstring).

    Returns omega_after, constraint (name), constraint_impulse (λ of the
    engaging row, signed: the impulse on the coordinate it fixes), its
    magnitude impulse_abs, drive_impulse (λ of the held crank row, 0 if
    free), slider_speed_before/after, v_before, v_after, kinetic_lost
    (T⁻ − T⁺) and energy_lost, the energy the impact dissipates, T⁻ − T⁺ +
    drive_impulse·θ̇⁺ = ½ (v⁻ − v⁺)ᵀ𝕄(v⁻ − v⁺) (= kinetic_lost with the crank free).
    """
    q = _params(p)
    th = float(theta_b)
    _check_stage(stage_a)
    _check_stage(stage_b)
    v0 = full_velocity(q, stage_a, th, omega_before, jm)
    mm, phi_q, own = _full_system(q, stage_b, th, jm)
    if hold_crank:
        phi_q = np.vstack([phi_q, _unit_row(_IX["crank"] + 2)])
    nc = phi_q.shape[0]
    K = np.zeros((_NQ + nc, _NQ + nc))
    K[:_NQ, :_NQ] = mm
    K[:_NQ, _NQ:] = -phi_q.T
    K[_NQ:, :_NQ] = phi_q
    rhs = np.zeros(_NQ + nc)
    rhs[:_NQ] = mm @ v0
    if hold_crank:
        rhs[-1] = omega_before
    z = np.linalg.solve(K, rhs)
    v1, lam = z[:_NQ], z[_NQ:]
    lam_c = float(lam[own])
    s = _IX["slider"]
    return {
        "omega_after": float(v1[_IX["crank"] + 2]),
        "constraint": CONSTRAINT_OF_STAGE[stage_b],
        "constraint_impulse": lam_c,
        "impulse_abs": abs(lam_c),
        "drive_impulse": float(lam[-1]) if hold_crank else 0.0,
        "slider_speed_before": float(v0[s]),
        "slider_speed_after": float(v1[s]),
        "kinetic_lost": float(0.5 * v0 @ mm @ v0 - 0.5 * v1 @ mm @ v1),
        "energy_lost": float(0.5 * (v0 - v1) @ mm @ (v0 - v1)),
        "v_before": v0,
        "v_after": v1,
    }


def loads_full_coordinates(p, stage, theta, omega, alpha, cylinder="pneumatic", jm=JM):
    """Every joint force at one state, from the multipliers of a full-coordinate solve.

    The bodies of ``_full_system(..., telescopic=True)``; their accelerations
    q̈ = J θ̈ + J' θ̇² (J = ``full_velocity`` per unit θ̇, J' its Richardson
    difference in θ); the equations of motion

        𝕄 q̈ + h = F + Φ_qᵀ λ + τ e_θ,

    h the velocity terms of the cylinder's variable inertia ms ℓ²/12 (its
    angle: (ms ℓ ℓ̇/6) ω; its length: −(ms ℓ/12) ω²), F gravity, the slider's
    friction −μ m4 g tanh(ẋ_D/v_ε) and the cylinder's force law on ℓ (stages
    1, 2), solved for the 16 multipliers λ and the crank torque τ (17
    equations, 17 unknowns).  Each multiplier is a joint force by its row's
    meaning (the signs of the names of docs/model.md §10).  Returns a dict of
    the series channels' names (f_O_x ... f_stop) plus ``torque``.
    """
    q = _params(p)
    th = float(theta)
    _check_stage(stage)
    mm, phi_q, own = _full_system(q, stage, th, jm, telescopic=True)
    vel = full_velocity(q, stage, th, 1.0, jm)
    dvel = _richardson(lambda t: full_velocity(q, stage, float(t), 1.0, jm), np.array(th))
    v = vel * omega
    acc = vel * alpha + dvel * omega * omega
    x = float(positions(q, stage, th)["x"])
    ib = _IX["bc"] + 2
    h = np.zeros(_NQ)
    h[ib] = q["ms"] * x * v[_I_LEN] / 6.0 * v[ib]
    h[_I_LEN] = -q["ms"] * x / 12.0 * v[ib] ** 2
    f = np.zeros(_NQ)
    for body, m in (("crank", "m1"), ("ab", "m2"), ("bc", "ms"), ("cd", "m3"), ("slider", "m4")):
        f[_IX[body] + 1] = -q[m] * q["g"]
    s = _IX["slider"]
    f[s] = -q["mu"] * q["m4"] * q["g"] * math.tanh(v[s] / V_EPS)
    if stage in (1, 2):
        if cylinder == "spring":
            f[_I_LEN] = q["k"] * x if stage == 1 else -q["k"] * x
        elif cylinder == "hooke":
            f[_I_LEN] = -q["k"] * (x - q["ls"])
        elif cylinder == "pressure":
            pa = q["pc"] * math.pi * q["bore"] ** 2 / 4.0
            f[_I_LEN] = pa if stage == 1 else -pa
    k = np.column_stack([phi_q.T, _unit_row(_IX["crank"] + 2)])
    z = np.linalg.solve(k, mm @ acc + h - f)
    lam, tau = z[:-1], float(z[-1])
    # rows in _full_system's order: O, A, B, C, prism angle, prism across, D, ...
    lo, la, lb, lc = lam[0:2], lam[2:4], lam[4:6], lam[6:8]
    lm, lt, ld, ln = lam[8], lam[9], lam[10:12], lam[12]
    del lb, lc
    lown = float(lam[own])
    if stage == 3:
        f_cyl, f_stop = lown, 0.0
    else:
        f_cyl, f_stop = f[_I_LEN], (-lown if stage == 1 else lown)
    return {
        "f_O_x": lo[0],
        "f_O_y": lo[1],
        "f_A_x": -la[0],
        "f_A_y": -la[1],
        "f_D_x": -ld[0],
        "f_D_y": -ld[1],
        "f_cyl": f_cyl,
        "f_cyl_side": lt,
        "m_cyl": lm,
        "f_guide": ln,
        "f_friction": f[s],
        "f_stop": f_stop,
        "torque": tau,
    }


def load_inertia_range(p, mechanism="intermittent", n=2001):
    """(min, max) over θ of the mechanism's reduced mass at the motor shaft,
    M̂(θ; jm = 0)/gr², each stage segment with its one-sided ends.

    A dense grid per segment, then the interior grid extreme refined with a
    bounded scalar minimisation between its two neighbours.
    """
    q = _params(p)
    if mechanism == "conventional":
        segs = [(3, 0.0, TWO_PI)]
    else:
        t1, t2, t3, t4 = critical_angles(q)
        segs = [(1, t4 - TWO_PI, t1), (3, t1, t2), (2, t2, t3), (3, t3, t4)]
    gr2 = q["gr"] ** 2

    def f(stage, t):
        return reduced_mass(q, stage, t, jm=0.0) / gr2

    lo, hi = math.inf, -math.inf
    for stage, a, b in segs:
        th = np.linspace(a, b, n)
        th[0], th[-1] = a, b
        vals = f(stage, th)
        lo, hi = min(lo, vals.min()), max(hi, vals.max())
        for sign, i in ((1.0, int(np.argmin(vals))), (-1.0, int(np.argmax(vals)))):
            if 0 < i < n - 1:
                res = minimize_scalar(
                    lambda t, _s=stage, _g=sign: _g * float(f(_s, t)),
                    bounds=(th[i - 1], th[i + 1]),
                    method="bounded",
                    options={"xatol": 1e-12},
                )
                v = float(f(stage, res.x))
                lo, hi = min(lo, v), max(hi, v)
    return float(lo), float(hi)


def inverse_dynamics_torque(p, stage, omega, theta, cylinder="pneumatic", jm=JM):
    """Crank torque at constant speed: ½M̂'ω² + V' − Q_friction (docs/model.md §5, §7)."""
    q = _params(p)
    th = _reduce(theta)
    mp = reduced_mass_prime(q, stage, th, jm)
    vp = potential_prime(q, stage, th, cylinder)
    xdp = velocity_maps(q, stage, th, jm)["xd_p"]
    fr = q["mu"] * q["m4"] * q["g"] * np.tanh(xdp * omega / V_EPS) * xdp
    return 0.5 * mp * omega**2 + vp + fr


# ---------------------------------------------------------------------------
# Newton-Euler inverse dynamics of the conventional slider-crank
# ---------------------------------------------------------------------------


def conventional_torque_newton_euler(p, omega, theta, jm=0.0) -> np.ndarray:
    """Torque on the crank of a plain slider-crank at constant crank speed ω.

    Crank OA (l1, m1, uniform rod); one rigid connecting rod of length
    L = l2 + ls + l3 made of three collinear uniform rods AB (m2), BC (ms),
    CD (m3); slider m4 on the X axis; gravity −Y; friction on the slider
    −μ m4 g tanh(ẋ_D/v_ε) along X (docs/model.md §4, normal force = weight).
    Relative-velocity/acceleration analysis, then the 8×8 linear system of the
    free-body diagrams for (O_x, O_y, A_x, A_y, D_x, D_y, N, τ), with A the
    force of the crank on the rod and D the force of the rod on the slider.
    The rotor (jm) only matters through its angular acceleration, zero here.
    """
    q = _params(p)
    th = np.atleast_1d(np.asarray(theta, dtype=float))
    w = float(omega)
    l1, l2, l3, ls = q["l1"], q["l2"], q["l3"], q["ls"]
    m1, m2, ms, m3, m4, grav = q["m1"], q["m2"], q["ms"], q["m3"], q["m4"], q["g"]
    L = l2 + ls + l3
    alpha_c = 0.0  # constant crank speed

    # crank kinematics
    A = np.stack([l1 * np.cos(th), l1 * np.sin(th)], -1)
    vA = w * np.stack([-A[:, 1], A[:, 0]], -1)
    aA = -(w**2) * A + alpha_c * np.stack([-A[:, 1], A[:, 0]], -1)
    G1 = 0.5 * A
    aG1 = 0.5 * aA

    # rod: D on the X axis, |AD| = L
    xD = A[:, 0] + np.sqrt(L * L - A[:, 1] ** 2)
    D = np.stack([xD, np.zeros_like(xD)], -1)
    e = (D - A) / L
    # v_D = v_A + Ω k×(L e), v_Dy = 0
    Om = -vA[:, 1] / (L * e[:, 0])
    vDx = vA[:, 0] - Om * L * e[:, 1]
    # a_D = a_A + α k×(L e) − Ω² L e, a_Dy = 0
    al = (Om**2 * L * e[:, 1] - aA[:, 1]) / (L * e[:, 0])
    aDx = aA[:, 0] - al * L * e[:, 1] - Om**2 * L * e[:, 0]

    # sub-rods of the connecting rod: (mass, length, centre distance from A)
    subs = [(m2, l2, 0.5 * l2), (ms, ls, l2 + 0.5 * ls), (m3, l3, l2 + ls + 0.5 * l3)]
    F_inert = np.zeros_like(A)  # Σ m a
    M_inert = np.zeros(len(th))  # Σ I α + r×(m a), about A
    M_grav = np.zeros(len(th))  # Σ r×(m g), about A
    m_rod = 0.0
    for m, ln, s in subs:
        r = s * e
        a = aA + al[:, None] * np.stack([-r[:, 1], r[:, 0]], -1) - (Om**2)[:, None] * r
        F_inert += m * a
        M_inert += m * ln * ln / 12.0 * al + m * (r[:, 0] * a[:, 1] - r[:, 1] * a[:, 0])
        M_grav += -m * grav * r[:, 0]
        m_rod += m

    friction = -q["mu"] * m4 * grav * np.tanh(vDx / V_EPS)
    DA = D - A
    n = len(th)
    K = np.zeros((n, 8, 8))
    b = np.zeros((n, 8))
    iOx, iOy, iAx, iAy, iDx, iDy, iN, iT = range(8)
    # crank: forces O and −A_f, gravity; moments about O
    K[:, 0, iOx], K[:, 0, iAx] = 1.0, -1.0
    b[:, 0] = m1 * aG1[:, 0]
    K[:, 1, iOy], K[:, 1, iAy] = 1.0, -1.0
    b[:, 1] = m1 * aG1[:, 1] + m1 * grav
    # τ + A×(−A_f) + G1×(m1 g) = I_G1 α_c + G1×(m1 a_G1) + Jm gr² α_c
    K[:, 2, iT] = 1.0
    K[:, 2, iAx] = A[:, 1]
    K[:, 2, iAy] = -A[:, 0]
    b[:, 2] = (
        m1 * l1 * l1 / 12.0 * alpha_c
        + m1 * (G1[:, 0] * aG1[:, 1] - G1[:, 1] * aG1[:, 0])
        + m1 * grav * G1[:, 0]
        + jm * q["gr"] ** 2 * alpha_c
    )
    # rod: A_f − D_f + m g = Σ m a
    K[:, 3, iAx], K[:, 3, iDx] = 1.0, -1.0
    b[:, 3] = F_inert[:, 0]
    K[:, 4, iAy], K[:, 4, iDy] = 1.0, -1.0
    b[:, 4] = F_inert[:, 1] + m_rod * grav
    # moments about A: (D−A)×(−D_f) + Σ r×(m g) = Σ I α + r×(m a)
    K[:, 5, iDx] = DA[:, 1]
    K[:, 5, iDy] = -DA[:, 0]
    b[:, 5] = M_inert - M_grav
    # slider: D_f + N ŷ + friction x̂ − m4 g ŷ = m4 a_D (a_Dy = 0)
    K[:, 6, iDx] = 1.0
    b[:, 6] = m4 * aDx - friction
    K[:, 7, iDy], K[:, 7, iN] = 1.0, 1.0
    b[:, 7] = m4 * grav
    z = np.linalg.solve(K, b[..., None])[..., 0]
    tau = z[:, iT]
    return tau.reshape(np.shape(theta)) if np.ndim(theta) else tau[0]


# ---------------------------------------------------------------------------
# DC-motor run
# ---------------------------------------------------------------------------


class _ScalarModel:
    """Fast scalar (cmath) evaluation of M̂, M̂', V', x_D' for the integrator."""

    def __init__(self, q, cylinder, jm):
        self.q = q
        self.cyl = cylinder
        self.jm = jm

    def _mv(self, stage, th, want_v):
        q = self.q
        g = _geom(q, stage, complex(th, CS_H), cmath)
        h = CS_H
        m = q["m1"] * ((g["crank"][0].imag / h) ** 2 + (g["crank"][1].imag / h) ** 2)
        m += q["m1"] * q["l1"] ** 2 / 12.0 + self.jm * q["gr"] ** 2
        ux, uy = g["u"][0].real, g["u"][1].real
        php = (g["u"][0].imag * uy - g["u"][1].imag * ux) / h
        x = g["x"].real
        inert = q["m2"] * q["l2"] ** 2 / 12.0 + q["ms"] * x * x / 12.0
        inert += q["m3"] * q["l3"] ** 2 / 12.0
        m += inert * php * php
        for key, mass in (("ab", q["m2"]), ("bc", q["ms"]), ("cd", q["m3"])):
            m += mass * ((g[key][0].imag / h) ** 2 + (g[key][1].imag / h) ** 2)
        xdp = g["xd"].imag / h
        m += q["m4"] * xdp * xdp
        if not want_v:
            return m
        vp = _potential_from_geom(q, stage, g, self.cyl).imag / h
        return m, vp, xdp

    def point(self, stage, th):
        """(M̂, M̂', V', x_D') at real th."""
        th = math.fmod(th, TWO_PI)
        m, vp, xdp = self._mv(stage, th, True)
        cols = []
        for k in range(FD_LEVELS):
            hk = (th + FD_H / 2.0**k) - th
            cols.append(
                (self._mv(stage, th + hk, False) - self._mv(stage, th - hk, False)) / (2.0 * hk)
            )
        for j in range(1, FD_LEVELS):
            fac = 4.0**j
            cols = [(fac * cols[i + 1] - cols[i]) / (fac - 1.0) for i in range(len(cols) - 1)]
        return m, cols[0], vp, xdp


def _derived(q, stage, theta, omega, ia, cylinder, mot, jm):
    """Vectorised derived quantities at states of one stage."""
    th = _reduce(theta)
    omega = np.asarray(omega, dtype=float)
    ia = np.asarray(ia, dtype=float)
    M = reduced_mass(q, stage, th, jm)
    Mp = reduced_mass_prime(q, stage, th, jm)
    Vp = potential_prime(q, stage, th, cylinder)
    V = potential(q, stage, th, cylinder)
    kin = kinematics(q, stage, th)
    gr = q["gr"]
    tau = gr * (mot["kt"] * ia - gr * mot["bm"] * omega)
    ff = q["mu"] * q["m4"] * q["g"] * np.tanh(kin["xd_p"] * omega / V_EPS) * kin["xd_p"]
    alpha = (tau - ff - 0.5 * Mp * omega**2 - Vp) / M
    accel = kin["xd_pp"] * omega**2 + kin["xd_p"] * alpha
    return {
        "alpha": alpha,
        "torque": tau,
        "current": ia,
        "omega": omega,
        "x": kin["x"],
        "xd_ddot": accel,
        "kinetic": 0.5 * M * omega**2,
        "potential": V,
        "mhat": M,
    }


def _segment_bounds(q, seg, rev):
    t1, t2, t3, t4 = critical_angles(q)
    b = (t4 - TWO_PI, t1, t2, t3, t4)
    off = TWO_PI * rev
    return b[seg] + off, b[seg + 1] + off


def _initial_segment(q, theta0):
    t1, t2, t3, t4 = critical_angles(q)
    base = t4 - TWO_PI
    rev = math.floor((theta0 - base) / TWO_PI)
    rel = theta0 - TWO_PI * rev
    if rel <= t1:
        return 0, rev
    if rel < t2:
        return 1, rev
    if rel <= t3:
        return 2, rev
    return 3, rev


_METRIC_KEYS = (
    "dwell_right",
    "dwell_left",
    "period",
    "omega_mean",
    "omega_fluctuation",
    "torque_peak",
    "torque_rms",
    "current_peak",
    "current_rms",
    "accel_peak",
    "x_min",
    "x_max",
    "impact_loss",
    "speed_peak",
    "regen_energy",
    "hit_speed_right",
    "hit_speed_left",
    "hit_impulse_right",
    "hit_impulse_left",
    "hit_loss_right",
    "hit_loss_left",
    "leave_loss_right",
    "leave_loss_left",
)
# run-level metrics (no _avg); the core's "settled" is a judgment, not computed here
_RUN_KEYS = (
    "revolutions",
    "t_speed_2pct",
    "torque_peak_run",
    "t_torque_peak_run",
    "current_peak_run",
    "t_current_peak_run",
    "j_load_min",
    "j_load_max",
    "inertia_ratio",
)
SETTLE_BAND = 0.02  # t_speed_2pct: omega_mean within ±2 % of the last revolution's


def simulate_dc(
    p=None,
    t_end=1.0,
    cylinder="spring",
    impact="plastic",
    theta0=0.0,
    omega0=0.0,
    motor=None,
    grid_dt=1e-4,
    rtol=1e-12,
    atol=1e-12,
    mechanism="intermittent",
    method="DOP853",
    max_crossings=100000,
):
    """DC-motor run (docs/model.md §5, the paper's section 5.2), stage changes located as events.

    State: θ, θ̇, ia and the quadratures W_motor, W_damping, W_friction,
    ∫τ² dt, ∫ia² dt, ∫max(0, −τθ̇) dt (regenerated energy).  Samples at
    t_k = k·grid_dt (dense output of each piece).  Each crossing also carries
    the full-coordinate impact (``impact_full_coordinates``; with the
    continuous law the crank rate is held, as that law keeps θ̇): constraint,
    slider speeds and constraint_impulse.
    """
    if cylinder not in CYLINDERS:
        raise ValueError(f"cylinder must be one of {CYLINDERS}, got {cylinder!r}")
    if impact not in IMPACTS:
        raise ValueError(f"impact must be one of {IMPACTS}, got {impact!r}")
    if mechanism not in MECHANISMS:
        raise ValueError(f"mechanism must be one of {MECHANISMS}, got {mechanism!r}")
    q = _params(p)
    mot = dict(DC_MOTOR)
    if motor:
        unknown = set(motor) - set(DC_MOTOR)
        if unknown:
            raise ValueError(f"unknown motor parameter(s): {sorted(unknown)}")
        mot.update({k: float(v) for k, v in motor.items()})
    jm = mot["jm"]
    gr, kt, kb, ra, la, bm, vt = (
        q["gr"],
        mot["kt"],
        mot["kb"],
        mot["ra"],
        mot["la"],
        mot["bm"],
        mot["vt"],
    )
    fmu = q["mu"] * q["m4"] * q["g"]
    seg_stage = SEG_STAGE[mechanism]
    model = _ScalarModel(q, cylinder, jm)

    def rhs(t, y, stage):
        th, w, ia = y[0], y[1], y[2]
        M, Mp, Vp, xdp = model.point(stage, th)
        tau = gr * (kt * ia - gr * bm * w)
        ff = fmu * math.tanh(xdp * w / V_EPS) * xdp
        alpha = (tau - ff - 0.5 * Mp * w * w - Vp) / M
        return [
            w,
            alpha,
            (vt - kb * gr * w - ra * ia) / la,
            gr * kt * ia * w,
            gr * gr * bm * w * w,
            ff * w,
            tau * tau,
            ia * ia,
            max(0.0, -tau * w),
        ]

    n_grid = int(math.floor(t_end / grid_dt + 1e-9))
    tk = np.arange(n_grid + 1) * grid_dt
    seg, rev = _initial_segment(q, float(theta0))
    y = np.array([theta0, omega0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], dtype=float)
    t_cur = 0.0
    pieces = []  # (t0, t1, stage, t_samples, y_samples, cumulative loss)
    crossings = []
    cum_loss = 0.0
    nfev = 0
    first = True
    while True:
        lo, hi = _segment_bounds(q, seg, rev)
        stage = seg_stage[seg]

        def ev_hi(t, yy, _s=stage, _b=hi):
            return yy[0] - _b

        def ev_lo(t, yy, _s=stage, _b=lo):
            return yy[0] - _b

        ev_hi.terminal, ev_hi.direction = True, 1.0
        ev_lo.terminal, ev_lo.direction = True, -1.0
        sel = (tk >= t_cur) if first else (tk > t_cur)
        t_eval = tk[sel & (tk <= t_end)]
        sol = solve_ivp(
            rhs,
            (t_cur, t_end),
            y,
            method=method,
            t_eval=t_eval,
            events=(ev_hi, ev_lo),
            rtol=rtol,
            atol=atol,
            args=(stage,),
        )
        nfev += sol.nfev
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        first = False
        if sol.status == 0:
            pieces.append((t_cur, t_end, stage, sol.t, sol.y, cum_loss))
            y_final = sol.y[:, -1] if sol.t.size else y
            break
        if sol.t_events[0].size:
            te, ye, direction, bound = sol.t_events[0][0], sol.y_events[0][0], 1, hi
            seg_new, rev_new = (seg + 1, rev) if seg < 3 else (0, rev + 1)
        else:
            te, ye, direction, bound = sol.t_events[1][0], sol.y_events[1][0], -1, lo
            seg_new, rev_new = (seg - 1, rev) if seg > 0 else (3, rev - 1)
        pieces.append((t_cur, te, stage, sol.t, sol.y, cum_loss))
        sa, sb = stage, seg_stage[seg_new]
        wb = float(ye[1])
        if sa == sb or impact == "continuous":
            wa = wb
        else:
            wa = float(plastic_ratio(q, sa, sb, bound, jm)) * wb
        Ma = float(reduced_mass(q, sa, bound, jm))
        Mb = float(reduced_mass(q, sb, bound, jm))
        lost = 0.5 * Ma * wb * wb - 0.5 * Mb * wa * wa
        cum_loss += lost
        full = None
        if sa != sb:
            full = impact_full_coordinates(
                q, sa, sb, bound, wb, jm, hold_crank=(impact == "continuous")
            )
        crossings.append(
            {
                "t": float(te),
                "theta": float(bound),
                "theta_mod": float(np.mod(bound, TWO_PI)),
                "from_stage": sa,
                "to_stage": sb,
                "from_seg": seg,
                "to_seg": seg_new,
                "direction": direction,
                "omega_before": wb,
                "omega_after": wa,
                "energy_lost": lost,
                "current": float(ye[2]),
                "state": ye.copy(),
                "constraint": full["constraint"] if full else "",
                "slider_speed_before": full["slider_speed_before"] if full else 0.0,
                "slider_speed_after": full["slider_speed_after"] if full else 0.0,
                "constraint_impulse": full["impulse_abs"] if full else 0.0,
                "omega_after_full": full["omega_after"] if full else wa,
            }
        )
        if len(crossings) > max_crossings:
            raise RuntimeError("too many stage crossings")
        y = ye.copy()
        y[0] = bound
        y[1] = wa
        t_cur = float(te)
        seg, rev = seg_new, rev_new

    # --- samples -----------------------------------------------------------
    cols = {
        k: []
        for k in (
            "t",
            "theta",
            "omega",
            "current",
            "stage",
            "alpha",
            "torque",
            "x",
            "xd_ddot",
            "kinetic",
            "potential",
            "w_motor",
            "w_damping",
            "w_friction",
            "impact_loss",
        )
    }
    for _t0, _t1, stage, ts, ys, cl in pieces:
        if ts.size == 0:
            continue
        dv = _derived(q, stage, ys[0], ys[1], ys[2], cylinder, mot, jm)
        cols["t"].append(ts)
        cols["theta"].append(ys[0])
        cols["omega"].append(ys[1])
        cols["current"].append(ys[2])
        cols["stage"].append(np.full(ts.shape, stage))
        for k in ("alpha", "torque", "x", "xd_ddot", "kinetic", "potential"):
            cols[k].append(dv[k])
        cols["w_motor"].append(ys[3])
        cols["w_damping"].append(ys[4])
        cols["w_friction"].append(ys[5])
        cols["impact_loss"].append(np.full(ts.shape, cl))
    out = {k: np.concatenate(v) if v else np.zeros(0) for k, v in cols.items()}

    # one-sided values at each crossing
    cl = 0.0
    for c in crossings:
        ye = c["state"]
        for side, st, w in (
            ("before", c["from_stage"], c["omega_before"]),
            ("after", c["to_stage"], c["omega_after"]),
        ):
            dv = _derived(q, st, c["theta"], w, ye[2], cylinder, mot, jm)
            c["side_" + side] = {k: float(v) for k, v in dv.items()}
        c["cum_loss_before"] = cl
        cl += c["energy_lost"]
        c["cum_loss_after"] = cl

    # energy ledger closure (samples and both sides of every crossing)
    E = out["kinetic"] + out["potential"]
    e0 = E[0] if E.size else 0.0
    ledger = out["w_motor"] - out["w_damping"] - out["w_friction"] - out["impact_loss"]
    resid = [np.abs(E - e0 - ledger)] if E.size else []
    for c in crossings:
        ye = c["state"]
        wl = ye[3] - ye[4] - ye[5]
        for side, key in (("before", "cum_loss_before"), ("after", "cum_loss_after")):
            s = c["side_" + side]
            resid.append(np.array([abs(s["kinetic"] + s["potential"] - e0 - (wl - c[key]))]))
    closure = float(np.max(np.concatenate(resid))) if resid else 0.0

    metrics, per_rev = _metrics(out, crossings, pieces)
    metrics.update(_run_metrics(q, out, crossings, per_rev, jm, mechanism))
    events = [
        {
            k: c[k]
            for k in (
                "t",
                "theta",
                "theta_mod",
                "from_stage",
                "to_stage",
                "direction",
                "omega_before",
                "omega_after",
                "energy_lost",
                "constraint",
                "slider_speed_before",
                "slider_speed_after",
                "constraint_impulse",
                "omega_after_full",
            )
        }
        for c in crossings
        if c["from_stage"] != c["to_stage"]
    ]
    out.update(
        {
            "events": events,
            "crossings": crossings,
            "metrics": metrics,
            "per_revolution": per_rev,
            "closure": closure,
            "energy_closure": closure,
            "final_state": np.asarray(y_final),
            "nfev": nfev,
        }
    )
    return out


def _metrics(out, crossings, pieces):
    starts = [
        i
        for i, c in enumerate(crossings)
        if c["direction"] == 1 and c["from_seg"] == 3 and c["to_seg"] == 0
    ]
    revs = []
    for i0, i1 in zip(starts[:-1], starts[1:], strict=True):
        c0, c1 = crossings[i0], crossings[i1]
        ts, te = c0["t"], c1["t"]
        period = te - ts
        dwell = {1: 0.0, 2: 0.0, 3: 0.0}
        for t0, t1, st, *_ in pieces:
            dwell[st] += max(0.0, min(t1, te) - max(t0, ts))
        m = (out["t"] > ts) & (out["t"] < te)
        vals = {k: list(out[k][m]) for k in ("omega", "torque", "current", "xd_ddot", "x")}
        sides = [c0["side_after"], c1["side_before"]]
        for c in crossings[i0 + 1 : i1]:
            sides += [c["side_before"], c["side_after"]]
        for s in sides:
            for k in vals:
                vals[k].append(s[k])
        vals = {k: np.asarray(v) for k, v in vals.items()}
        omega_mean = TWO_PI / period
        y0, y1 = c0["state"], c1["state"]
        own = [c for c in crossings[i0:i1] if c["from_stage"] != c["to_stage"]]
        stops = {}
        for name, st in (("right", 1), ("left", 2)):
            hits = [c for c in own if c["to_stage"] == st]
            stops["hit_speed_" + name] = (
                max(abs(c["slider_speed_before"]) for c in hits) if hits else math.nan
            )
            stops["hit_impulse_" + name] = (
                max(c["constraint_impulse"] for c in hits) if hits else math.nan
            )
            stops["hit_loss_" + name] = sum(c["energy_lost"] for c in hits)
            stops["leave_loss_" + name] = sum(
                c["energy_lost"] for c in own if c["from_stage"] == st and c["to_stage"] == 3
            )
        revs.append(
            {
                "t_start": ts,
                "dwell_right": dwell[1],
                "dwell_left": dwell[2],
                "period": period,
                "omega_mean": omega_mean,
                "omega_fluctuation": (vals["omega"].max() - vals["omega"].min()) / omega_mean,
                "torque_peak": np.abs(vals["torque"]).max(),
                "torque_rms": math.sqrt((y1[6] - y0[6]) / period),
                "current_peak": np.abs(vals["current"]).max(),
                "current_rms": math.sqrt((y1[7] - y0[7]) / period),
                "accel_peak": np.abs(vals["xd_ddot"]).max(),
                "x_min": vals["x"].min(),
                "x_max": vals["x"].max(),
                "impact_loss": sum(c["energy_lost"] for c in crossings[i0:i1]),
                "speed_peak": np.abs(vals["omega"]).max(),
                "regen_energy": y1[8] - y0[8],
                **stops,
            }
        )
    metrics = {"revolutions": float(len(revs))}
    for k in _METRIC_KEYS:
        if revs:
            metrics[k] = float(revs[-1][k])
            metrics[k + "_avg"] = float(np.mean([r[k] for r in revs]))
        else:
            metrics[k] = math.nan
            metrics[k + "_avg"] = math.nan
    return metrics, revs


def _run_metrics(q, out, crossings, revs, jm, mechanism):
    """Run-level metrics: t_speed_2pct, run peaks with their first times, j_load."""
    m = {}
    om = [r["omega_mean"] for r in revs]
    if om:
        k = len(om) - 1
        while k > 0 and abs(om[k - 1] - om[-1]) <= SETTLE_BAND * abs(om[-1]):
            k -= 1
        m["t_speed_2pct"] = revs[k]["t_start"] + 0.5 * revs[k]["period"]
    else:
        m["t_speed_2pct"] = math.nan
    for name in ("torque", "current"):
        ts = list(out["t"])
        vs = list(np.abs(out[name]))
        for c in crossings:
            for side in ("before", "after"):
                ts.append(c["t"])
                vs.append(abs(c["side_" + side][name]))
        ts, vs = np.asarray(ts), np.asarray(vs)
        peak = vs.max()
        m[name + "_peak_run"] = float(peak)
        m["t_" + name + "_peak_run"] = float(ts[vs == peak].min())
    lo, hi = load_inertia_range(q, mechanism)
    m["j_load_min"], m["j_load_max"] = lo, hi
    m["inertia_ratio"] = hi / jm if jm > 0 else math.inf
    return m
