//! The paper's route to the reduced mass (eqs. 40–43): the full mass matrix
//! M(Q) over the stage's generalized coordinates, the constraint Jacobian
//! Φ_Q, and coordinate partitioning Q = [p; q] with q = θ:
//!
//!   Q̇ = R θ̇,   R = [−Φ_p⁻¹ Φ_q; 1],   M̂ = Rᵀ M R.
//!
//! Stages 1–2: Q = [φ, x, θ], Φ = [l1 sin θ − r sin φ; l1 cos θ + r cos φ − c],
//! r = l2 + l3 + x. Stage 3: Q = [φ, θ], Φ = l1 sin θ − L sin φ.
//! Bodies are written as functions of Q alone (the slider as A + r u), so
//! this route shares no formula with [`crate::model::dynamics`] beyond the body
//! table. It is the reference the fast closed form is tested against, not
//! the hot path.

use crate::model::dynamics::Model;
use crate::model::kinematics::Stage;
use nalgebra::{Matrix2, Matrix2x3, Matrix3, RowVector3, Vector2, Vector3};

/// M̂ by coordinate partitioning at (stage, θ).
pub fn reduced_mass_partitioned(model: &Model, stage: Stage, theta: f64) -> f64 {
    let g = &model.geom;
    let p = &model.c;
    let (st, ct) = theta.sin_cos();
    let k = g.kin(stage, st, ct);
    let (sp, cp) = (k.sphi, k.cphi);
    let x = k.x;
    let l1 = g.l1;
    // columns: d/dφ, d/dx, d/dθ (stage 3 ignores the x column)
    let a_t = Vector2::new(-l1 * st, l1 * ct); // dA/dθ
    let u = Vector2::new(cp, -sp);
    let n = Vector2::new(-sp, -cp); // du/dφ
    let r = g.l23 + x;
    let jac = |dphi: Vector2<f64>, dx: Vector2<f64>| -> Matrix2x3<f64> {
        Matrix2x3::from_columns(&[dphi, dx, a_t])
    };
    let j2 = jac(n * (0.5 * g.l2), Vector2::zeros());
    let js = jac(n * (g.l2 + 0.5 * x), u * 0.5);
    let j3 = jac(n * (r - 0.5 * g.l3), u);
    // slider: x_D = l1 cos θ + r cos φ (its X coordinate only)
    let jd = RowVector3::new(-r * sp, cp, -l1 * st);
    let jphi = RowVector3::new(1.0, 0.0, 0.0);
    let irod = p.m2 * g.l2 * g.l2 / 12.0 + p.m3 * g.l3 * g.l3 / 12.0 + p.ms * x * x / 12.0;
    let mut mass: Matrix3<f64> = j2.transpose() * j2 * p.m2
        + js.transpose() * js * p.ms
        + j3.transpose() * j3 * p.m3
        + jd.transpose() * jd * p.m4
        + jphi.transpose() * jphi * irod;
    mass[(2, 2)] += model.c.i0;
    if stage == 3 {
        // Q = [φ, θ]: drop the x row and column (x = ls is not a coordinate)
        let m2 = Matrix2::new(mass[(0, 0)], mass[(0, 2)], mass[(2, 0)], mass[(2, 2)]);
        let phi_p = -(-g.big_l * cp).recip() * (l1 * ct); // −Φ_p⁻¹ Φ_q
        let rv = Vector2::new(phi_p, 1.0);
        return (rv.transpose() * m2 * rv)[(0, 0)];
    }
    let phi_p_mat = Matrix2::new(-r * cp, -sp, -r * sp, cp); // ∂Φ/∂[φ, x]
    let phi_q = Vector2::new(l1 * ct, -l1 * st); // ∂Φ/∂θ
    let dep = match phi_p_mat.try_inverse() {
        Some(inv) => -(inv * phi_q),
        None => return f64::NAN,
    };
    let rv = Vector3::new(dep[0], dep[1], 1.0);
    (rv.transpose() * mass * rv)[(0, 0)]
}
