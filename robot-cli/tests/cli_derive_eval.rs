//! The `derive` and `eval` subcommands, run as a user runs them.

mod common;

use common::robot_sim;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde_json::Value;

fn eval_json(args: &[&str]) -> Value {
    let (code, out, err) = robot_sim(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).expect("eval prints JSON")
}

/// `robot-sim eval MODEL --q .. --qd ..` at one state.
fn eval_at(model: &str, q: &[f64], qd: &[f64]) -> Value {
    let join = |v: &[f64]| {
        v.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    eval_json(&["eval", model, "--q", &join(q), "--qd", &join(qd)])
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn xorshift(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 6.0 - 3.0
    }
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn derive_prints_the_lecture_terms() {
    let (code, out, err) = robot_sim(&["derive", "models/planar_2r.toml"]);
    assert_eq!(code, 0, "{err}");
    for line in [
        "M11 = m1 a1^2 + m2 a1^2 + m2 a2^2 + 2 m2 a1 a2 C2",
        "M12 = m2 a2^2 + m2 a1 a2 C2",
        "M22 = m2 a2^2",
        "V1 = -2 m2 a1 a2 S2 qd1 qd2 - m2 a1 a2 S2 qd2^2",
        "V2 = m2 a1 a2 S2 qd1^2",
        "g1 = m1 a1 g C1 + m2 a1 g C1 + m2 a2 g C12",
        "g2 = m2 a2 g C12",
        "F1 = b1 qd1 + c1 sign(qd1)",
    ] {
        assert!(out.contains(line), "missing `{line}` in\n{out}");
    }
    let (code, latex, _) = robot_sim(&["derive", "models/planar_2r.toml", "--format", "latex"]);
    assert_eq!(code, 0);
    assert!(
        latex.contains("\\begin{align*}") && latex.contains("M_{22} &= m_{2} a_{2}^{2}"),
        "{latex}"
    );
    let (code, json, _) = robot_sim(&["derive", "models/planar_2r.toml", "--format", "json"]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["M"][1][1], "m2*a2^2");
    assert_eq!(v["g"][1], "m2*a2*g*cos(q1 + q2)");
    assert_eq!(v["dof"], 2);
}

/// The lecture's (5)-(8), in f64.
fn lecture(p: &[f64; 9], q: &[f64], qd: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let [m1, m2, a1, a2, g, b1, b2, c1, c2] = *p;
    let (c2_, s2) = (q[1].cos(), q[1].sin());
    let (c1_, c12) = (q[0].cos(), (q[0] + q[1]).cos());
    let sign = |x: f64| {
        if x > 0.0 {
            1.0
        } else if x < 0.0 {
            -1.0
        } else {
            0.0
        }
    };
    let m = vec![
        m1 * a1 * a1 + m2 * a1 * a1 + m2 * a2 * a2 + 2.0 * m2 * a1 * a2 * c2_,
        m2 * a2 * a2 + m2 * a1 * a2 * c2_,
        m2 * a2 * a2 + m2 * a1 * a2 * c2_,
        m2 * a2 * a2,
    ];
    let v = vec![
        -m2 * a1 * a2 * s2 * qd[1] * qd[1] - 2.0 * m2 * a1 * a2 * s2 * qd[0] * qd[1],
        m2 * a1 * a2 * s2 * qd[0] * qd[0],
    ];
    let gv = vec![
        g * ((m1 * a1 + m2 * a1) * c1_ + m2 * a2 * c12),
        g * m2 * a2 * c12,
    ];
    let f = vec![b1 * qd[0] + c1 * sign(qd[0]), b2 * qd[1] + c2 * sign(qd[1])];
    (m, v, gv, f)
}

#[test]
fn eval_agrees_with_the_lecture_formulas() {
    let defaults = [2.0, 1.0, 0.5, 0.4, 9.81, 0.5, 0.5, 0.5, 0.5];
    let names = ["m1", "m2", "a1", "a2", "g", "b1", "b2", "c1", "c2"];
    let mut rnd = xorshift(0x9e3779b97f4a7c15);
    for case in 0..12 {
        let mut p = defaults;
        let mut sets = Vec::new();
        if case % 2 == 1 {
            for (i, v) in p.iter_mut().enumerate() {
                *v = (rnd().abs() + 0.1 * (i as f64 + 1.0)) * if i == 4 { 5.0 } else { 1.0 };
                sets.push(format!("{}={}", names[i], v));
            }
        }
        let q = [rnd(), rnd()];
        let qd = if case == 2 {
            [0.0, 0.0]
        } else {
            [rnd(), rnd()]
        };
        let tau = [rnd(), rnd()];
        let (qs, qds, taus) = (
            format!("{},{}", q[0], q[1]),
            format!("{},{}", qd[0], qd[1]),
            format!("{},{}", tau[0], tau[1]),
        );
        let mut args = vec![
            "eval",
            "models/planar_2r.toml",
            "--q",
            &qs,
            "--qd",
            &qds,
            "--tau",
            &taus,
        ];
        for s in &sets {
            args.push("--set");
            args.push(s);
        }
        let out = eval_json(&args);
        let (m, v, g, f) = lecture(&p, &q, &qd);
        for (i, mij) in m.iter().enumerate() {
            close(
                out["M"][i / 2][i % 2].as_f64().unwrap(),
                *mij,
                &format!("M case {case}"),
            );
        }
        for (key, want) in [("V", &v), ("g", &g), ("F", &f)] {
            for (a, b) in vec_of(&out[key]).iter().zip(want.iter()) {
                close(*a, *b, &format!("{key} case {case}"));
            }
        }
        // Forward dynamics of the lecture, (2), by an explicit 2x2 inverse.
        let det = m[0] * m[3] - m[1] * m[2];
        let r = [tau[0] - v[0] - f[0] - g[0], tau[1] - v[1] - f[1] - g[1]];
        let qdd = [
            (m[3] * r[0] - m[1] * r[1]) / det,
            (-m[2] * r[0] + m[0] * r[1]) / det,
        ];
        let got = vec_of(&out["qdd"]);
        close(got[0], qdd[0], "qdd1");
        close(got[1], qdd[1], "qdd2");
        // T = 1/2 qd^T M qd, P = g (m1 y1 + m2 y2)
        let t = 0.5 * (m[0] * qd[0] * qd[0] + 2.0 * m[1] * qd[0] * qd[1] + m[3] * qd[1] * qd[1]);
        let y1 = p[2] * q[0].sin();
        let y2 = y1 + p[3] * (q[0] + q[1]).sin();
        close(out["kinetic_energy"].as_f64().unwrap(), t, "T");
        close(
            out["potential_energy"].as_f64().unwrap(),
            p[4] * (p[0] * y1 + p[1] * y2),
            "P",
        );
    }
}

#[test]
fn eval_inverse_dynamics_and_negative_values() {
    let out = eval_json(&[
        "eval",
        "models/planar_2r.toml",
        "--q",
        "-0.5,1.2",
        "--qd",
        "-1,0.5",
        "--qdd",
        "0.3,-0.2",
    ]);
    let p = [2.0, 1.0, 0.5, 0.4, 9.81, 0.5, 0.5, 0.5, 0.5];
    let (m, v, g, f) = lecture(&p, &[-0.5, 1.2], &[-1.0, 0.5]);
    let tau = vec_of(&out["tau"]);
    close(tau[0], m[0] * 0.3 - m[1] * 0.2 + v[0] + g[0] + f[0], "tau1");
    close(tau[1], m[2] * 0.3 - m[3] * 0.2 + v[1] + g[1] + f[1], "tau2");
    assert!(out.get("qdd").is_none());
}

#[test]
fn eval_bad_input_is_a_clear_error() {
    let m = "models/planar_2r.toml";
    for (args, phrase) in [
        (
            vec!["eval", m, "--q", "0.1", "--qd", "0,0"],
            "--q: expected 2",
        ),
        (vec!["eval", m, "--q", "0.1,abc", "--qd", "0,0"], "--q[2]"),
        (
            vec!["eval", m, "--q", "0,0", "--qd", "0,0", "--set", "m9=1"],
            "unknown parameter `m9`",
        ),
        (
            vec!["eval", m, "--q", "0,0", "--qd", "0,0", "--set", "m1"],
            "expected name=value",
        ),
        (
            vec!["eval", "models/nope.toml", "--q", "0,0", "--qd", "0,0"],
            "cannot read model file",
        ),
        (
            vec![
                "eval", m, "--q", "0,0", "--qd", "0,0", "--set", "m1=0", "--set", "m2=0", "--tau",
                "0,0",
            ],
            "not positive definite",
        ),
    ] {
        let (code, out, err) = robot_sim(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains(phrase), "{args:?}: `{err}` lacks `{phrase}`");
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.is_empty());
    }
}

/// A numeric recursive Newton-Euler for standard-DH revolute arms, in f64 with nalgebra,
/// written independently of the symbolic core: the check for spatial arms.
struct NumLink {
    a: f64,
    alpha: f64,
    d: f64,
    m: f64,
    com: Vector3<f64>,
    inertia: Matrix3<f64>,
}

fn rnea(links: &[NumLink], q: &[f64], qd: &[f64], qdd: &[f64], grav: Vector3<f64>) -> Vec<f64> {
    let n = links.len();
    let z = Vector3::z();
    let (mut w, mut dw, mut a) = (Vector3::zeros(), Vector3::zeros(), -grav);
    let mut rots = Vec::new();
    let mut ps = Vec::new();
    let mut ff = Vec::new();
    let mut nn = Vec::new();
    for i in 0..n {
        let l = &links[i];
        let (ct, st, ca, sa) = (q[i].cos(), q[i].sin(), l.alpha.cos(), l.alpha.sin());
        let r = Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca);
        let p = Vector3::new(l.a, l.d * sa, l.d * ca); // origin i in frame i coordinates
        let rt = r.transpose();
        let w_new = rt * (w + z * qd[i]);
        dw = rt * (dw + z * qdd[i] + w.cross(&(z * qd[i])));
        w = w_new;
        a = rt * a + dw.cross(&p) + w.cross(&w.cross(&p));
        let ac = a + dw.cross(&l.com) + w.cross(&w.cross(&l.com));
        ff.push(l.m * ac);
        nn.push(l.inertia * dw + w.cross(&(l.inertia * w)));
        rots.push(r);
        ps.push(p);
    }
    let mut tau = vec![0.0; n];
    let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
    for i in (0..n).rev() {
        let (fc, mc) = if i + 1 < n {
            (rots[i + 1] * f, rots[i + 1] * m)
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        let f_i = ff[i] + fc;
        let m_i = nn[i] + mc + (ps[i] + links[i].com).cross(&ff[i]) + ps[i].cross(&fc);
        tau[i] = m_i.dot(&(rots[i].transpose() * z));
        f = f_i;
        m = m_i;
    }
    tau
}

fn puma_links() -> Vec<NumLink> {
    let h = std::f64::consts::FRAC_PI_2;
    let sym = |xx: f64, xy: f64, xz: f64, yy: f64, yz: f64, zz: f64| {
        Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    };
    vec![
        NumLink {
            a: 0.0,
            alpha: h,
            d: 0.0,
            m: 0.0,
            com: Vector3::zeros(),
            inertia: sym(0.0, 0.0, 0.0, 0.35, 0.0, 0.0),
        },
        NumLink {
            a: 0.4318,
            alpha: 0.0,
            d: 0.0,
            m: 17.4,
            com: Vector3::new(-0.3638, 0.006, 0.2275),
            inertia: sym(0.13, 0.0012, -0.0031, 0.524, 0.0007, 0.539),
        },
        NumLink {
            a: 0.0203,
            alpha: -h,
            d: 0.15005,
            m: 4.8,
            com: Vector3::new(-0.0203, -0.0141, 0.070),
            inertia: sym(0.066, 0.0004, 0.0009, 0.086, -0.0006, 0.0125),
        },
        NumLink {
            a: 0.0,
            alpha: h,
            d: 0.4318,
            m: 0.82,
            com: Vector3::new(0.0, 0.019, 0.0),
            inertia: sym(1.8e-3, 1e-5, 2e-5, 1.3e-3, -1e-5, 1.8e-3),
        },
        NumLink {
            a: 0.0,
            alpha: -h,
            d: 0.0,
            m: 0.34,
            com: Vector3::zeros(),
            inertia: sym(0.3e-3, 1e-6, 0.0, 0.4e-3, 2e-6, 0.3e-3),
        },
        NumLink {
            a: 0.0,
            alpha: 0.0,
            d: 0.0,
            m: 0.09,
            com: Vector3::new(0.0, 0.0, 0.032),
            inertia: sym(0.15e-3, 0.0, 1e-6, 0.15e-3, 0.0, 0.04e-3),
        },
    ]
}

#[test]
fn eval_of_a_spatial_six_joint_arm_matches_numeric_newton_euler() {
    let links = puma_links();
    let grav = Vector3::new(0.0, 0.0, -9.81);
    let mut rnd = xorshift(42);
    for _ in 0..3 {
        let q: Vec<f64> = (0..6).map(|_| rnd()).collect();
        let qd: Vec<f64> = (0..6).map(|_| rnd()).collect();
        let out = eval_at("examples/models/puma560.toml", &q, &qd);
        let zero = vec![0.0; 6];
        let g = rnea(&links, &q, &zero, &zero, grav);
        let v = rnea(&links, &q, &qd, &zero, Vector3::zeros());
        let mut m = DMatrix::zeros(6, 6);
        for j in 0..6 {
            let mut e = zero.clone();
            e[j] = 1.0;
            m.set_column(
                j,
                &DVector::from_vec(rnea(&links, &q, &zero, &e, Vector3::zeros())),
            );
        }
        for i in 0..6 {
            close(vec_of(&out["g"])[i], g[i], "puma g");
            close(vec_of(&out["V"])[i], v[i], "puma V");
            for j in 0..6 {
                close(out["M"][i][j].as_f64().unwrap(), m[(i, j)], "puma M");
            }
        }
    }
}

/// One link of a modified-DH (Craig) revolute arm, for a base-frame numeric recursion.
struct CraigLink {
    alpha: f64,
    a: f64,
    d: f64,
    m: f64,
    com: Vector3<f64>,
    inertia: Matrix3<f64>,
}

/// Joint torques by a base-frame Newton-Euler recursion over points (another formulation
/// than the symbolic core's body-frame one): each joint's axis is z of its own frame, which
/// passes through that frame's origin (Craig's convention).
fn rnea_craig(
    links: &[CraigLink],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    grav: Vector3<f64>,
) -> Vec<f64> {
    let n = links.len();
    let (mut r, mut o) = (Matrix3::identity(), Vector3::zeros());
    let mut axes = Vec::new();
    let mut points = Vec::new();
    let mut coms = Vec::new();
    let mut inertias = Vec::new();
    for (i, l) in links.iter().enumerate() {
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), l.alpha).into_inner();
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), q[i]).into_inner();
        o += r * (rx * Vector3::new(l.a, 0.0, 0.0) + rx * Vector3::new(0.0, 0.0, l.d));
        r = r * rx * rz;
        axes.push(r * Vector3::z());
        points.push(o);
        coms.push(o + r * l.com);
        inertias.push(r * l.inertia * r.transpose());
    }
    // Outward: angular motion, and the acceleration of each link's centre of mass.
    let (mut w, mut dw) = (Vector3::zeros(), Vector3::zeros());
    let (mut prev_c, mut prev_a) = (Vector3::zeros(), -grav);
    let mut acc = Vec::new();
    let mut ws = Vec::new();
    let mut dws = Vec::new();
    for i in 0..n {
        let p = points[i];
        // The axis point moves with link i-1.
        let a_p = prev_a + dw.cross(&(p - prev_c)) + w.cross(&w.cross(&(p - prev_c)));
        let w_new = w + axes[i] * qd[i];
        dw = dw + axes[i] * qdd[i] + w.cross(&(axes[i] * qd[i]));
        w = w_new;
        let c = coms[i];
        let a_c = a_p + dw.cross(&(c - p)) + w.cross(&w.cross(&(c - p)));
        acc.push(a_c);
        ws.push(w);
        dws.push(dw);
        prev_c = c;
        prev_a = a_c;
    }
    // Inward: force on link i and moment about its joint point.
    let mut tau = vec![0.0; n];
    let (mut f_next, mut n_next) = (Vector3::zeros(), Vector3::zeros());
    for i in (0..n).rev() {
        let f = links[i].m * acc[i] + f_next;
        let mut mom = inertias[i] * dws[i]
            + ws[i].cross(&(inertias[i] * ws[i]))
            + (coms[i] - points[i]).cross(&(links[i].m * acc[i]))
            + n_next;
        if i + 1 < n {
            mom += (points[i + 1] - points[i]).cross(&f_next);
        }
        tau[i] = mom.dot(&axes[i]);
        f_next = f;
        n_next = mom;
    }
    tau
}

