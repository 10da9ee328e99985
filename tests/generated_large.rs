//! The macro on large arms (recursive programs; the 12-joint chain's Coriolis matrix is
//! big enough for the generated code to keep its temporaries in one array) against the
//! same programs interpreted as tapes by a run-time model.

#![cfg(feature = "symbolic")]

use robot_sim::nalgebra::SVector;
use robot_sim::runtime_model::RuntimeModel;
use robot_sim::symbolic::model::Model;
use robot_sim::{Dynamics, Kinematics};

#[robot_sim::model("examples/models/chain12.toml")]
struct Chain12;

#[robot_sim::model("examples/models/panda.toml", folded)]
struct PandaFolded;

fn xorshift(s: &mut u64) -> f64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    (*s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

fn close(a: &[f64], b: &[f64], what: &str) {
    let scale = b.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-12 * scale,
            "{what}[{k}]: generated {x}, tape {y}"
        );
    }
}

fn compare<const N: usize>(generated: &(impl Dynamics<N> + Kinematics<N>), file: &str) {
    let src = std::fs::read_to_string(file).unwrap();
    let model = Model::parse(&src, file).unwrap().model;
    let tape = RuntimeModel::<N>::new(&model).unwrap();
    let mut seed = 0x1234_5678_9abc_def1u64;
    for _ in 0..50 {
        let mut v = || SVector::<f64, N>::from_fn(|_, _| xorshift(&mut seed) * 2.0);
        let (q, qd, u) = (v(), v(), v());
        close(
            generated.mass_matrix(&q).as_slice(),
            tape.mass_matrix(&q).as_slice(),
            "M",
        );
        close(
            generated.coriolis_matrix(&q, &qd).as_slice(),
            tape.coriolis_matrix(&q, &qd).as_slice(),
            "C",
        );
        close(
            generated.other_effects(&q, &qd).as_slice(),
            tape.other_effects(&q, &qd).as_slice(),
            "V",
        );
        close(
            generated.gravity(&q).as_slice(),
            tape.gravity(&q).as_slice(),
            "g",
        );
        close(
            generated.inverse_dynamics(&q, &qd, &u).as_slice(),
            tape.inverse_dynamics(&q, &qd, &u).as_slice(),
            "id",
        );
        close(
            generated.forward_dynamics(&q, &qd, &u).unwrap().as_slice(),
            tape.forward_dynamics(&q, &qd, &u).unwrap().as_slice(),
            "fd",
        );
        close(
            generated.jacobian(&q).as_slice(),
            tape.jacobian(&q).as_slice(),
            "J",
        );
        close(
            &[
                generated.kinetic_energy(&q, &qd),
                generated.potential_energy(&q),
            ],
            &[tape.kinetic_energy(&q, &qd), tape.potential_energy(&q)],
            "energies",
        );
        let (r, p) = generated.end_effector_pose(&q);
        let (rt, pt) = tape.end_effector_pose(&q);
        close(r.as_slice(), rt.as_slice(), "ee rotation");
        close(p.as_slice(), pt.as_slice(), "ee position");
    }
}

#[test]
fn chain12_under_the_macro_equals_its_tapes() {
    compare(&Chain12::default(), "examples/models/chain12.toml");
}

#[test]
fn folded_panda_under_the_macro_equals_its_tapes() {
    compare(&PandaFolded, "examples/models/panda.toml");
}

#[test]
fn the_large_programs_keep_their_temporaries_in_an_array() {
    use robot_sim::symbolic::codegen::expand::ExpandOptions;
    use robot_sim::symbolic::codegen::{ItemInfo, expand_model};
    let src = std::fs::read_to_string("examples/models/chain12.toml").unwrap();
    let model = Model::parse(&src, "chain12.toml").unwrap().model;
    let item = ItemInfo {
        attrs: Default::default(),
        vis: Default::default(),
        ident: proc_macro2::Ident::new("Arm", proc_macro2::Span::call_site()),
    };
    let opts = ExpandOptions {
        folded: None,
        shown_path: "chain12.toml".into(),
        include_path: "chain12.toml".into(),
        strategy: Default::default(),
    };
    let code = expand_model(&model, &item, &opts).unwrap().to_string();
    assert!(code.contains("let mut tmp = ["), "array mode not used");
}
