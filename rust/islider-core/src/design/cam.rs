//! The standard cam rise laws the mechanism's slider motion is compared
//! with (docs/model.md §9): cycloidal, modified sine (Fenton's: segments at
//! u = 1/8 and 7/8) and the 3-4-5 polynomial, normalized to a unit rise
//! over a unit interval. For u in [0, 1] each law gives the displacement s
//! and its derivatives ds/du, d²s/du², d³s/du³; outside it the dwells
//! (s = 0 before, 1 after, every derivative 0).

use crate::error::{Error, Result, Rule};
use crate::options::choice;
use crate::vocab::lookup;
use std::f64::consts::{PI, TAU};

choice!(
    /// The cam rise laws (docs/model.md §9).
    CamLaw, "cam_law", {
        /// s = u − sin(2πu)/(2π): C_v = 2, C_a = 2π, C_j = 4π².
        Cycloidal = "cycloidal",
        /// Fenton's modified sine: sine acceleration of period 1/2 on
        /// [0, 1/8] and [7/8, 1], of period 3/2 between: C_v = 4π/(π + 4),
        /// C_a = 4π²/(π + 4), C_j = 16π³/(π + 4).
        ModifiedSine = "modified_sine",
        /// s = 10u³ − 15u⁴ + 6u⁵: C_v = 15/8, C_a = 10/√3, C_j = 60.
        Poly345 = "poly345",
    }
);

/// Displacement and derivatives of a unit rise at one u: s, ds/du, d²s/du²,
/// d³s/du³.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rise {
    pub s: f64,
    pub v: f64,
    pub a: f64,
    pub j: f64,
}

/// Peak acceleration of the modified sine, 4π²/(π + 4) (s(1) = 1).
const MS_A: f64 = 4.0 * PI * PI / (PI + 4.0);

/// The modified sine on [0, 1/2] (the second half by s(u) = 1 − s(1 − u)).
fn modified_sine_half(u: f64) -> Rise {
    let a0 = MS_A;
    let v1 = a0 / (4.0 * PI); // ds/du at u = 1/8
    if u <= 0.125 {
        let (sn, cs) = (4.0 * PI * u).sin_cos();
        Rise {
            s: v1 * (u - sn / (4.0 * PI)),
            v: v1 * (1.0 - cs),
            a: a0 * sn,
            j: 4.0 * PI * a0 * cs,
        }
    } else {
        // a = A cos(β w), w = u − 1/8, β = 4π/3 (zero at u = 1/2)
        let beta = 4.0 * PI / 3.0;
        let w = u - 0.125;
        let (sn, cs) = (beta * w).sin_cos();
        let s1 = v1 * (0.125 - 1.0 / (4.0 * PI));
        Rise {
            s: s1 + v1 * w + 3.0 * v1 * (1.0 - cs) / beta,
            v: v1 * (1.0 + 3.0 * sn),
            a: a0 * cs,
            j: -a0 * beta * sn,
        }
    }
}

impl CamLaw {
    /// s, ds/du, d²s/du², d³s/du³ at u (the dwells outside [0, 1]).
    pub fn eval(self, u: f64) -> Rise {
        if u < 0.0 {
            return Rise::default();
        }
        if u > 1.0 {
            return Rise {
                s: 1.0,
                ..Rise::default()
            };
        }
        match self {
            CamLaw::Cycloidal => {
                let (sn, cs) = (TAU * u).sin_cos();
                Rise {
                    s: u - sn / TAU,
                    v: 1.0 - cs,
                    a: TAU * sn,
                    j: TAU * TAU * cs,
                }
            }
            CamLaw::ModifiedSine => {
                if u <= 0.5 {
                    modified_sine_half(u)
                } else {
                    let r = modified_sine_half(1.0 - u);
                    Rise {
                        s: 1.0 - r.s,
                        v: r.v,
                        a: -r.a,
                        j: r.j,
                    }
                }
            }
            CamLaw::Poly345 => {
                let (u2, u3) = (u * u, u * u * u);
                Rise {
                    s: u3 * (10.0 - 15.0 * u + 6.0 * u2),
                    v: 30.0 * u2 * (1.0 - u) * (1.0 - u),
                    a: 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2),
                    j: 60.0 * (1.0 - 6.0 * u + 6.0 * u2),
                }
            }
        }
    }
}

/// A law at many u, column by column (the `cam_law()` of the Python API).
#[derive(Clone, Debug, Default)]
pub struct RiseTable {
    pub s: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    pub j: Vec<f64>,
}

