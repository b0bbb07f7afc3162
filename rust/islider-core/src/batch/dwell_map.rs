//! The analytic dwell map (`batch::parallel::dwell_batch`): the kinematic
//! dwell angles right = 2 θ1, left = θ3 − θ2 of many designs, no
//! integration, [`LANES`] designs at a time in SIMD lanes.
//!
//! A design is its batch's base parameters with some fields replaced by
//! columns. The fast feasibility test of the fields no column sets is done
//! once for the batch ([`Batch::new`]); per block, only the columns'
//! fields and the geometry are tested, in lanes. A design that fails that
//! test gets its rule from `Params::violation`, one at a time. Each lane
//! computes the scalar `kinematics::dwell_angles`'s operations (acos
//! branch-free, [`crate::simd::maths::acos_lanes`]), so every design gets the same
//! bits and the same status as alone.

use crate::batch::isa::Isa;
use crate::model::kinematics::{critical_angles_unchecked, stop_angle};
use crate::model::params::{field_plainly_ok, geometry_plainly_ok, Params, GEOMETRY_IX, N_FIELDS};
use crate::simd::lanes::{Mask, Real, F};
use std::f64::consts::TAU;

/// Designs per block: one AVX-512 register of f64.
pub const LANES: usize = 8;

/// A column of one field: length 1 (broadcast) or one value per design.
pub type Column<'a> = (usize, &'a [f64]);

/// The designs of a batch: `base` with the fields of `columns` replaced.
pub struct Batch<'a> {
    base: &'a Params,
    fields: [f64; N_FIELDS],
    columns: &'a [Column<'a>],
    /// Whether the fields no column sets pass the per-field rules of the
    /// fast test ([`field_plainly_ok`]), checked once for the batch.
    shared_ok: bool,
}

