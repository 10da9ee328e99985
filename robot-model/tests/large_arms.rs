//! Run-time models of arms beyond the closed form: padded into a size class, shared by
//! threads (the command line's tests of large arms: robot-cli's tests/large_arms.rs).

use robot_model::RuntimeModel;
use robot_runtime::nalgebra::SVector;
use robot_runtime::{Dynamics, FrictionModel, IntegratorKind, SimConfig, ZeroTorque, simulate};
use robot_symbolic::model::Model;
use std::path::PathBuf;

/// The repository root (this crate's parent), where examples/models is.
fn root() -> PathBuf {
    let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent()
        .expect("robot-model/ is in the repository")
        .to_path_buf()
}

#[test]
fn a_padded_runtime_model_runs_exactly_as_the_exact_one() {
    let src = std::fs::read_to_string(root().join("examples/models/puma560.toml")).unwrap();
    let model = Model::parse(&src, "puma560.toml").unwrap().model;
    let exact = RuntimeModel::<6>::new(&model).unwrap();
    let padded = RuntimeModel::<8>::padded(&model).unwrap();
    assert_eq!(padded.dof(), 6);
    let q0 = [0.1, -0.4, 0.3, 0.2, -0.1, 0.5];
    for kind in [IntegratorKind::Rk4, IntegratorKind::Rk45] {
        // rk45 and exact Coulomb friction do not mix (the PUMA has Coulomb friction).
        let friction = FrictionModel::Smooth {
            velocity_scale: 0.01,
        };
        let mut a = SimConfig::new(kind, 1e-3, 0.5, SVector::from(q0), SVector::zeros());
        a.friction = friction;
        let mut q8 = [0.0; 8];
        q8[..6].copy_from_slice(&q0);
        let mut b = SimConfig::new(kind, 1e-3, 0.5, SVector::from(q8), SVector::zeros());
        b.friction = friction;
        let ta = simulate(&exact, &ZeroTorque, &a).unwrap();
        let tb = simulate(&padded, &ZeroTorque, &b).unwrap();
        assert_eq!(ta.len(), tb.len());
        for (x, y) in ta.samples().iter().zip(tb.samples()) {
            assert_eq!(x.q.as_slice(), &y.q.as_slice()[..6], "{kind}");
            assert!(y.q.as_slice()[6..].iter().all(|&v| v == 0.0));
            assert_eq!(x.kinetic_energy, y.kinetic_energy);
        }
        assert_eq!(tb.dof(), 6);
        assert_eq!(tb.joint_names().len(), 6);
    }
}

#[test]
fn one_runtime_model_is_shared_by_threads() {
    fn sync<T: Sync + Send>(_: &T) {}
    let model = Model::load(&root().join("examples/models/panda.toml"))
        .unwrap()
        .model;
    let arm = RuntimeModel::<7>::new(&model).unwrap();
    sync(&arm);
    let state = |k: usize| -> (SVector<f64, 7>, SVector<f64, 7>) {
        (
            SVector::from_fn(|i, _| ((i + k) as f64 * 0.37).sin()),
            SVector::from_fn(|i, _| ((i * k) as f64 * 0.11).cos()),
        )
    };
    let alone: Vec<_> = (0..64)
        .map(|k| {
            let (q, qd) = state(k);
            (arm.mass_matrix(&q), arm.other_effects(&q, &qd))
        })
        .collect();
    // Four threads on the same model at once: every answer as computed alone, bit for bit.
    std::thread::scope(|s| {
        for t in 0..4 {
            let (arm, alone) = (&arm, &alone);
            s.spawn(move || {
                for round in 0..50 {
                    let k = (t * 17 + round) % 64;
                    let (q, qd) = state(k);
                    assert_eq!(arm.mass_matrix(&q), alone[k].0);
                    assert_eq!(arm.other_effects(&q, &qd), alone[k].1);
                }
            });
        }
    });
}
