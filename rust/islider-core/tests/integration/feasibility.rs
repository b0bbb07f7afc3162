//! Feasibility (docs/model.md §3): every `Rule` reachable from
//! `Params::validate` and `Model::new` is broken on purpose and the error
//! must name the parameter (in `param` and in the message); and
//! `validate` agrees with the section 3 inequalities on random designs.

use crate::common::*;
use islider_core::model::params::FIELDS;
use islider_core::{Cylinder, Error, Mechanism, Model, Params, Rule};

#[track_caller]
fn expect(res: Result<(), Error>, param: &str, rule: Rule) {
    let e = res.expect_err("the design must be rejected");
    assert_eq!(e.rule, rule, "{e:?}");
    assert_eq!(e.param, param, "{e:?}");
    assert!(
        e.message.contains(param),
        "message {:?} does not name {param}",
        e.message
    );
    assert_eq!(e.to_string(), e.message);
    assert_ne!(e.rule.code(), 0);
}

fn with(f: impl FnOnce(&mut Params)) -> Params {
    let mut p = Params::default();
    f(&mut p);
    p
}

fn model(p: &Params, jm: f64) -> Result<(), Error> {
    Model::new(p, jm, Cylinder::Spring, Mechanism::Intermittent).map(|_| ())
}

#[test]
fn paper_design_is_feasible() {
    let p = Params::default();
    p.validate(true).unwrap();
    p.validate(false).unwrap();
    for cyl in [Cylinder::Pneumatic, Cylinder::Spring, Cylinder::Hooke] {
        for mech in [Mechanism::Intermittent, Mechanism::Conventional] {
            Model::new(&p, 0.0565, cyl, mech).unwrap();
        }
    }
}

#[test]
fn every_value_must_be_finite() {
    for (i, name) in FIELDS.iter().enumerate() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut p = Params::default();
            p.set_index(i, bad);
            expect(p.validate(true), name, Rule::NotFinite);
            expect(p.validate(false), name, Rule::NotFinite);
            expect(model(&p, 0.0565), name, Rule::NotFinite);
        }
    }
    expect(model(&Params::default(), f64::NAN), "jm", Rule::NotFinite);
}

#[test]
fn lengths_and_gear_ratio_must_be_positive() {
    for name in ["l1", "l2", "l3", "ls", "d", "e", "gr"] {
        for bad in [0.0, -0.01] {
            let mut p = Params::default();
            p.set_index(Params::field_index(name).unwrap(), bad);
            expect(p.validate(true), name, Rule::NotPositive);
            expect(p.validate(false), name, Rule::NotPositive);
        }
    }
}

#[test]
fn masses_friction_stiffness_must_be_nonnegative() {
    for name in ["m1", "m2", "m3", "m4", "ms", "mu", "k"] {
        let mut p = Params::default();
        let i = Params::field_index(name).unwrap();
        p.set_index(i, -1e-9);
        expect(p.validate(true), name, Rule::Negative);
        expect(p.validate(false), name, Rule::Negative);
        // zero is allowed
        p.set_index(i, 0.0);
        p.validate(true).unwrap();
    }
    expect(model(&Params::default(), -1.0), "jm", Rule::Negative);
    // jm = 0 is allowed
    model(&Params::default(), 0.0).unwrap();
}

#[test]
fn right_stop_unreached() {
    // d >= L = 0.18
    expect(
        with(|p| p.d = 0.18).validate(true),
        "d",
        Rule::RightStopUnreached,
    );
    expect(
        with(|p| p.d = 0.2).validate(true),
        "d",
        Rule::RightStopUnreached,
    );
    with(|p| p.d = 0.1799).validate(true).unwrap();
}

#[test]
fn right_stop_always_held() {
    // L >= 2 l1 + d: l1 = 0.01 gives 2 l1 + d = 0.18 = L
    expect(
        with(|p| p.l1 = 0.01).validate(true),
        "d",
        Rule::RightStopAlwaysHeld,
    );
    expect(
        with(|p| p.d = 0.04).validate(true),
        "d",
        Rule::RightStopAlwaysHeld,
    );
}

