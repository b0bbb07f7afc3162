//! The drives (docs/model.md §5): constant crank speed (inverse
//! dynamics), the PM synchronous servo of eq. (31), and the separately
//! excited DC motor of eq. (45).

use crate::error::{check_finite, check_nonnegative, check_positive};
use crate::error::{Error, Result, Rule};
use crate::simd::lanes::Real;

/// The drives' kinds, as the binding and configs name them.
pub const DRIVE_KINDS: &[&str] = &["constant_speed", "dc", "pm"];

/// How the PM servo's q-axis current is set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PmControl {
    /// A constant current iq [A].
    Current { iq: f64 },
    /// A PI speed loop with a current limit:
    /// iq = clamp(kp (ω_ref − θ̇) + ki ∫(ω_ref − θ̇) dt, ±iq_max); the
    /// integral stops while the output is saturated in the direction of the
    /// error (conditional-integration anti-windup).
    Speed {
        /// Crank speed reference ω_ref [rad/s].
        speed_ref: f64,
        /// Proportional gain [A s/rad].
        kp: f64,
        /// Integral gain [A/rad].
        ki: f64,
        /// Current limit [A] (infinite for none).
        iq_max: f64,
    },
}

/// A drive on the crank. `gr` (gear ratio) is a mechanism parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// θ(t) = θ0 + ω t. The torque and current it takes are reported; kt
    /// [N m/A] and bm [N m s/rad] convert the torque into a motor current.
    ConstantSpeed { omega: f64, kt: f64, bm: f64 },
    /// PM synchronous servo, eq. (31): τa = gr (Kt iq − gr Bm θ̇).
    PmServo {
        kt: f64,
        bm: f64,
        jm: f64,
        control: PmControl,
    },
    /// Separately excited DC motor, eq. (45): La dia/dt = VT − Kb gr θ̇ − Ra ia.
    DcMotor {
        kt: f64,
        kb: f64,
        ra: f64,
        la: f64,
        jm: f64,
        bm: f64,
        vt: f64,
    },
}

impl Default for Drive {
    /// The paper's DC motor (section 5.2).
    fn default() -> Self {
        Drive::DcMotor {
            kt: 0.678,
            kb: 0.678,
            ra: 0.4,
            la: 0.05,
            jm: 0.0565,
            bm: 0.226,
            vt: 60.0,
        }
    }
}

/// What a drive gives at one state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveOutT<R> {
    /// Motor current (ia or iq) [A].
    pub current: R,
    /// Driving torque on the crank τa = gr (Kt i − gr Bm θ̇) [N m].
    pub torque: R,
    /// Time derivative of the drive's own state (ia, or the PI integral).
    pub ds: R,
}

impl Drive {
    /// Rotor inertia on the motor shaft [kg m²] (0 at constant speed, where
    /// it does no work).
    pub fn jm(&self) -> f64 {
        match *self {
            Drive::ConstantSpeed { .. } => 0.0,
            Drive::PmServo { jm, .. } | Drive::DcMotor { jm, .. } => jm,
        }
    }

    /// Whether the crank speed is imposed (no integration of θ̇).
    pub fn is_constant_speed(&self) -> bool {
        matches!(self, Drive::ConstantSpeed { .. })
    }

    /// Motor torque constant Kt and damping Bm.
    pub fn kt_bm(&self) -> (f64, f64) {
        match *self {
            Drive::ConstantSpeed { kt, bm, .. }
            | Drive::PmServo { kt, bm, .. }
            | Drive::DcMotor { kt, bm, .. } => (kt, bm),
        }
    }

