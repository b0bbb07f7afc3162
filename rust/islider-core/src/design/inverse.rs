//! Inverse design: the stops (d, e) that give wanted dwell angles, the
//! closed-form inverse of eqs. (1) and (5) (docs/model.md §2).

use crate::error::{check_finite, num, val, Error, Result, Rule};
use crate::model::params::Params;
use std::f64::consts::PI;

/// The stop distance (d or e) giving a wanted critical angle: the inverse
/// of eq. (1) / (5), c = l1 cos θc + sqrt(L² − l1² sin² θc), returned as
/// c − l1. `theta_c` is θ1 (= dwell_right/2) or θ2 (= π − dwell_left/2).
pub fn stop_for_angle(l1: f64, big_l: f64, theta_c: f64) -> f64 {
    let (s, c) = theta_c.sin_cos();
    l1 * c + (big_l * big_l - l1 * l1 * s * s).sqrt() - l1
}

/// Stops (d, e) [m] that give wanted dwell angles [rad] at the right and
/// left stop: the closed-form inverse of eqs. (1) and (5),
/// θ1 = dwell_right/2, θ2 = π − dwell_left/2, c = l1 cos θc + sqrt(L² − l1² sin² θc).
/// The result is validated like any design (the other fields from `base`).
pub fn design_stops(
    dwell_angle_right: f64,
    dwell_angle_left: f64,
    base: &Params,
) -> Result<(f64, f64)> {
    let (dwell_right, dwell_left) = (dwell_angle_right, dwell_angle_left);
    for (name, v) in [
        ("dwell_angle_right", dwell_right),
        ("dwell_angle_left", dwell_left),
    ] {
        check_finite(name, v)?;
        if !(v > 0.0 && v < 2.0 * PI) {
            return Err(Error::new(
                name,
                Rule::BadOption,
                format!("{name}={} rad must lie in (0, 2π)", val(v)),
            ));
        }
    }
    if dwell_right + dwell_left >= 2.0 * PI {
        return Err(Error::new(
            "dwell_angle_left",
            Rule::BadOption,
            format!(
                "dwell_angle_right + dwell_angle_left = {} rad must be < 2π: the slider must also slide",
                num(dwell_right + dwell_left)
            ),
        ));
    }
    let big_l = base.big_l();
    // the closed form needs l1 sin θc < L (the rod reaches the X axis)
    for (name, theta_c) in [
        ("dwell_angle_right", 0.5 * dwell_right),
        ("dwell_angle_left", PI - 0.5 * dwell_left),
    ] {
        if base.l1 * theta_c.sin() >= big_l {
            return Err(Error::new(
                name,
                Rule::BadOption,
                format!(
                    "no feasible stops for {name}: at the critical angle {} rad the crank \
                     (l1={}) lifts A higher than the rod reaches (l2+l3+ls = {})",
                    num(theta_c),
                    val(base.l1),
                    num(big_l)
                ),
            ));
        }
    }
    let d = stop_for_angle(base.l1, big_l, 0.5 * dwell_right);
    let e = stop_for_angle(base.l1, big_l, PI - 0.5 * dwell_left);
    let p = Params { d, e, ..*base };
    p.validate(true).map_err(|err| {
        Error::new(
            err.param.as_str(),
            err.rule,
            format!(
                "no feasible stops for dwell_angle_right={} rad, dwell_angle_left={} rad: \
                 they give d={}, e={}, and {}",
                val(dwell_right),
                val(dwell_left),
                num(d),
                num(e),
                err.message
            ),
        )
    })?;
    Ok((d, e))
}
