//! Checks of the numeric test oracle (tests/oracle): against the exact symbolic derivation
//! on small random arms, and for internal consistency (independent algorithms agreeing,
//! mechanical identities) on arms of up to 20 joints.

// The oracle is shared with other tests, one directory up.
mod internal;
#[path = "../oracle/mod.rs"]
mod oracle;

use internal::internal_checks;

use oracle::random_arm::{Rng, arb_arm, random_arm_toml, random_state};
use oracle::{
    NumArm, derivative, dot6, mat_vec, max_abs, rel_err, rel_err_mat, solve, spatial_inertia,
};
use proptest::prelude::*;
use robot_symbolic::expr::EvalContext;
use robot_symbolic::model::Model;
use robot_symbolic::{Equations, Expr, Method, ParamMode};
use std::collections::HashMap;

const CONVENTIONS: [&str; 2] = ["standard", "modified"];

/// Parses a model file that must load without errors or warnings.
fn parse(text: &str) -> Model {
    let loaded = Model::parse(text, "random.toml")
        .unwrap_or_else(|e| panic!("random model does not load: {e:?}\n{text}"));
    assert!(
        loaded.warnings.is_empty(),
        "random model loads with warnings: {:?}\n{text}",
        loaded.warnings
    );
    loaded.model
}

/// The largest error ratios seen, per quantity, to print at the end of a test.
#[derive(Default)]
struct Worst(Vec<(&'static str, f64)>);

impl Worst {
    fn see(&mut self, what: &'static str, ratio: f64) {
        match self.0.iter_mut().find(|(w, _)| *w == what) {
            Some((_, r)) => *r = r.max(ratio),
            None => self.0.push((what, ratio)),
        }
    }

    fn print(&self, title: &str) {
        println!("{title}:");
        for (what, r) in &self.0 {
            println!("  {what:<28} {r:.3e}");
        }
    }
}

/// Compares one oracle value with a symbolic entry: |got - want| <= tol * scale, scale the
/// larger of the entry's term magnitude and `norm` (the size of the whole quantity: the
/// oracle's rounding errors are relative to it, not to one entry that cancels to ~0).
#[allow(clippy::too_many_arguments)]
fn close_to_symbolic(
    worst: &mut Worst,
    what: &'static str,
    index: &str,
    got: f64,
    e: &Expr,
    ctx: &EvalContext,
    norm: f64,
    tol: f64,
    arm: &str,
) {
    let want = e.eval(ctx);
    let scale = e
        .magnitude(ctx)
        .max(want.abs())
        .max(norm)
        .max(f64::MIN_POSITIVE);
    let ratio = (got - want).abs() / scale;
    worst.see(what, ratio);
    assert!(
        ratio <= tol,
        "{what}{index}: oracle {got} != symbolic {want} (relative {ratio:.2e}) at q = {:?}, qd = {:?}\n{arm}",
        ctx.q,
        ctx.qd
    );
}

/// Parameter values scaled by 0.7..1.3 (the arm stays valid: masses stay positive, an
/// inertia written without parameters is unchanged).
fn perturbed(model: &Model, rng: &mut Rng) -> HashMap<String, f64> {
    model
        .parameters
        .iter()
        .map(|p| (p.name.clone(), p.value * rng.range(0.7, 1.3)))
        .collect()
}

#[test]
fn random_models_are_valid_varied_and_deterministic() {
    let mut alphas = HashMap::new();
    let (mut joints, mut prismatic, mut zero_a, mut gravities) = (0, 0, 0, HashMap::new());
    for seed in 0..60u64 {
        for n in 1..=8 {
            for dh in CONVENTIONS {
                for with_prismatic in [false, true] {
                    let text = random_arm_toml(seed, n, dh, with_prismatic);
                    assert_eq!(text, random_arm_toml(seed, n, dh, with_prismatic));
                    let model = parse(&text);
                    assert_eq!(model.joints.len(), n);
                    let kinds: Vec<bool> = model
                        .joints
                        .iter()
                        .map(|j| j.kind == robot_symbolic::model::JointKind::Prismatic)
                        .collect();
                    assert_eq!(kinds.contains(&true), with_prismatic, "{text}");
                    if with_prismatic {
                        prismatic += kinds.iter().filter(|k| **k).count();
                        joints += n;
                    }
                    for j in &model.joints {
                        let row = j.dh_row().expect("random arms are DH tables");
                        let key = match row.alpha.to_string().as_str() {
                            s @ ("0" | "pi/2" | "-pi/2" | "pi" | "tw") => s.to_owned(),
                            _ => "other".to_owned(),
                        };
                        *alphas.entry(key).or_insert(0) += 1;
                        zero_a += usize::from(row.a.is_zero_literal());
                    }
                    *gravities
                        .entry(format!("{:?}", model.gravity))
                        .or_insert(0usize) += 1;
                    // Every link: positive mass, positive definite M.
                    let arm = NumArm::from_model(&model, &HashMap::new());
                    assert!(arm.joints.iter().all(|j| j.mass > 0.0));
                    let (q, _, _) = random_state(seed, n);
                    let m = arm.mass_matrix(&q);
                    assert!(cholesky_ok(&m), "M not positive definite\n{text}");
                }
            }
        }
    }
    println!("alphas: {alphas:?}");
    println!("prismatic fraction: {prismatic}/{joints}, a = 0: {zero_a}");
    for key in ["0", "pi/2", "-pi/2", "pi", "tw", "other"] {
        assert!(alphas.get(key).copied().unwrap_or(0) > 20, "{alphas:?}");
    }
    let fraction = prismatic as f64 / joints as f64;
    assert!((0.3..0.5).contains(&fraction), "{fraction}");
    assert!(zero_a > 100);
    assert!(gravities.len() > 10, "{}", gravities.len());
}

fn cholesky_ok(m: &[Vec<f64>]) -> bool {
    let n = m.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = m[i][i] - s;
                if d <= 0.0 {
                    return false;
                }
                l[i][i] = d.sqrt();
            } else {
                l[i][j] = (m[i][j] - s) / l[j][j];
            }
        }
    }
    true
}

