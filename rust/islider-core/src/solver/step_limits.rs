//! The limits a fixed step must respect for the run to be trusted
//! (docs/reliability.md).
//!
//! A step is refused when the crank could turn more than [`MAX_STEP_ANGLE`]
//! in it at the fastest speed the design's drive can reach (its no-load
//! speed, the servo's reference, the imposed speed or θ̇0), or when it is
//! longer than RK4's stability bound on the armature's time constant la/ra.

use crate::drives::{Drive, PmControl};
use crate::error::{num, val, Error, Result, Rule};
use crate::model::dynamics::Model;
use crate::options::RunOptions;

/// Most crank angle [rad] one grid step may cover at the drive's top speed.
pub const MAX_STEP_ANGLE: f64 = 0.5;
/// Most dt ra/la of a step: RK4's stability bound on the real axis is
/// 2.785; kept below it.
pub const MAX_STEP_STIFFNESS: f64 = 2.5;

/// The fastest crank speed [rad/s] the drive can reach on gear ratio `gr`
/// (infinite where nothing bounds it: a DC motor without back-EMF and
/// damping, a PM servo at constant current without damping).
pub fn top_speed(drive: &Drive, gr: f64) -> f64 {
    match *drive {
        Drive::ConstantSpeed { omega, .. } => omega.abs(),
        Drive::DcMotor {
            kt, kb, ra, bm, vt, ..
        } => {
            // steady state of eq. (45) with no load: vt = (kb gr + ra gr bm/kt) ω
            let resist = (kb * gr).abs()
                + if kt != 0.0 {
                    ra * gr * bm / kt.abs()
                } else {
                    0.0
                };
            if resist > 0.0 {
                vt.abs() / resist
            } else {
                f64::INFINITY
            }
        }
        Drive::PmServo {
            kt, bm, control, ..
        } => match control {
            PmControl::Current { iq } => {
                if bm > 0.0 {
                    (kt * iq).abs() / (gr * bm)
                } else {
                    f64::INFINITY
                }
            }
            // the loop holds the reference; twice it allows for overshoot
            PmControl::Speed { speed_ref, .. } => 2.0 * speed_ref.abs(),
        },
    }
}

/// Check that the fixed step of `opts` suits the model and drive
/// (`Err` names dt, the bound and what sets it). With `tol` the step is
/// chosen per run and not checked here.
pub fn check_step(model: &Model, drive: &Drive, opts: &RunOptions) -> Result<()> {
    if opts.tol.is_some() {
        return Ok(());
    }
    let dt = opts.dt;
    let w = top_speed(drive, model.c.gr).max(if drive.is_constant_speed() {
        0.0
    } else {
        opts.omega0.abs()
    });
    if w.is_finite() && w * dt > MAX_STEP_ANGLE {
        return Err(Error::new(
            "dt",
            Rule::StepTooLong,
            format!(
                "dt={} must be <= {} s: at the drive's top crank speed {} rad/s a step would \
                 turn the crank {} rad (at most {MAX_STEP_ANGLE})",
                val(dt),
                num(MAX_STEP_ANGLE / w),
                num(w),
                num(w * dt)
            ),
        ));
    }
    if let Drive::DcMotor { ra, la, .. } = *drive {
        if dt * ra / la > MAX_STEP_STIFFNESS {
            return Err(Error::new(
                "dt",
                Rule::StepTooLong,
                format!(
                    "dt={} must be <= {MAX_STEP_STIFFNESS} la/ra = {} s: the armature's time \
                     constant la/ra (ra={}, la={}) is too short for the step (RK4 would be \
                     unstable)",
                    val(dt),
                    num(MAX_STEP_STIFFNESS * la / ra),
                    val(ra),
                    val(la)
                ),
            ));
        }
    }
    Ok(())
}