#[test]
fn left_stop_always_held() {
    // e >= L with d < L (so that rule is the one reported)
    expect(
        with(|p| p.e = 0.18).validate(true),
        "e",
        Rule::LeftStopAlwaysHeld,
    );
    expect(
        with(|p| p.e = 0.19).validate(true),
        "e",
        Rule::LeftStopAlwaysHeld,
    );
}

#[test]
fn left_stop_unreached() {
    // L >= 2 l1 + e: 0.18 >= 0.13 + e
    expect(
        with(|p| p.e = 0.05).validate(true),
        "e",
        Rule::LeftStopUnreached,
    );
    expect(
        with(|p| p.e = 0.04).validate(true),
        "e",
        Rule::LeftStopUnreached,
    );
    with(|p| p.e = 0.0501).validate(true).unwrap();
}

#[test]
fn stops_not_ordered() {
    expect(
        with(|p| p.e = 0.16).validate(true),
        "e",
        Rule::StopsNotOrdered,
    );
    expect(
        with(|p| p.e = 0.17).validate(true),
        "e",
        Rule::StopsNotOrdered,
    );
}

#[test]
fn cylinder_collapses() {
    // d <= l2 + l3 = 0.105, all other rules kept
    expect(
        with(|p| p.d = 0.105).validate(true),
        "d",
        Rule::CylinderCollapses,
    );
    expect(
        with(|p| p.d = 0.1).validate(true),
        "d",
        Rule::CylinderCollapses,
    );
    with(|p| p.d = 0.106).validate(true).unwrap();
}

#[test]
fn crank_too_long_for_the_conventional_mechanism() {
    // L = 0.18 <= l1; the stops do not matter for the conventional mechanism
    let p = with(|p| p.l1 = 0.18);
    expect(p.validate(false), "l1", Rule::CrankTooLong);
    expect(
        Model::new(&p, 0.0565, Cylinder::Spring, Mechanism::Conventional).map(|_| ()),
        "l1",
        Rule::CrankTooLong,
    );
    let q = with(|p| {
        p.l1 = 0.17;
        p.d = 0.5;
    });
    q.validate(false).unwrap();
    assert!(q.validate(true).is_err());
}

#[test]
fn reduced_mass_must_be_positive() {
    let p = with(|p| p.m1 = 0.0);
    p.validate(true).unwrap();
    expect(model(&p, 0.0), "m1", Rule::ReducedMassNotPositive);
    expect(
        Model::new(&p, 0.0, Cylinder::Pneumatic, Mechanism::Conventional).map(|_| ()),
        "m1",
        Rule::ReducedMassNotPositive,
    );
    model(&p, 0.01).unwrap();
}

/// `validate(true)` accepts exactly the designs that satisfy the
/// inequalities of docs/model.md §3, and `validate(false)` those with
/// L > l1 (and valid values).
#[test]
fn validate_agrees_with_model_md_on_random_designs() {
    let mut r = rng(21);
    let (mut ok, mut bad) = (0, 0);
    for _ in 0..20_000 {
        let p = random_params(&mut r);
        let want = model_feasible(&p);
        assert_eq!(
            p.validate(true).is_ok(),
            want,
            "{p:?}: {:?}",
            p.validate(true)
        );
        if want {
            ok += 1;
        } else {
            bad += 1;
        }
        assert_eq!(p.validate(false).is_ok(), p.l1 < big_l(&p), "{p:?}");
        if let Err(e) = p.validate(true) {
            assert!(e.message.contains(&e.param), "{e:?}");
            assert!(FIELDS.contains(&e.param.as_str()), "{e:?}");
        }
    }
    assert!(ok > 1000 && bad > 1000, "{ok} feasible, {bad} not");
}