#[test]
fn oracle_matches_the_symbolic_derivation_on_small_arms() {
    let mut worst = Worst::default();
    let mut arms = 0;
    let mut rng = Rng::new(7);
    for n in 1..=5usize {
        for dh in CONVENTIONS {
            for with_prismatic in [false, true] {
                let seeds = match n {
                    1 | 2 => 0..5u64,
                    3 | 4 => 0..4,
                    _ => 0..1,
                };
                for seed in seeds {
                    let text = random_arm_toml(1000 + seed, n, dh, with_prismatic);
                    let model = parse(&text);
                    let eq = Equations::derive(&model, &ParamMode::Symbolic, Method::NewtonEuler)
                        .unwrap_or_else(|e| panic!("derivation: {e}\n{text}"));
                    assert_eq!(eq.dof(), n);
                    // Odd seeds: every parameter changed from its default.
                    let overrides = if seed % 2 == 1 {
                        perturbed(&model, &mut rng)
                    } else {
                        HashMap::new()
                    };
                    let arm = NumArm::from_model(&model, &overrides);
                    let (params, const_angles) = eq.symbols.values(&overrides).unwrap();
                    for state in 0..6u64 {
                        let (q, mut qd, _) = random_state(seed * 100 + state, n);
                        if state == 0 {
                            // Joints at rest: sign(0) = 0.
                            qd.iter_mut().for_each(|v| *v = 0.0);
                        }
                        let ctx = EvalContext {
                            params: params.clone(),
                            const_angles: const_angles.clone(),
                            q: q.clone(),
                            qd: qd.clone(),
                        };
                        compare_at_state(&mut worst, &arm, &eq, &ctx, &text);
                    }
                    arms += 1;
                }
            }
        }
    }
    worst.print(&format!("oracle vs symbolic, {arms} arms x 6 states"));
}

