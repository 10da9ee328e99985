//! The closed form's cost, measured under a budget (codegen::budget): what the automatic
//! strategy derives and what it declines, exactly and deterministically, and that a
//! budgeted derivation gives the unbudgeted result.

use robot_symbolic::codegen::budget::{
    Basis, Budget, PROJECT_FROM, Product, closed_form_within, duration,
};
use robot_symbolic::codegen::{ChooseError, Strategy, choose, choose_within};
use robot_symbolic::derive::Arm;
use robot_symbolic::model::Model;
use robot_symbolic::{Equations, Method, ParamMode};

fn load(path: &str) -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path);
    Model::load_with(&path, None).unwrap().model
}

fn arm(path: &str) -> Arm {
    Arm::new(&load(path), &ParamMode::Symbolic).unwrap()
}

#[test]
fn a_budgeted_derivation_is_the_unbudgeted_one() {
    for path in ["models/planar_2r.toml", "models/planar_3r.toml"] {
        let arm = arm(path);
        for method in [Method::NewtonEuler, Method::Lagrange] {
            let cf =
                closed_form_within(&arm, method, Product::Equations, Some(Budget::AUTO)).unwrap();
            assert_eq!(cf.equations, Equations::from_arm(&arm, method), "{path}");
            assert!(cf.units > 0 && cf.units < 10_000, "{path}: {}", cf.units);
            assert!(cf.programs.is_none());
        }
    }
}

#[test]
fn auto_derives_the_closed_form_of_small_arms_and_keeps_where_it_wins() {
    // The planar arms: the closed form everywhere it has fewer operations (the lecture's
    // equations are these programs).
    let planar = choose(
        &load("models/planar_2r.toml"),
        &ParamMode::Symbolic,
        Strategy::Auto,
    )
    .unwrap();
    assert!(planar.declined.is_none());
    assert!(planar.closed_form.contains(&"coriolis_matrix"));
    assert!(planar.closed_form.contains(&"gravity"));
    // The UR5: the closed form's C (1,098 operations against 2,630) and g.
    let ur5 = choose(
        &load("examples/urdf/ur5_robot.urdf"),
        &ParamMode::Symbolic,
        Strategy::Auto,
    )
    .unwrap();
    assert!(ur5.declined.is_none());
    assert!(
        ur5.closed_form.contains(&"coriolis_matrix"),
        "{:?}",
        ur5.closed_form
    );
    // The PUMA 560 (six joints, four twists, full inertia tensors): derived (7.5e4 units),
    // then declined once its terms are counted (lowering them would cost 1.4e5 more), as
    // its closed form would win only g, by 39 operations: the recursion, as before.
    for mode in [ParamMode::Symbolic, ParamMode::Folded(Default::default())] {
        let puma = choose(&load("examples/models/puma560.toml"), &mode, Strategy::Auto).unwrap();
        let why = puma.declined.expect("declined");
        assert_eq!(why.basis, Basis::Counted, "{why}");
        assert!(puma.closed_form.is_empty());
    }
}

#[test]
fn auto_declines_what_would_not_pay_before_deriving_much_of_it() {
    // Spatial arms of 7 to 20 joints: declined on the projection from a few joints, having
    // spent a small part of the budget.
    for path in [
        "examples/models/panda.toml",
        "examples/urdf/xarm7.urdf",
        "examples/models/chain12.toml",
        "examples/models/chain20.toml",
    ] {
        let choice = choose(&load(path), &ParamMode::Symbolic, Strategy::Auto).unwrap();
        let why = choice.declined.expect(path);
        assert!(
            choice.equations.is_none() && choice.closed_form.is_empty(),
            "{path}"
        );
        assert!(
            matches!(why.basis, Basis::Projected { joints, .. } if joints <= 5),
            "{path}: {why}"
        );
        assert!(
            why.units > Budget::AUTO.units && why.spent < Budget::AUTO.units / 2,
            "{path}: {why:?}"
        );
        assert!(
            why.to_string()
                .contains("projected from the mass matrix of its first"),
            "{why}"
        );
    }
    // 5 and 6 joints of example-robot-data whose closed forms cost 0.5 to 1 s: declined
    // on the projection from all but their last joint, the SO-100's (constant angles
    // 1.57079 and -1.8 in its frames) from 5, the hextilt's from 4.
    for (path, from) in [
        ("tests/fixtures/urdf/so100.urdf", 5),
        ("tests/fixtures/urdf/hextilt_flying_arm_5.urdf", 4),
    ] {
        let choice = choose(&load(path), &ParamMode::Symbolic, Strategy::Auto).unwrap();
        let why = choice.declined.expect(path);
        assert!(
            matches!(why.basis, Basis::Projected { joints, .. } if joints == from),
            "{path}: {why}"
        );
        assert!(why.spent < Budget::AUTO.units / 2, "{path}: {why:?}");
    }
}