    /// Check the drive's parameters (docs/model.md §3).
    pub fn validate(&self) -> Result<()> {
        match *self {
            Drive::ConstantSpeed { omega, kt, bm } => {
                check_finite("omega", omega)?;
                check_positive("kt", kt)?;
                check_nonnegative("bm", bm)?;
            }
            Drive::PmServo {
                kt,
                bm,
                jm,
                control,
            } => {
                check_finite("kt", kt)?;
                check_nonnegative("bm", bm)?;
                check_nonnegative("jm", jm)?;
                match control {
                    PmControl::Current { iq } => check_finite("iq", iq)?,
                    PmControl::Speed {
                        speed_ref,
                        kp,
                        ki,
                        iq_max,
                    } => {
                        check_finite("speed_ref", speed_ref)?;
                        check_finite("kp", kp)?;
                        check_finite("ki", ki)?;
                        if iq_max.is_nan() || iq_max <= 0.0 {
                            return Err(Error::new(
                                "iq_max",
                                Rule::NotPositive,
                                format!(
                                    "iq_max={} must be > 0 (or infinite for no limit)",
                                    crate::error::val(iq_max)
                                ),
                            ));
                        }
                    }
                }
            }
            Drive::DcMotor {
                kt,
                kb,
                ra,
                la,
                jm,
                bm,
                vt,
            } => {
                check_finite("kt", kt)?;
                check_finite("kb", kb)?;
                check_positive("ra", ra)?;
                check_positive("la", la)?;
                check_nonnegative("jm", jm)?;
                check_nonnegative("bm", bm)?;
                check_finite("vt", vt)?;
                if vt <= 0.0 {
                    return Err(Error::new(
                        "vt",
                        Rule::NotPositive,
                        format!(
                            "vt={} V must be > 0: the armature voltage drives the crank \
                             forwards (a revolution is a forward turn; at vt <= 0 the crank \
                             stands or turns backwards and completes none)",
                            crate::error::val(vt)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Current, torque and state derivative of a dynamic drive at crank
    /// speed `omega` and drive state `s` (ia for the DC motor, the PI
    /// integral for the servo's speed loop), lane-wise. Constant speed
    /// returns zeros: its torque comes from inverse dynamics.
    #[inline(always)]
    pub fn eval<R: Real>(&self, gr: R, omega: R, s: R) -> DriveOutT<R> {
        let sp = R::splat;
        match *self {
            Drive::ConstantSpeed { .. } => DriveOutT {
                current: sp(0.0),
                torque: sp(0.0),
                ds: sp(0.0),
            },
            Drive::DcMotor {
                kt,
                kb,
                ra,
                la,
                bm,
                vt,
                ..
            } => DriveOutT {
                current: s,
                torque: gr * (sp(kt) * s - gr * sp(bm) * omega),
                ds: (sp(vt) - sp(kb) * gr * omega - sp(ra) * s) * sp(1.0 / la),
            },
            Drive::PmServo {
                kt, bm, control, ..
            } => {
                let (current, ds) = match control {
                    PmControl::Current { iq } => (sp(iq), sp(0.0)),
                    PmControl::Speed {
                        speed_ref,
                        kp,
                        ki,
                        iq_max,
                    } => {
                        let err = sp(speed_ref) - omega;
                        let raw = sp(kp) * err + sp(ki) * s;
                        let hi = sp(iq_max).lt(raw);
                        let lo = raw.lt(sp(-iq_max));
                        let current = R::select(hi, sp(iq_max), R::select(lo, sp(-iq_max), raw));
                        // conditional integration: pause while saturated
                        // in the direction of the error
                        let pause_hi = R::and(hi, sp(0.0).lt(err));
                        let pause_lo = R::and(lo, err.lt(sp(0.0)));
                        let ds = R::select(pause_hi, sp(0.0), R::select(pause_lo, sp(0.0), err));
                        (current, ds)
                    }
                };
                DriveOutT {
                    current,
                    torque: gr * (sp(kt) * current - gr * sp(bm) * omega),
                    ds,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dc_motor_needs_a_positive_voltage() {
        let with = |v: f64| match Drive::default() {
            Drive::DcMotor {
                kt,
                kb,
                ra,
                la,
                jm,
                bm,
                ..
            } => Drive::DcMotor {
                kt,
                kb,
                ra,
                la,
                jm,
                bm,
                vt: v,
            },
            d => d,
        };
        assert!(with(60.0).validate().is_ok());
        for v in [0.0, -60.0] {
            let e = with(v).validate().unwrap_err();
            assert_eq!((e.param.as_str(), e.rule), ("vt", Rule::NotPositive));
            assert!(e.message.contains("forwards"), "{}", e.message);
        }
    }
}
