//! Recursive Newton-Euler and Lagrange must agree exactly (structurally) on random arms,
//! and the derived terms must have the structure of a mechanical system.

use proptest::prelude::*;
use robot_symbolic::{
    Equations, Expr, Method, ParamMode, Rat,
    derive::{Arm, lagrange, newton_euler},
    expr::{EvalContext, Var},
    model::Model,
};

/// One random joint, as TOML.
#[derive(Clone, Debug)]
struct J {
    prismatic: bool,
    a: i32,
    d: i32,
    theta: i32,
    alpha: i32, // quarter turns: 0, 1 or -1
    mass: u32,
    com: [i32; 3],
    inertia: [u32; 3],
    off: [i32; 3],
}

fn joint(spatial: bool) -> impl Strategy<Value = J> {
    (
        any::<bool>(),
        -5..6i32,
        -5..6i32,
        -3..4i32,
        if spatial { -1..2i32 } else { 0..1i32 },
        1..6u32,
        [-3..4i32, -3..4i32, -3..4i32],
        [1..5u32, 1..5u32, 1..5u32],
        [-1..2i32, -1..2i32, -1..2i32],
    )
        .prop_map(
            |(prismatic, a, d, theta, alpha, mass, com, inertia, off)| J {
                prismatic,
                a,
                d,
                theta,
                alpha,
                mass,
                com,
                inertia,
                off,
            },
        )
}

fn toml(joints: &[J], spatial: bool, modified: bool) -> String {
    let mut s = format!(
        "name = \"random\"\ndh = \"{}\"\ngravity = {}\n[parameters]\ng = 9.81\n",
        if modified { "modified" } else { "standard" },
        if spatial {
            "[0.5, -1, \"-g\"]"
        } else {
            "[0, \"-g\", 0]"
        }
    );
    for (i, j) in joints.iter().enumerate() {
        let alpha = match j.alpha {
            1 => "\"pi/2\"",
            -1 => "\"-pi/2\"",
            _ => "0",
        };
        // Planar arms keep every joint axis along z, so only revolute joints and in-plane
        // geometry (d = 0) for them; spatial ones mix both kinds.
        let kind = if spatial && j.prismatic {
            "prismatic"
        } else {
            "revolute"
        };
        let d = if spatial { j.d as f64 / 10.0 } else { 0.0 };
        // Diagonal-dominant inertia: positive definite.
        let [ix, iy, iz] = j.inertia.map(|v| v as f64 / 100.0);
        let [xy, xz, yz] = j.off.map(|v| v as f64 / 1000.0);
        s += &format!(
            "[[joints]]\ntype = \"{kind}\"\na = {}\nalpha = {alpha}\nd = {d}\ntheta = {}\nmass = {}\ncom = [{}, {}, {}]\n\
             inertia = [[{ix}, {xy}, {xz}], [{xy}, {iy}, {yz}], [{xz}, {yz}, {iz}]]\nviscous = 0.{i}\n",
            j.a as f64 / 10.0,
            j.theta as f64 / 4.0,
            j.mass as f64 / 2.0,
            j.com[0] as f64 / 20.0,
            j.com[1] as f64 / 20.0,
            j.com[2] as f64 / 20.0,
        );
    }
    s
}

fn arm() -> impl Strategy<Value = (String, usize)> {
    prop_oneof![
        (prop::collection::vec(joint(false), 1..=5), any::<bool>())
            .prop_map(|(js, m)| (toml(&js, false, m), js.len())),
        (prop::collection::vec(joint(true), 1..=4), any::<bool>())
            .prop_map(|(js, m)| (toml(&js, true, m), js.len())),
    ]
}

fn arm_of(src: &str) -> Arm {
    let model = Model::parse(src, "random.toml")
        .unwrap_or_else(|e| panic!("{e}\n{src}"))
        .model;
    Arm::new(&model, &ParamMode::Folded(Default::default())).expect("lowering")
}

/// Small deterministic generator for states.
fn states(seed: u64, n: usize, count: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut x = seed | 1;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    };
    (0..count)
        .map(|_| {
            (
                (0..n).map(|_| next()).collect(),
                (0..n).map(|_| next()).collect(),
            )
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 120, ..ProptestConfig::default() })]

    #[test]
    fn newton_euler_equals_lagrange((src, n) in arm()) {
        // Both derivations in full: the recursion's own V pass against Euler-Lagrange.
        let arm = arm_of(&src);
        let ne = newton_euler::derive(&arm);
        let la = lagrange::derive(&arm);
        for i in 0..n {
            for j in 0..n {
                prop_assert_eq!(&ne.mass_matrix[i][j], &la.mass_matrix[i][j], "M{}{}\n{}", i + 1, j + 1, src);
                prop_assert_eq!(&ne.mass_matrix[i][j], &ne.mass_matrix[j][i], "M not symmetric\n{}", src);
            }
            prop_assert_eq!(&ne.other_effects[i], &la.other_effects[i], "V{}\n{}", i + 1, src);
            prop_assert_eq!(&ne.gravity[i], &la.gravity[i], "g{}\n{}", i + 1, src);
        }
        prop_assert_eq!(&ne.kinetic_energy, &la.kinetic_energy);
        prop_assert_eq!(&ne.potential_energy, &la.potential_energy);
    }

    #[test]
    fn mechanical_structure((src, n) in arm()) {
        let arm = arm_of(&src);
        let eq = Equations::from_arm(&arm, Method::NewtonEuler);
        let rnea_v = newton_euler::other_effects(&arm);
        let sym = &eq.symbols;
        for i in 0..n {
            // g = dP/dq
            prop_assert_eq!(&eq.gravity[i], &sym.diff_q(&eq.potential_energy, i));
            // V = C qd, with C from the Christoffel symbols and V from the recursion.
            let mut cqd = Expr::zero();
            for j in 0..n {
                cqd += &eq.coriolis[i][j].mul(&Expr::var(Var::Qd(j as u16)));
            }
            prop_assert_eq!(&rnea_v[i], &cqd);
            prop_assert_eq!(&eq.other_effects[i], &cqd);
            // dM/dt - 2 C is skew-symmetric
            for j in 0..n {
                let nij = &sym.time_derivative(&eq.mass_matrix[i][j]) - &eq.coriolis[i][j].scale(&Rat::int(2));
                let nji = &sym.time_derivative(&eq.mass_matrix[j][i]) - &eq.coriolis[j][i].scale(&Rat::int(2));
                prop_assert!((&nij + &nji).is_zero(), "N{}{} + N{}{} != 0", i + 1, j + 1, j + 1, i + 1);
            }
        }
        // M positive definite at random states (Cholesky succeeds), symmetric numerically.
        let (params, angles) = sym.values(&Default::default()).unwrap();
        for (q, qd) in states(n as u64 * 7919 + src.len() as u64, n, 5) {
            let ctx = EvalContext { params: params.clone(), const_angles: angles.clone(), q, qd };
            let m: Vec<Vec<f64>> = eq.mass_matrix.iter().map(|r| r.iter().map(|e| e.eval(&ctx)).collect()).collect();
            let mut l = vec![vec![0.0; n]; n];
            for i in 0..n {
                for j in 0..=i {
                    let s: f64 = m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
                    if i == j {
                        prop_assert!(s > 0.0, "M not positive definite at {:?}", ctx.q);
                        l[i][j] = s.sqrt();
                    } else {
                        l[i][j] = s / l[j][j];
                    }
                }
            }
        }
    }
}