fn compare_at_state(
    worst: &mut Worst,
    arm: &NumArm,
    eq: &Equations,
    ctx: &EvalContext,
    text: &str,
) {
    const TOL: f64 = 1e-10;
    let n = arm.dof();
    let (q, qd) = (&ctx.q, &ctx.qd);
    let m = arm.mass_matrix(q);
    let c = arm.coriolis_matrix(q, qd);
    let v = arm.other_effects(q, qd);
    let g = arm.gravity(q);
    let f = arm.friction(qd);
    let p = arm.joint_positions(q);
    // Natural scales of each quantity at this state (entries may be exactly zero).
    let nm = m.iter().map(|r| max_abs(r)).fold(0.0, f64::max);
    let w = max_abs(qd).max(1.0);
    let (nc, nv) = (nm * w, nm * w * w);
    let reach = p.iter().map(|x| max_abs(x)).fold(0.1, f64::max);
    let total_mass: f64 = arm.joints.iter().map(|j| j.mass).sum();
    let ng = total_mass * max_abs(&arm.gravity) * reach;
    let nf = max_abs(&f).max(1.0);
    let np = reach;
    for i in 0..n {
        for j in 0..n {
            let idx = format!("[{i}][{j}]");
            close_to_symbolic(
                worst,
                "M",
                &idx,
                m[i][j],
                &eq.mass_matrix[i][j],
                ctx,
                nm,
                TOL,
                text,
            );
            close_to_symbolic(
                worst,
                "C",
                &idx,
                c[i][j],
                &eq.coriolis[i][j],
                ctx,
                nc,
                TOL,
                text,
            );
        }
        let idx = format!("[{i}]");
        close_to_symbolic(
            worst,
            "V",
            &idx,
            v[i],
            &eq.other_effects[i],
            ctx,
            nv,
            TOL,
            text,
        );
        close_to_symbolic(worst, "g", &idx, g[i], &eq.gravity[i], ctx, ng, TOL, text);
        close_to_symbolic(worst, "F", &idx, f[i], &eq.friction[i], ctx, nf, TOL, text);
        for (k, e) in eq.joint_positions[i].iter().enumerate() {
            close_to_symbolic(
                worst,
                "joint positions",
                &format!("[{i}][{k}]"),
                p[i][k],
                e,
                ctx,
                np,
                TOL,
                text,
            );
        }
    }
    let t = arm.kinetic_energy(q, qd);
    close_to_symbolic(
        worst,
        "kinetic energy",
        "",
        t,
        &eq.kinetic_energy,
        ctx,
        nm * max_abs(qd).powi(2),
        TOL,
        text,
    );
    let pe = arm.potential_energy(q);
    // P's rounding is relative to the sizes of the per-link terms.
    let pe_scale: f64 = arm
        .com_positions(q)
        .iter()
        .zip(&arm.joints)
        .map(|(c, j)| j.mass * max_abs(c) * max_abs(&arm.gravity))
        .sum();
    close_to_symbolic(
        worst,
        "potential energy",
        "",
        pe,
        &eq.potential_energy,
        ctx,
        pe_scale,
        TOL,
        text,
    );
}

#[test]
fn oracle_is_self_consistent_on_small_arms() {
    let mut worst = Worst::default();
    for n in 1..=6usize {
        for dh in CONVENTIONS {
            for with_prismatic in [false, true] {
                for seed in 0..5u64 {
                    let text = random_arm_toml(2000 + seed, n, dh, with_prismatic);
                    let arm = NumArm::from_model(&parse(&text), &HashMap::new());
                    internal_checks(&mut worst, &arm, seed, &text);
                }
            }
        }
    }
    worst.print("internal consistency, 1..=6 joints");
}