impl<'a> Batch<'a> {
    pub fn new(base: &'a Params, columns: &'a [Column<'a>]) -> Self {
        let fields = base.to_array();
        let shared_ok = (0..N_FIELDS)
            .filter(|f| !columns.iter().any(|(c, _)| c == f))
            .all(|f| field_plainly_ok(f, fields[f]));
        Batch {
            base,
            fields,
            columns,
            shared_ok,
        }
    }

    /// Design number i.
    #[inline(always)]
    fn design(&self, i: usize) -> Params {
        let mut p = *self.base;
        for (field, col) in self.columns {
            p.set_index(*field, if col.len() == 1 { col[0] } else { col[i] });
        }
        p
    }

    /// The dwell map of designs `start ..` (one per element of `right`):
    /// right and left dwell angles [rad], NaN for an infeasible design, whose
    /// status is its rule's code (0: feasible). Compiled for the instruction
    /// set this machine runs ([`Isa::current`]).
    pub fn dwell_range(
        &self,
        start: usize,
        right: &mut [f64],
        left: &mut [f64],
        status: &mut [i32],
    ) {
        assert!(right.len() == left.len() && left.len() == status.len());
        match Isa::current() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the kernel is chosen from the CPU features detected at run time.
            Isa::Avx512 => unsafe { self.range_avx512(start, right, left, status) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            Isa::Avx2 => unsafe { self.range_avx2(start, right, left, status) },
            // the portable build has no wide registers: the branch-free acos
            // computes both of its branches for nothing there
            _ => self.range_scalar(start, right, left, status),
        }
    }

    /// [`Batch::dwell_range`] one design at a time (the same bits).
    fn range_scalar(&self, start: usize, right: &mut [f64], left: &mut [f64], status: &mut [i32]) {
        for (k, ((r, l), s)) in right.iter_mut().zip(left).zip(status).enumerate() {
            let i = start + k;
            let mut ok = self.shared_ok;
            for (field, col) in self.columns {
                ok &= field_plainly_ok(*field, if col.len() == 1 { col[0] } else { col[i] });
            }
            let p = self.design(i);
            let violation = if ok && p.geometry_plainly_ok(true) {
                None
            } else {
                p.violation(true)
            };
            (*r, *l, *s) = one_design(&p, violation);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
    unsafe fn range_avx512(&self, start: usize, r: &mut [f64], l: &mut [f64], s: &mut [i32]) {
        self.range_in(start, r, l, s)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn range_avx2(&self, start: usize, r: &mut [f64], l: &mut [f64], s: &mut [i32]) {
        self.range_in(start, r, l, s)
    }

    #[inline(always)]
    fn range_in(&self, start: usize, right: &mut [f64], left: &mut [f64], status: &mut [i32]) {
        let blocks = right
            .chunks_mut(LANES)
            .zip(left.chunks_mut(LANES))
            .zip(status.chunks_mut(LANES));
        for (b, ((r, l), s)) in blocks.enumerate() {
            self.block(start + b * LANES, r, l, s);
        }
    }

    /// One block of at most [`LANES`] designs from `first` (a short block's
    /// spare lanes repeat its last design; their results are not written).
    #[inline(always)]
    fn block(&self, first: usize, right: &mut [f64], left: &mut [f64], status: &mut [i32]) {
        let w = right.len();
        let mut v: [F<LANES>; 6] = GEOMETRY_IX.map(|f| F::splat(self.fields[f]));
        let mut ok: Mask<LANES> = Mask::from_fn(|_| self.shared_ok);
        for (field, col) in self.columns {
            let x: F<LANES> = if col.len() == 1 {
                F::splat(col[0])
            } else {
                F(std::array::from_fn(|k| col[first + k.min(w - 1)]))
            };
            ok = F::and(ok, field_plainly_ok(*field, x));
            if let Some(g) = GEOMETRY_IX.iter().position(|g| g == field) {
                v[g] = x;
            }
        }
        let ok = F::and(ok, geometry_plainly_ok(v, true));
        let [l1, l2, l3, ls, d, e] = v;
        let big_l = l2 + l3 + ls;
        let t1 = stop_angle(l1, l1 + d, big_l);
        let t2 = stop_angle(l1, l1 + e, big_l);
        for k in 0..w {
            if ok.get(k) {
                right[k] = 2.0 * t1.0[k];
                left[k] = (TAU - t2.0[k]) - t2.0[k];
                status[k] = 0;
                continue;
            }
            // the fast test equals the rule check, but a field given twice
            // as a column is tested with both values: the rules decide
            let p = self.design(first + k);
            (right[k], left[k], status[k]) = one_design(&p, p.violation(true));
        }
    }
}

/// (right, left, status) of one design from the rule it breaks, if any.
#[inline(always)]
fn one_design(p: &Params, violation: Option<crate::error::Rule>) -> (f64, f64, i32) {
    match violation {
        None => {
            let t = critical_angles_unchecked(p);
            (2.0 * t[0], t[2] - t[1], 0)
        }
        Some(rule) => (f64::NAN, f64::NAN, rule.code()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::FIELDS;

    /// Every design gets the bits of `kinematics::dwell_angles` and the
    /// status of `Params::violation`, alone, in the lanes and in the scalar
    /// path: special values (NaN, ±inf, 0, −0, negative, out of range) in
    /// the columns and each of them in a shared field, broadcast columns
    /// (geometry fields among them), a field given twice, lengths that
    /// leave short blocks, and ranges that start inside the batch.
    #[test]
    fn designs_get_their_own_bits_and_status() {
        let mut s = 88172645463325252u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let specials = [f64::NAN, f64::INFINITY, 0.0, -0.0, -1e-3, 1e300, 1e-30];
        let bits = |v: f64| if v.is_nan() { u64::MAX } else { v.to_bits() };
        let (mut tested, mut feasible) = (0, 0);
        for round in 0..40 {
            let n = 2_000 + round;
            // a length, the two stops, a field cycling through the rest, and
            // in some rounds a field given twice (the last value counts)
            let mut cols_ix = vec![round % 4, 4, 5, 6 + round % (FIELDS.len() - 6)];
            if round % 5 == 1 {
                cols_ix.push(4);
            }
            let mut base = Params::default();
            if round % 4 == 3 {
                // a shared field broken, every special value in turn
                let free: Vec<usize> = (0..FIELDS.len()).filter(|f| !cols_ix.contains(f)).collect();
                base.set_index(
                    free[round % free.len()],
                    specials[(round / 4) % specials.len()],
                );
            }
            let cols: Vec<Vec<f64>> = cols_ix
                .iter()
                .enumerate()
                .map(|(c, &f)| {
                    let b = Params::default().to_array()[f];
                    if c == (round / 3) % 4 && round % 3 == 0 {
                        return vec![b * (0.9 + 0.2 * rnd())]; // broadcast
                    }
                    (0..n)
                        .map(|i| {
                            if i % 61 == round {
                                specials[i % specials.len()]
                            } else {
                                b * (0.85 + 0.3 * rnd())
                            }
                        })
                        .collect()
                })
                .collect();
            let columns: Vec<Column> = cols_ix
                .iter()
                .zip(&cols)
                .map(|(&f, c)| (f, &c[..]))
                .collect();
            let batch = Batch::new(&base, &columns);
            let (mut r, mut l, mut st) = (vec![0.0; n], vec![0.0; n], vec![-1; n]);
            batch.dwell_range(0, &mut r, &mut l, &mut st);
            let (mut r1, mut l1, mut s1) = (vec![0.0; n], vec![0.0; n], vec![-1; n]);
            batch.range_scalar(0, &mut r1, &mut l1, &mut s1);
            for i in 0..n {
                let p = batch.design(i);
                let (want_r, want_l, want_s) = match crate::model::kinematics::dwell_angles(&p) {
                    Ok((a, b)) => (a, b, 0),
                    Err(_) => (
                        f64::NAN,
                        f64::NAN,
                        p.violation(true).map_or(0, |r| r.code()),
                    ),
                };
                for (got_r, got_l, got_s) in [(r[i], l[i], st[i]), (r1[i], l1[i], s1[i])] {
                    assert_eq!(got_s, want_s, "status of {p:?}");
                    assert_eq!(
                        (bits(got_r), bits(got_l)),
                        (bits(want_r), bits(want_l)),
                        "{p:?}"
                    );
                }
                tested += 1;
                feasible += (want_s == 0) as usize;
            }
            // a range that starts inside the batch
            let k = n / 3;
            let (mut r2, mut l2, mut s2) = (vec![0.0; n - k], vec![0.0; n - k], vec![-1; n - k]);
            batch.dwell_range(k, &mut r2, &mut l2, &mut s2);
            let all_bits = |v: &[f64]| v.iter().map(|&x| bits(x)).collect::<Vec<_>>();
            assert_eq!(all_bits(&r2), all_bits(&r[k..]));
            assert_eq!(all_bits(&l2), all_bits(&l[k..]));
            assert_eq!(s2, st[k..]);
        }
        assert!(
            feasible > tested / 10 && feasible < tested,
            "{feasible} of {tested}"
        );
    }
}
