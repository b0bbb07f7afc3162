//! The revolution being accumulated (docs/metrics.md), closed into its
//! [`RevStats`].
//!
//! A revolution runs from one forward crossing of θ4 (entry into stage 1)
//! to the next, 2π further on (a crank rocking back and forth across θ4
//! starts no new revolution); it includes the impact at the crossing that starts it, not
//! the one that ends it. Peaks are max |q| over the nodes of the revolution
//! (grid times and the one-sided values at each stage change); RMS values
//! come from the integrals ∫q² dt carried in the RK4 state.

use crate::metrics::loads::LoadsAcc;
use crate::metrics::table::RevStats;
use crate::model::kinematics::Constraint;
use crate::solver::state::{ix, time_derivatives, Event, Point};

/// The revolution being accumulated.
#[derive(Clone, Copy, Debug)]
pub(super) struct Open {
    pub(super) t_start: f64,
    torque2_start: f64,
    current2_start: f64,
    regen_start: f64,
    pub(super) dwell: [f64; 2],
    pub(super) seg_t0: f64,
    w_min: f64,
    w_max: f64,
    torque_peak: f64,
    current_peak: f64,
    accel_peak: f64,
    x_min: f64,
    x_max: f64,
    loss: f64,
    /// Per stop (right, left): arrival speed, impulse, loss; leaving loss.
    hit_speed: [f64; 2],
    hit_impulse: [f64; 2],
    hit_loss: [f64; 2],
    leave_loss: [f64; 2],
    /// The load metrics (taken in only with the run option `loads`).
    pub(super) loads: LoadsAcc,
}

impl Open {
    /// A revolution starting at `pt`, the regen sum standing at `regen`.
    pub(super) fn start(pt: &Point, regen: f64) -> Self {
        Open {
            t_start: pt.t,
            torque2_start: pt.y[ix::TORQUE2],
            current2_start: pt.y[ix::CURRENT2],
            regen_start: regen,
            dwell: [0.0; 2],
            seg_t0: pt.t,
            w_min: f64::INFINITY,
            w_max: f64::NEG_INFINITY,
            torque_peak: 0.0,
            current_peak: 0.0,
            accel_peak: 0.0,
            x_min: f64::INFINITY,
            x_max: f64::NEG_INFINITY,
            loss: 0.0,
            hit_speed: [f64::NAN; 2],
            hit_impulse: [f64::NAN; 2],
            hit_loss: [0.0; 2],
            leave_loss: [0.0; 2],
            loads: LoadsAcc::EMPTY,
        }
    }

    #[inline]
    pub(super) fn observe(&mut self, pt: &Point) {
        let d = time_derivatives(pt);
        self.observe_values(
            pt.y[ix::OMEGA],
            pt.aux.torque,
            pt.aux.current,
            d[5],
            pt.aux.red.kin.x,
        );
    }

    #[inline(always)]
    pub(super) fn observe_values(&mut self, w: f64, torque: f64, current: f64, accel: f64, x: f64) {
        self.w_min = self.w_min.min(w);
        self.w_max = self.w_max.max(w);
        self.torque_peak = self.torque_peak.max(torque.abs());
        self.current_peak = self.current_peak.max(current.abs());
        self.accel_peak = self.accel_peak.max(accel.abs());
        self.x_min = self.x_min.min(x);
        self.x_max = self.x_max.max(x);
    }

    /// What a stage change gives the stop metrics.
    pub(super) fn take_event(&mut self, ev: &Event) {
        self.loss += ev.energy_lost;
        let side = match ev.constraint {
            Constraint::RightStop => Some((0, true)),
            Constraint::LeftStop => Some((1, true)),
            Constraint::CylinderFreeLength => Some((if ev.from_stage == 1 { 0 } else { 1 }, false)),
            Constraint::None => None,
        };
        match side {
            Some((i, true)) => {
                self.hit_speed[i] = self.hit_speed[i].max(ev.slider_speed_before.abs());
                self.hit_impulse[i] = self.hit_impulse[i].max(ev.constraint_impulse);
                self.hit_loss[i] += ev.energy_lost;
            }
            Some((i, false)) => self.leave_loss[i] += ev.energy_lost,
            None => {}
        }
    }

    /// The revolution's metrics, ending at `end` with the regen sum at `regen`.
    pub(super) fn close(&self, end: &Point, theta_span: f64, regen: f64) -> RevStats {
        let period = end.t - self.t_start;
        let omega_mean = theta_span / period;
        let mut r = RevStats {
            dwell_right: self.dwell[0],
            dwell_left: self.dwell[1],
            period,
            omega_mean,
            omega_fluctuation: (self.w_max - self.w_min) / omega_mean,
            torque_peak: self.torque_peak,
            torque_rms: ((end.y[ix::TORQUE2] - self.torque2_start) / period).sqrt(),
            current_peak: self.current_peak,
            current_rms: ((end.y[ix::CURRENT2] - self.current2_start) / period).sqrt(),
            accel_peak: self.accel_peak,
            x_min: self.x_min,
            x_max: self.x_max,
            impact_loss: self.loss,
            speed_peak: self.w_min.abs().max(self.w_max.abs()),
            regen_energy: regen - self.regen_start,
            hit_speed_right: self.hit_speed[0],
            hit_speed_left: self.hit_speed[1],
            hit_impulse_right: self.hit_impulse[0],
            hit_impulse_left: self.hit_impulse[1],
            hit_loss_right: self.hit_loss[0],
            hit_loss_left: self.hit_loss[1],
            leave_loss_right: self.leave_loss[0],
            leave_loss_left: self.leave_loss[1],
            ..RevStats::NAN
        };
        self.loads.close(period, &mut r);
        r
    }
}