#[test]
fn oracle_is_self_consistent_on_long_arms() {
    let mut worst = Worst::default();
    for n in 7..=20usize {
        for dh in CONVENTIONS {
            for with_prismatic in [false, true] {
                let seed = 3000 + n as u64;
                let text = random_arm_toml(seed, n, dh, with_prismatic);
                let arm = NumArm::from_model(&parse(&text), &HashMap::new());
                internal_checks(&mut worst, &arm, seed, &text);
            }
        }
    }
    worst.print("internal consistency, 7..=20 joints");
}

#[test]
fn the_lecture_arm() {
    // docs/lecture.md (5)-(8) as in the README.
    let text = include_str!("../../../models/planar_2r.toml");
    let model = parse(text);
    let arm = NumArm::from_model(&model, &HashMap::new());
    let (m1, m2, a1, a2, g) = (2.0, 1.0, 0.5, 0.4, 9.81);
    let (q, qd): ([f64; 2], [f64; 2]) = ([0.7, -0.4], [1.3, -0.6]);
    let (c1, c2, s2, c12) = (q[0].cos(), q[1].cos(), q[1].sin(), (q[0] + q[1]).cos());
    let m = arm.mass_matrix(&q);
    let want_m = [
        [
            m1 * a1 * a1 + m2 * a1 * a1 + m2 * a2 * a2 + 2.0 * m2 * a1 * a2 * c2,
            m2 * a2 * a2 + m2 * a1 * a2 * c2,
        ],
        [m2 * a2 * a2 + m2 * a1 * a2 * c2, m2 * a2 * a2],
    ];
    let want_v = [
        -2.0 * m2 * a1 * a2 * s2 * qd[0] * qd[1] - m2 * a1 * a2 * s2 * qd[1] * qd[1],
        m2 * a1 * a2 * s2 * qd[0] * qd[0],
    ];
    let want_g = [
        m1 * a1 * g * c1 + m2 * a1 * g * c1 + m2 * a2 * g * c12,
        m2 * a2 * g * c12,
    ];
    let want_f = [0.5 * qd[0] + 0.5, 0.5 * qd[1] - 0.5];
    let v = arm.other_effects(&q, &qd);
    let gv = arm.gravity(&q);
    let f = arm.friction(&qd);
    for i in 0..2 {
        for j in 0..2 {
            assert!((m[i][j] - want_m[i][j]).abs() < 1e-13);
        }
        assert!((v[i] - want_v[i]).abs() < 1e-13, "{v:?} vs {want_v:?}");
        assert!((gv[i] - want_g[i]).abs() < 1e-13, "{gv:?} vs {want_g:?}");
        assert!((f[i] - want_f[i]).abs() < 1e-15);
    }
    assert_eq!(arm.friction(&[0.0, 0.0]), vec![0.0, 0.0]);
    // Stretched out along +x.
    let p = arm.joint_positions(&[0.0, 0.0]);
    assert_eq!(p, vec![[a1, 0.0, 0.0], [a1 + a2, 0.0, 0.0]]);
    // P = m g y, zero at the base.
    let pe = arm.potential_energy(&q);
    let want_pe = g * (m1 * a1 * q[0].sin() + m2 * (a1 * q[0].sin() + a2 * (q[0] + q[1]).sin()));
    assert!((pe - want_pe).abs() < 1e-13);
    // Overrides.
    let heavier = NumArm::from_model(&model, &HashMap::from([("m2".to_owned(), 3.0)]));
    let m = heavier.mass_matrix(&q);
    assert!((m[1][1] - 3.0 * a2 * a2).abs() < 1e-13);
}

