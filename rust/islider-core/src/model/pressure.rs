//! The pressure cylinder's force law (`cylinder="pressure"`, docs/model.md
//! §4): a double-acting cylinder at the gauge supply pressure pc with bore
//! `bore` exerts p·A = pc · π bore²/4 [N] against any change from its free
//! length. The one place the area and the force are computed: the dynamics'
//! constants, the staged-model warning and the minimum-pressure search all
//! read them from here.

use crate::error::{check_finite, check_nonnegative, num, val, Error, Result, Rule};

/// The cylinder's force p·A [N] at the gauge supply pressure `pc` [Pa]
/// with bore `bore` [m], evaluated as pc·π·bore·bore/4 left to right (the
/// bits every pressure run has used).
#[inline]
pub fn cylinder_force(pc: f64, bore: f64) -> f64 {
    pc * std::f64::consts::PI * bore * bore * 0.25
}

/// The piston area A = π bore²/4 [m²] of a bore [m]: the force of a unit
/// pressure.
#[inline]
pub fn area(bore: f64) -> f64 {
    cylinder_force(1.0, bore)
}

/// The gauge supply pressure pc = force / A [Pa] at which a cylinder of
/// bore `bore` [m] exerts `force` [N] (finite, ≥ 0). A pressure for a force
/// needs an area: `bore` must be > 0 (an error naming `bore`, rule
/// not_positive, otherwise).
pub fn pressure_for_force(force: f64, bore: f64) -> Result<f64> {
    check_nonnegative("force", force)?;
    check_finite("bore", bore)?;
    let a = area(bore);
    if !(bore > 0.0 && a > 0.0) {
        return Err(Error::new(
            "bore",
            Rule::NotPositive,
            format!(
                "bore={} must be > 0: the pressure for a cylinder force p·A needs the piston \
                 area π bore²/4 (= {} m²)",
                val(bore),
                num(a)
            ),
        ));
    }
    Ok(force / a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_and_force_are_the_closed_form() {
        // bore 32 mm: A = π · 0.032² / 4 = 8.0424771931898...e-4 m² (π·2.56e-4)
        let a = area(0.032);
        assert!((a - 8.042_477_193_189_871e-4).abs() <= 1e-19, "{a}");
        // 6 bar gauge on it: 482.5486... N
        let f = cylinder_force(6e5, 0.032);
        assert!((f - 482.548_631_591_392_3).abs() <= 1e-12, "{f}");
        assert_eq!(cylinder_force(0.0, 0.032), 0.0);
        assert_eq!(cylinder_force(6e5, 0.0), 0.0);
    }

    #[test]
    fn pressure_for_force_inverts_the_force() {
        for &(f, bore) in &[
            (482.548_631_591_392_3, 0.032),
            (1.0, 1e-3),
            (1e5, 0.2),
            (0.0, 0.05),
        ] {
            let pc = pressure_for_force(f, bore).expect("a valid force and bore");
            assert!(
                (cylinder_force(pc, bore) - f).abs() <= 4.0 * f64::EPSILON * f,
                "{f} {bore}"
            );
        }
        assert!((pressure_for_force(482.548_631_591_392_3, 0.032).unwrap() - 6e5).abs() < 1e-9);
    }

    #[test]
    fn a_pressure_needs_an_area_and_a_force() {
        for bore in [0.0, -0.01] {
            let e = pressure_for_force(100.0, bore).unwrap_err();
            assert_eq!((e.param.as_str(), e.rule), ("bore", Rule::NotPositive));
            assert!(
                e.message.contains("must be > 0") && e.message.contains("area"),
                "{}",
                e.message
            );
        }
        let e = pressure_for_force(100.0, f64::NAN).unwrap_err();
        assert_eq!((e.param.as_str(), e.rule), ("bore", Rule::NotFinite));
        let e = pressure_for_force(-1.0, 0.032).unwrap_err();
        assert_eq!((e.param.as_str(), e.rule), ("force", Rule::Negative));
        let e = pressure_for_force(f64::INFINITY, 0.032).unwrap_err();
        assert_eq!((e.param.as_str(), e.rule), ("force", Rule::NotFinite));
    }
}