/// The law called `name` at every `u` (each finite), or an error naming
/// `cam_law` (unknown law, with a did-you-mean) or `u`.
pub fn rise_table(name: &str, u: &[f64]) -> Result<RiseTable> {
    let law = CamLaw::parse(name)?;
    if let Some(bad) = u.iter().find(|v| !v.is_finite()) {
        return Err(Error::new(
            "u",
            Rule::NotFinite,
            format!("u={bad} must be finite"),
        ));
    }
    let mut t = RiseTable {
        s: Vec::with_capacity(u.len()),
        v: Vec::with_capacity(u.len()),
        a: Vec::with_capacity(u.len()),
        j: Vec::with_capacity(u.len()),
    };
    for &x in u {
        let r = law.eval(x);
        t.s.push(r.s);
        t.v.push(r.v);
        t.a.push(r.a);
        t.j.push(r.j);
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> impl Iterator<Item = f64> {
        (0..=n).map(move |i| i as f64 / n as f64)
    }

    fn peaks(law: CamLaw) -> [f64; 3] {
        let mut p = [0.0f64; 3];
        for u in grid(200_000) {
            let r = law.eval(u);
            p[0] = p[0].max(r.v.abs());
            p[1] = p[1].max(r.a.abs());
            p[2] = p[2].max(r.j.abs());
        }
        p
    }

    #[test]
    fn peak_coefficients_are_the_textbook_ones() {
        let cases = [
            (CamLaw::Cycloidal, [2.0, TAU, TAU * TAU], 1e-9),
            (CamLaw::Poly345, [1.875, 5.7735, 60.0], 1e-4),
            (CamLaw::ModifiedSine, [1.76, 5.528, 69.47], 1e-3),
        ];
        for (law, want, rtol) in cases {
            let got = peaks(law);
            for q in 0..3 {
                let rel = (got[q] - want[q]).abs() / want[q];
                assert!(rel <= rtol, "{law:?} peak {q}: {} vs {}", got[q], want[q]);
            }
        }
        // the exact ones
        let ms = peaks(CamLaw::ModifiedSine);
        assert!((ms[0] - 4.0 * PI / (PI + 4.0)).abs() < 1e-9);
        assert!((ms[1] - MS_A).abs() < 1e-9);
        assert!((ms[2] - 4.0 * PI * MS_A).abs() < 1e-9);
        assert!((peaks(CamLaw::Poly345)[1] - 10.0 / 3f64.sqrt()).abs() < 1e-8);
    }

    #[test]
    fn unit_rise_and_dwells() {
        for &law in CamLaw::ALL {
            let (r0, r1) = (law.eval(0.0), law.eval(1.0));
            assert!(r0.s.abs() < 1e-15 && (r1.s - 1.0).abs() < 1e-15, "{law:?}");
            assert!(r0.v.abs() < 1e-15 && r1.v.abs() < 1e-14, "{law:?}");
            assert!(r0.a.abs() < 1e-15 && r1.a.abs() < 1e-12, "{law:?}");
            assert_eq!(law.eval(-0.1), Rise::default());
            assert_eq!(law.eval(1.1).s, 1.0);
            // symmetric rise: s(u) + s(1 − u) = 1
            for u in grid(64) {
                assert!((law.eval(u).s + law.eval(1.0 - u).s - 1.0).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-5;
        for &law in CamLaw::ALL {
            for u in grid(400) {
                // skip the modified sine's joints (its jerk is continuous,
                // but the differences straddle a change of formula)
                if law == CamLaw::ModifiedSine
                    && ((u - 0.125).abs() < 2.0 * h || (u - 0.875).abs() < 2.0 * h)
                {
                    continue;
                }
                if !(2.0 * h..=1.0 - 2.0 * h).contains(&u) {
                    continue;
                }
                let f = |x: f64| law.eval(x);
                let d = |g: fn(&Rise) -> f64| (g(&f(u + h)) - g(&f(u - h))) / (2.0 * h);
                let r = f(u);
                assert!((r.v - d(|r| r.s)).abs() < 1e-8, "{law:?} v at {u}");
                assert!((r.a - d(|r| r.v)).abs() < 1e-7, "{law:?} a at {u}");
                assert!((r.j - d(|r| r.a)).abs() < 1e-5, "{law:?} j at {u}");
            }
        }
    }

    #[test]
    fn modified_sine_is_continuous_at_its_joints() {
        for joint in [0.125, 0.875] {
            let (lo, hi) = (
                CamLaw::ModifiedSine.eval(joint - 1e-12),
                CamLaw::ModifiedSine.eval(joint + 1e-12),
            );
            for (a, b) in [(lo.s, hi.s), (lo.v, hi.v), (lo.a, hi.a), (lo.j, hi.j)] {
                assert!((a - b).abs() < 1e-9, "at {joint}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn unknown_laws_and_bad_u_are_errors() {
        let e = rise_table("cycloid", &[0.5]).unwrap_err();
        assert_eq!(e.rule, Rule::UnknownName);
        assert_eq!(e.param, "cam_law");
        assert!(
            e.message.contains("did you mean 'cycloidal'"),
            "{}",
            e.message
        );
        let e = rise_table("poly345", &[0.5, f64::NAN]).unwrap_err();
        assert_eq!((e.param.as_str(), e.rule), ("u", Rule::NotFinite));
        let t = rise_table("modified_sine", &[0.0, 0.5, 1.0]).unwrap();
        assert_eq!(t.s.len(), 3);
        assert!((t.s[1] - 0.5).abs() < 1e-15);
    }
}