#[test]
fn a_closed_form_asked_for_is_refused_only_when_it_would_take_long() {
    // The xArm7's rolls of 1.5708 (not pi/2) are constant angles: five joints have 112,927
    // terms in M; all seven are refused from three, at once.
    let xarm = load("examples/urdf/xarm7.urdf");
    let err = choose_within(
        &xarm,
        &ParamMode::Symbolic,
        Strategy::ClosedForm,
        Some(Budget::EXPLICIT),
    )
    .unwrap_err();
    let ChooseError::TooLarge(why) = err else {
        panic!("{err}")
    };
    assert!(why.units > 10 * Budget::EXPLICIT.units, "{why}");
    assert!(why.spent < PROJECT_FROM * 10, "{why:?}");
    // The printed equations of the SO-100 and the hextilt are well within the limit.
    for path in [
        "tests/fixtures/urdf/so100.urdf",
        "tests/fixtures/urdf/hextilt_flying_arm_5.urdf",
    ] {
        let cf = closed_form_within(
            &arm(path),
            Method::NewtonEuler,
            Product::Equations,
            Some(Budget::EXPLICIT),
        );
        assert!(cf.is_ok(), "{path}: {:?}", cf.err());
    }
}

#[test]
fn the_budget_is_hard() {
    let arm = arm("examples/models/puma560.toml");
    let tiny = |units| Budget {
        units,
        margin: 1e12,
    };
    // Out of budget in the prefixes, in the whole derivation, or counting the lowering.
    let err = closed_form_within(
        &arm,
        Method::NewtonEuler,
        Product::Programs,
        Some(tiny(1_000)),
    )
    .unwrap_err();
    assert_eq!(err.basis, Basis::RanOut);
    assert!(err.spent > 1_000 && err.spent < 10_000, "{err:?}");
    let err = closed_form_within(
        &arm,
        Method::NewtonEuler,
        Product::Programs,
        Some(tiny(60_000)),
    )
    .unwrap_err();
    assert_eq!(err.basis, Basis::RanOut);
    let err = closed_form_within(
        &arm,
        Method::NewtonEuler,
        Product::Programs,
        Some(tiny(120_000)),
    )
    .unwrap_err();
    assert_eq!(err.basis, Basis::Counted, "{err}");
    assert!(err.units > 120_000 && err.spent <= 120_000, "{err:?}");
    // The same derivation for printing only fits.
    assert!(
        closed_form_within(
            &arm,
            Method::NewtonEuler,
            Product::Equations,
            Some(tiny(120_000))
        )
        .is_ok()
    );
}

#[test]
fn durations_read_as_durations() {
    assert_eq!(duration(150_000), "0.15 s");
    assert_eq!(duration(300_000), "0.3 s");
    assert_eq!(duration(2_740_000), "2.7 s");
    assert_eq!(duration(3_000), "<0.01 s");
    assert_eq!(duration(45_000_000), "45 s");
    assert_eq!(duration(600_000_000), "10 min");
    assert_eq!(duration(36_000_000_000), "10 h");
    assert_eq!(duration(864_000_000_000), "10 days");
    assert_eq!(duration(u64::MAX), "centuries");
}