#[test]
fn the_two_conventions_on_one_pendulum() {
    // A rod of length l about z: standard DH puts frame 1 at the tip (COM at -l/2 along x1),
    // modified DH at the joint (COM at +l/2 along x1) -- the same physical pendulum.
    let body = |dh: &str, com: &str| {
        format!(
            "name = \"p\"\ndh = \"{dh}\"\ngravity = [0, \"-g\", 0]\n[parameters]\ng = 9.81\n\
             [[joints]]\ntype = \"revolute\"\na = {a}\nalpha = 0\nd = 0\ntheta = 0\nmass = 2\n\
             com = [{com}, 0, 0]\ninertia = [[0.001, 0, 0], [0, 0.05, 0], [0, 0, 0.06]]\n",
            a = if dh == "standard" { "0.6" } else { "0" },
        )
    };
    let std_arm = NumArm::from_toml(&body("standard", "-0.3"), &HashMap::new());
    let mod_arm = NumArm::from_toml(&body("modified", "0.3"), &HashMap::new());
    for q in [-1.0, 0.2, 2.5] {
        let want_m = 0.06 + 2.0 * 0.3 * 0.3;
        let want_g = 2.0 * 9.81 * 0.3 * f64::cos(q);
        for arm in [&std_arm, &mod_arm] {
            assert!((arm.mass_matrix(&[q])[0][0] - want_m).abs() < 1e-14);
            assert!((arm.gravity(&[q])[0] - want_g).abs() < 1e-13);
            assert!(
                (arm.forward_dynamics(&[q], &[0.0], &[0.0])[0] + want_g / want_m).abs() < 1e-13
            );
        }
    }
    // A prismatic joint straight up: g = m g, independent of q.
    let slider = "name = \"s\"\ndh = \"modified\"\ngravity = [0, 0, -9.81]\n[[joints]]\n\
                  type = \"prismatic\"\na = 0\nalpha = 0\nd = 0\ntheta = 0\nmass = 1.5\n";
    let arm = NumArm::from_toml(slider, &HashMap::new());
    assert!((arm.gravity(&[0.3])[0] - 1.5 * 9.81).abs() < 1e-13);
    assert_eq!(arm.joint_positions(&[0.3]), vec![[0.0, 0.0, 0.3]]);
}

#[test]
fn spatial_inertia_about_the_origin() {
    // Kinetic energy of a body spinning about the origin equals the parallel-axis value.
    let c = [0.1, -0.2, 0.3];
    let ic = [
        [0.02, 0.001, 0.0],
        [0.001, 0.03, -0.002],
        [0.0, -0.002, 0.04],
    ];
    let inertia = spatial_inertia(1.7, c, &ic);
    let v = [0.3, -0.1, 0.5, 0.2, 0.4, -0.6];
    let iv: [f64; 6] = std::array::from_fn(|r| (0..6).map(|k| inertia[r][k] * v[k]).sum());
    let w = [v[0], v[1], v[2]];
    let vc = [
        v[3] + w[1] * c[2] - w[2] * c[1],
        v[4] + w[2] * c[0] - w[0] * c[2],
        v[5] + w[0] * c[1] - w[1] * c[0],
    ];
    let t_classical = 0.5 * 1.7 * (vc[0] * vc[0] + vc[1] * vc[1] + vc[2] * vc[2])
        + 0.5
            * (0..3)
                .map(|i| (0..3).map(|j| w[i] * ic[i][j] * w[j]).sum::<f64>())
                .sum::<f64>();
    assert!((0.5 * dot6(&v, &iv) - t_classical).abs() < 1e-15);
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn aba_inverts_rnea_on_arbitrary_arms(arm in arb_arm(1..=10)) {
        let num = NumArm::from_model(&parse(&arm.toml), &HashMap::new());
        prop_assert_eq!(num.dof(), arm.n);
        let (q, qd, qdd) = random_state(arm.seed, arm.n);
        let tau = num.inverse_dynamics(&q, &qd, &qdd);
        let back = num.forward_dynamics(&q, &qd, &tau);
        prop_assert!(rel_err(&back, &qdd, 1.0) < 1e-10, "{:?} vs {:?}", back, qdd);
    }
}