#[test]
fn eval_of_a_seven_joint_modified_dh_arm_matches_a_base_frame_recursion() {
    let h = std::f64::consts::FRAC_PI_2;
    let sym = |xx: f64, xy: f64, xz: f64, yy: f64, yz: f64, zz: f64| {
        Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    };
    let l = |alpha: f64, a: f64, d: f64, m: f64, c: [f64; 3], i: Matrix3<f64>| CraigLink {
        alpha,
        a,
        d,
        m,
        com: Vector3::from(c),
        inertia: i,
    };
    let links = [
        l(
            0.0,
            0.0,
            0.333,
            4.970684,
            [0.003875, 0.002081, -0.04762],
            sym(0.70337, -0.000139, 0.006772, 0.70661, 0.019169, 0.009117),
        ),
        l(
            -h,
            0.0,
            0.0,
            0.646926,
            [-0.003141, -0.02872, 0.003495],
            sym(0.007962, -0.003925, 0.010254, 0.02811, 0.000704, 0.025995),
        ),
        l(
            h,
            0.0,
            0.316,
            3.228604,
            [0.027518, 0.039252, -0.066502],
            sym(0.037242, -0.004761, -0.011396, 0.036155, -0.012805, 0.01083),
        ),
        l(
            h,
            0.0825,
            0.0,
            3.587895,
            [-0.05317, 0.104419, 0.027454],
            sym(0.025853, 0.007796, -0.001332, 0.019552, 0.008641, 0.028323),
        ),
        l(
            -h,
            -0.0825,
            0.384,
            1.225946,
            [-0.011953, 0.041065, -0.038437],
            sym(0.035549, -0.002117, -0.004037, 0.029474, 0.000229, 0.008627),
        ),
        l(
            h,
            0.0,
            0.0,
            1.666555,
            [0.060149, -0.014117, -0.010517],
            sym(0.001964, 0.000109, -0.001158, 0.004354, 0.000341, 0.005433),
        ),
        l(
            h,
            0.088,
            0.0,
            0.735522,
            [0.010517, -0.004252, 0.061597],
            sym(
                0.012516, -0.000428, -0.001196, 0.010027, -0.000741, 0.004815,
            ),
        ),
    ];
    let mut rnd = xorshift(7);
    let q: Vec<f64> = (0..7).map(|_| rnd()).collect();
    let qd: Vec<f64> = (0..7).map(|_| rnd()).collect();
    let out = eval_at("examples/models/panda.toml", &q, &qd);
    let zero = vec![0.0; 7];
    let g = rnea_craig(&links, &q, &zero, &zero, Vector3::new(0.0, 0.0, -9.81));
    let v = rnea_craig(&links, &q, &qd, &zero, Vector3::zeros());
    for i in 0..7 {
        close(vec_of(&out["g"])[i], g[i], "panda g");
        close(vec_of(&out["V"])[i], v[i], "panda V");
        for j in 0..7 {
            let mut e = zero.clone();
            e[j] = 1.0;
            close(
                out["M"][i][j].as_f64().unwrap(),
                rnea_craig(&links, &q, &zero, &e, Vector3::zeros())[i],
                "panda M",
            );
        }
    }
}
