//! Batches (batch/parallel.rs): a design's metrics are bit-identical to a
//! single `simulate_metrics` run whatever its position in the batch and
//! whatever the thread count; invalid designs get their rule's status and
//! NaN metrics; a run without a revolution gets `NoRevolution` with its
//! metrics; cancelled batches report `Interrupted`.

use crate::common::*;
use islider_core::batch::parallel::{
    check_batch, check_lengths, dwell_batch, first_invalid, run_batch, Designs,
};
use islider_core::metrics::table::N_METRICS;
use islider_core::model::kinematics;
use islider_core::run::simulate::simulate_metrics;
use islider_core::RunOptions;
use islider_core::RunSpec;
use islider_core::{Cylinder, Drive, Mechanism, Model, Params, Rule};
use rand::seq::SliceRandom;
use std::sync::atomic::AtomicBool;

fn spec() -> RunSpec {
    RunSpec {
        drive: Drive::default(),
        opts: RunOptions {
            cylinder: Cylinder::Spring,
            mechanism: Mechanism::Intermittent,
            t_end: 0.6,
            dt: 2e-4,
            ..Default::default()
        },
    }
}

fn run(designs: &[Params], spec: &RunSpec) -> (Vec<f64>, Vec<i32>) {
    let cols = columns(designs);
    let d = designs_over(&cols);
    let mut out = vec![0.0; designs.len() * N_METRICS];
    let mut status = vec![-1; designs.len()];
    run_batch(&d, spec, &mut out, &mut status, &AtomicBool::new(false));
    (out, status)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Random designs with a few infeasible ones mixed in.
fn mixed_designs(seed: u64, n: usize) -> Vec<Params> {
    let mut r = rng(seed);
    let mut v = random_feasible(&mut r, n);
    v.push(Params {
        e: 0.2,
        ..Params::default()
    });
    v.push(Params {
        d: 0.1,
        ..Params::default()
    });
    v.push(Params {
        m1: f64::NAN,
        ..Params::default()
    });
    v.push(Params {
        l1: -1.0,
        ..Params::default()
    });
    v.push(Params {
        m1: 0.0,
        ..Params::default()
    });
    v.shuffle(&mut r);
    v
}

#[test]
fn batch_equals_single_runs_bit_for_bit_in_any_order() {
    let s = spec();
    let designs = mixed_designs(61, 24);
    let (out, status) = run(&designs, &s);
    let mut n_ok = 0;
    for (i, p) in designs.iter().enumerate() {
        let row = &out[i * N_METRICS..(i + 1) * N_METRICS];
        match Model::new(p, s.drive.jm(), s.opts.cylinder, s.opts.mechanism)
            .and_then(|m| simulate_metrics(&m, &s.drive, &s.opts))
        {
            Ok(m) => {
                n_ok += 1;
                // 0, or no_revolution (metrics kept) for a run without a revolution
                let want = if m.run.revolutions >= 1.0 {
                    0
                } else {
                    Rule::NoRevolution.code()
                };
                assert_eq!(status[i], want, "design {i}");
                assert_eq!(bits(row), bits(&m.to_array()), "design {i}");
                let (st, m2) = s.run_design(p);
                assert_eq!((st, bits(&m2.to_array())), (want, bits(&m.to_array())));
            }
            Err(e) => {
                assert_eq!(status[i], e.rule.code(), "design {i}: {e:?}");
                assert_ne!(status[i], 0);
                assert!(nan_row(row), "{row:?}");
            }
        }
    }
    assert!(n_ok >= 20);
    let with_revs = (0..designs.len())
        .filter(|&i| out[i * N_METRICS + revs()] > 0.0)
        .count();
    assert!(with_revs >= 10, "{with_revs} designs complete a revolution");
    // reversed and shuffled: each design's row moves with it, bit for bit
    let mut idx: Vec<usize> = (0..designs.len()).collect();
    idx.shuffle(&mut rng(62));
    let perm: Vec<Params> = idx.iter().map(|&i| designs[i]).collect();
    let (out2, status2) = run(&perm, &s);
    for (j, &i) in idx.iter().enumerate() {
        assert_eq!(status2[j], status[i]);
        assert_eq!(
            bits(&out2[j * N_METRICS..(j + 1) * N_METRICS]),
            bits(&out[i * N_METRICS..(i + 1) * N_METRICS])
        );
    }
    // a batch of one
    let (one, _) = run(&designs[3..4], &s);
    assert_eq!(bits(&one), bits(&out[3 * N_METRICS..4 * N_METRICS]));
}

#[test]
fn thread_count_does_not_change_results() {
    let s0 = spec();
    let s = RunSpec {
        opts: RunOptions {
            cylinder: Cylinder::Hooke,
            ..s0.opts
        },
        ..s0
    };
    let designs = mixed_designs(63, 20);
    let pool = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let (o1, s1) = pool(1).install(|| run(&designs, &s));
    let (o2, s2) = pool(2).install(|| run(&designs, &s));
    let (o3, s3) = pool(3).install(|| run(&designs, &s));
    assert_eq!(s1, s2);
    assert_eq!(s1, s3);
    assert_eq!(bits(&o1), bits(&o2));
    assert_eq!(bits(&o1), bits(&o3));
    assert!(s1.iter().filter(|&&x| x == 0).count() >= 18);
}

#[test]
fn invalid_designs_get_their_rule_and_nan() {
    let s = spec();
    let designs = [
        (
            Params {
                e: 0.2,
                ..Params::default()
            },
            Rule::LeftStopAlwaysHeld,
        ),
        (
            Params {
                e: 0.165,
                ..Params::default()
            },
            Rule::StopsNotOrdered,
        ),
        (
            Params {
                d: 0.1,
                ..Params::default()
            },
            Rule::CylinderCollapses,
        ),
        (
            Params {
                d: 0.3,
                ..Params::default()
            },
            Rule::RightStopUnreached,
        ),
        (
            Params {
                e: 0.01,
                ..Params::default()
            },
            Rule::LeftStopUnreached,
        ),
        (
            Params {
                ms: f64::INFINITY,
                ..Params::default()
            },
            Rule::NotFinite,
        ),
        (
            Params {
                l3: 0.0,
                ..Params::default()
            },
            Rule::NotPositive,
        ),
        (
            Params {
                k: -1.0,
                ..Params::default()
            },
            Rule::Negative,
        ),
        (Params::default(), Rule::Interrupted), // placeholder: valid
    ];
    let ps: Vec<Params> = designs.iter().map(|d| d.0).collect();
    let (out, status) = run(&ps, &s);
    for (i, (_, rule)) in designs.iter().enumerate() {
        let row = &out[i * N_METRICS..(i + 1) * N_METRICS];
        if i == designs.len() - 1 {
            assert_eq!(status[i], 0);
            // every metric but the error estimate, which needs tol, and
            // the load metrics, which need loads
            let cols = islider_core::metrics::table::columns();
            let needs_option = |j: usize| {
                let name = cols[j].name.as_str();
                name == "error_estimate"
                    || islider_core::metrics::loads::LOAD_METRICS
                        .contains(&name.strip_suffix("_avg").unwrap_or(name))
            };
            assert!(row
                .iter()
                .enumerate()
                .all(|(j, v)| v.is_finite() != needs_option(j)));
            continue;
        }
        assert_eq!(status[i], rule.code(), "design {i}");
        assert!(nan_row(row));
    }
    // first_invalid reports the first one and counts them all
    let cols = columns(&ps);
    let d = designs_over(&cols);
    let (i, e, n) = first_invalid(&d, &s).unwrap();
    assert_eq!(
        (i, e.rule, n),
        (0, Rule::LeftStopAlwaysHeld, designs.len() - 1)
    );
    assert_eq!(e.param, "e");
    // without crank mass and rotor inertia (constant speed: jm = 0)
    let cs = RunSpec {
        drive: Drive::ConstantSpeed {
            omega: 20.0, // a revolution in 0.31 s, within t_end
            kt: 1.0,
            bm: 0.0,
        },
        ..s
    };
    let (out, st) = run(
        &[
            Params {
                m1: 0.0,
                ..Params::default()
            },
            Params::default(),
        ],
        &cs,
    );
    assert_eq!(st, vec![Rule::ReducedMassNotPositive.code(), 0]);
    assert!(nan_row(&out[..N_METRICS]));
    // a conventional batch accepts the designs with stops out of order
    let conv = RunSpec {
        opts: RunOptions {
            mechanism: Mechanism::Conventional,
            ..s.opts
        },
        ..s
    };
    let (_, st) = run(&ps[..5], &conv);
    assert!(st.iter().all(|&x| x == 0), "{st:?}");
}

#[test]
fn a_step_the_integrator_cannot_survive_is_a_status() {
    // 60 rad per step (~38 crossings, more than MAX_EVENTS_PER_STEP stage
    // changes in one step): refused before it runs, by the step limit of
    // 0.5 rad per step at the drive's top speed (solver/step_limits.rs)
    let s = RunSpec {
        drive: Drive::ConstantSpeed {
            omega: 3000.0,
            kt: 1.0,
            bm: 0.0,
        },
        opts: RunOptions {
            t_end: 1.0,
            dt: 0.02,
            ..Default::default()
        },
    };
    let (out, status) = run(
        &[
            Params::default(),
            Params {
                e: 0.2,
                ..Params::default()
            },
        ],
        &s,
    );
    assert_eq!(
        status,
        vec![Rule::StepTooLong.code(), Rule::LeftStopAlwaysHeld.code()]
    );
    assert!(out.chunks(N_METRICS).all(nan_row));
    // and a healthy step for the same speed runs
    let ok = RunSpec {
        opts: RunOptions {
            t_end: 0.05,
            dt: 1e-5,
            ..Default::default()
        },
        ..s
    };
    assert_eq!(run(&[Params::default()], &ok).1, vec![0]);
}

#[test]
fn cancelled_batch_is_interrupted() {
    let s = spec();
    let ps = mixed_designs(64, 6);
    let cols = columns(&ps);
    let d = designs_over(&cols);
    let mut out = vec![0.0; ps.len() * N_METRICS];
    let mut status = vec![0; ps.len()];
    run_batch(&d, &s, &mut out, &mut status, &AtomicBool::new(true));
    assert!(status.iter().all(|&x| x == Rule::Interrupted.code()));
    assert!(out.chunks(N_METRICS).all(nan_row));
}

/// check_batch (nothing integrated) gives every design the status its run
/// gets, in order, for the feasible designs and each infeasible kind; a
/// step too long for some designs (rule 19) and, with tol, a design the step
/// choice refuses are design-level too. A bad call is one error; a
/// cancelled check marks the designs interrupted.
#[test]
fn check_batch_gives_the_status_a_run_starts_with() {
    let mut ps = mixed_designs(91, 60);
    // a gear so fast that dt = 2e-4 s turns the crank too far (rule 19)
    ps.push(Params {
        gr: 1e-3,
        ..Params::default()
    });
    let cols = columns(&ps);
    let d = designs_over(&cols);
    let no = AtomicBool::new(false);
    let s = spec();
    let (_, ran) = run(&ps, &s);
    let mut checked = vec![-1; ps.len()];
    check_batch(&d, &s, &mut checked, &no).unwrap();
    assert_eq!(checked, ran);
    assert!(ran.contains(&0));
    for rule in [
        Rule::StepTooLong,
        Rule::LeftStopAlwaysHeld,
        Rule::CylinderCollapses,
        Rule::NotFinite,
        Rule::NotPositive,
    ] {
        assert!(ran.contains(&rule.code()), "{rule:?} in {ran:?}");
    }
    // with tol: the conventional mechanism with friction is refused per design
    let tol = RunSpec {
        opts: RunOptions {
            mechanism: Mechanism::Conventional,
            tol: Some(1e-6),
            cylinder: Cylinder::Spring,
            t_end: 0.6,
            ..Default::default()
        },
        ..s
    };
    let (_, ran_tol) = run(&ps, &tol);
    check_batch(&d, &tol, &mut checked, &no).unwrap();
    assert_eq!(checked, ran_tol);
    assert!(ran_tol.contains(&Rule::AccuracyNotReached.code()));
    // a call the core refuses is one error, not a status per design
    let bad = RunSpec {
        opts: RunOptions {
            t_end: -1.0,
            ..s.opts
        },
        ..s
    };
    assert!(check_batch(&d, &bad, &mut checked, &no).is_err());
    check_batch(&d, &s, &mut checked, &AtomicBool::new(true)).unwrap();
    assert!(checked.iter().all(|&x| x == Rule::Interrupted.code()));
}

#[test]
fn columns_broadcast() {
    let d_col = [0.15, 0.16, 0.17];
    let k_col = [55.0];
    let cols: Vec<(usize, &[f64])> = vec![(4, &d_col), (13, &k_col)];
    assert_eq!(check_lengths(&cols).unwrap(), 3);
    let d = Designs {
        base: Params::default(),
        columns: cols,
        len: 3,
    };
    for (i, &dv) in d_col.iter().enumerate() {
        let p = d.get(i);
        assert_eq!(
            p,
            Params {
                d: dv,
                k: 55.0,
                ..Params::default()
            }
        );
    }
    let bad_a = [1.0, 2.0];
    let bad_b = [1.0, 2.0, 3.0];
    let e = check_lengths(&[(0, &bad_a[..]), (1, &bad_b[..])]).unwrap_err();
    assert_eq!((e.rule, e.param.as_str()), (Rule::BadOption, "l2"));
    assert!(e.message.contains("l2"));
    // an empty column is an empty batch (numpy's broadcasting: 0 with 1 is 0)
    let empty: [f64; 0] = [];
    let one = [1.0];
    assert_eq!(check_lengths(&[(5, &empty[..])]).unwrap(), 0);
    assert_eq!(check_lengths(&[(5, &empty[..]), (4, &one[..])]).unwrap(), 0);
    let e = check_lengths(&[(5, &empty[..]), (4, &bad_a[..])]).unwrap_err();
    assert_eq!((e.rule, e.param.as_str()), (Rule::BadOption, "d"));
}

#[test]
fn dwell_batch_is_the_analytic_dwell() {
    let mut ps = mixed_designs(65, 40);
    ps.push(Params::default());
    let cols = columns(&ps);
    let d = designs_over(&cols);
    let (mut r, mut l, mut st) = (vec![0.0; ps.len()], vec![0.0; ps.len()], vec![0; ps.len()]);
    dwell_batch(&d, &mut r, &mut l, &mut st);
    for (i, p) in ps.iter().enumerate() {
        match p.validate(true) {
            Ok(()) => {
                let t = crit(p);
                assert_eq!(st[i], 0);
                assert_close("right", r[i], 2.0 * t[0], 1e-14, 1.0);
                assert_close("left", l[i], t[2] - t[1], 1e-14, 1.0);
                assert_eq!((r[i], l[i]), kinematics::dwell_angles(p).unwrap());
            }
            Err(e) => {
                assert_eq!(st[i], e.rule.code());
                assert!(r[i].is_nan() && l[i].is_nan());
            }
        }
    }
}

/// Every drive, cylinder model, impact law and mechanism, batches of 1 to
/// 17 designs (partly filled vector groups, invalid designs and designs
/// whose integration fails sharing a group with good ones): each row equals
/// its own single run bit for bit.
#[test]
fn every_spec_and_batch_size_matches_single_runs() {
    let drives = [
        Drive::default(),
        Drive::ConstantSpeed {
            omega: 17.0,
            kt: 0.678,
            bm: 0.226,
        },
        Drive::PmServo {
            kt: 0.678,
            bm: 0.1,
            jm: 0.02,
            control: islider_core::PmControl::Current { iq: 12.0 },
        },
        Drive::PmServo {
            kt: 0.678,
            bm: 0.226,
            jm: 0.0565,
            control: islider_core::PmControl::Speed {
                speed_ref: 30.0,
                kp: 3.0,
                ki: 60.0,
                iq_max: 25.0,
            },
        },
    ];
    let mut r = rng(66);
    let mut pool = random_feasible(&mut r, 40);
    pool.push(Params {
        e: 0.2,
        ..Params::default()
    });
    pool.push(Params {
        l1: 0.5,
        ..Params::default()
    }); // conventional-only
    let mut case = 0;
    let mut with_revs = 0;
    for (di, drive) in drives.iter().enumerate() {
        for cylinder in [Cylinder::Pneumatic, Cylinder::Spring, Cylinder::Hooke] {
            for impact in [
                islider_core::Impact::Plastic,
                islider_core::Impact::Continuous,
            ] {
                case += 1;
                let mechanism = if case % 4 == 0 {
                    Mechanism::Conventional
                } else {
                    Mechanism::Intermittent
                };
                let s = RunSpec {
                    drive: *drive,
                    opts: RunOptions {
                        cylinder,
                        mechanism,
                        t_end: 0.8,
                        dt: 2.5e-4,
                        impact,
                        theta0: 0.4,
                        omega0: 6.0,
                        ..Default::default()
                    },
                };
                let n = 1 + (case * 7 + di) % 17;
                pool.shuffle(&mut r);
                let designs = &pool[..n];
                let (out, status) = run(designs, &s);
                for (i, p) in designs.iter().enumerate() {
                    let (st, m) = s.run_design(p);
                    assert_eq!(status[i], st, "case {case} design {i}");
                    with_revs += (m.run.revolutions > 0.0) as usize;
                    assert_eq!(
                        bits(&out[i * N_METRICS..(i + 1) * N_METRICS]),
                        bits(&m.to_array()),
                        "case {case} ({drive:?} {cylinder:?} {impact:?} {mechanism:?}) design {i} of {n}"
                    );
                }
            }
        }
    }
    assert!(with_revs > 100, "{with_revs} runs complete a revolution");
}

#[test]
fn a_run_without_a_revolution_gets_its_own_status_and_keeps_its_run_metrics() {
    // at 5 rad/s a revolution takes 1.26 s: none within t_end = 0.6 s
    let s = RunSpec {
        drive: Drive::ConstantSpeed {
            omega: 5.0,
            kt: 1.0,
            bm: 0.0,
        },
        ..spec()
    };
    let fast = RunSpec {
        drive: Drive::ConstantSpeed {
            omega: 20.0,
            kt: 1.0,
            bm: 0.0,
        },
        ..spec()
    };
    let (out, st) = run(&[Params::default()], &s);
    assert_eq!(st, vec![Rule::NoRevolution.code()]);
    assert_eq!(out[revs()], 0.0);
    let col = |n: &str| islider_core::metrics::table::column_index(n).unwrap();
    assert!(out[col("dwell_right")].is_nan() && out[col("period")].is_nan());
    assert!(out[col("torque_peak_run")] > 0.0 && out[col("j_load_max")] > 0.0);
    let (st1, m) = s.run_design(&Params::default());
    assert_eq!((st1, bits(&m.to_array())), (st[0], bits(&out)));
    assert_eq!(
        islider_core::run::simulate::run_warning(&m, &s.opts, Some(3.0)).map(|e| e.rule),
        Some(Rule::NoRevolution)
    );
    let back = islider_core::run::simulate::run_warning(&m, &s.opts, Some(-3.0)).unwrap();
    assert!(
        back.message.contains("turned backwards"),
        "{}",
        back.message
    );
    // with a revolution: status 0, no warning
    let (out, st) = run(&[Params::default()], &fast);
    assert_eq!(st, vec![0]);
    assert!(out[revs()] >= 1.0);
    let (_, m) = fast.run_design(&Params::default());
    assert!(islider_core::run::simulate::run_warning(&m, &fast.opts, None).is_none());
}

/// Column of the revolution count.
fn revs() -> usize {
    islider_core::metrics::table::column_index("revolutions").expect("revolutions column")
}

/// Every metric NaN but the revolution count (0): a design that did not run.
/// An invalid design's row: no metric at all, revolutions included.
fn nan_row(row: &[f64]) -> bool {
    row.iter().all(|v| v.is_nan())
}

/// The stage changes a lockstep group lands in its lanes
/// (batch/landing.rs) give the scalar path's bits, and so do the lanes it
/// leaves to the scalar path: a landing to refine (a step long against
/// the motion) and a second crossing in one step (a free slide of 0.02 to
/// 0.09 rad between the stops, crossed within one step).
#[test]
fn crossings_landed_in_the_lanes_are_the_scalar_paths() {
    use islider_core::batch::landing::counts_here;
    // the batch on a one-thread pool of this test's own: its thread's
    // counts are this test's alone (other tests run beside it)
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let mut designs = Vec::new();
    for e in [0.155, 0.158, 0.159] {
        for ms in [0.3, 0.5, 0.7] {
            for k in [50.0, 150.0] {
                designs.push(Params {
                    e,
                    ms,
                    k,
                    ..Params::default()
                });
            }
        }
    }
    let before = pool.install(counts_here);
    for dt in [1e-3, 4e-3] {
        let s = RunSpec {
            opts: RunOptions {
                t_end: 1.0,
                dt,
                ..spec().opts
            },
            ..spec()
        };
        let (out, status) = pool.install(|| run(&designs, &s));
        for (i, p) in designs.iter().enumerate() {
            let (st, m) = s.run_design(p);
            assert_eq!(status[i], st, "dt {dt} design {i}");
            assert_eq!(
                bits(&out[i * N_METRICS..(i + 1) * N_METRICS]),
                bits(&m.to_array()),
                "dt {dt} design {i}"
            );
        }
    }
    let after = pool.install(counts_here);
    let d: Vec<u64> = (0..5).map(|j| after[j] - before[j]).collect();
    println!("landed in the lanes, continued, refined, scalar alone, packed: {d:?}");
    assert!(d[0] > 0 && d[1] > 0 && d[2] > 0, "{d:?}");
    // landings both in packs of PACK lanes and in the group's width, where
    // the group is wider than a pack (not the portable kernel's 4 lanes)
    if islider_core::batch::isa::Isa::current().lanes() > islider_core::batch::landing::PACK {
        assert!(d[4] > 0 && d[0] + d[2] > d[4], "{d:?}");
    }
}
