//! A URDF and a DH table of the same arm give exactly the same equations of motion: the
//! canonical expressions of M, V, g and F compare structurally (parameters folded).
//!
//! The URDFs are written here from DH rows by a small independent generator: each link
//! frame is the DH frame turned by a signed permutation (so that joint axes lie along x, y
//! or z, with either sign), inertias and centres of mass rotated with it, rpy angles
//! written as the decimals URDF files use (1.5707963267948966).

use robot_symbolic::model::Model;
use robot_symbolic::{Equations, Method, ParamMode};
use std::collections::HashMap;
use std::fmt::Write as _;

type M3 = [[f64; 3]; 3];

fn derive(model: &Model) -> Equations {
    Equations::derive(
        model,
        &ParamMode::Folded(HashMap::new()),
        Method::NewtonEuler,
    )
    .unwrap_or_else(|e| panic!("{}: {e}", model.name))
}

fn assert_same(a: &Equations, b: &Equations, what: &str) {
    assert_eq!(a.mass_matrix, b.mass_matrix, "{what}: M");
    assert_eq!(a.other_effects, b.other_effects, "{what}: V");
    assert_eq!(a.gravity, b.gravity, "{what}: g");
    assert_eq!(a.friction, b.friction, "{what}: F");
}

fn repo(path: &str) -> String {
    format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_lecture_2r_as_a_urdf_is_the_lecture_2r() {
    let toml = Model::load(std::path::Path::new(&repo("models/planar_2r.toml")))
        .unwrap()
        .model;
    let path = repo("tests/fixtures/urdf/planar_2r.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let urdf = Model::parse_urdf(&text, &path, None).unwrap().model;
    assert_eq!(urdf.joints.len(), 2);
    assert_eq!(urdf.joints[0].name, "q1");
    assert_same(&derive(&toml), &derive(&urdf), "planar 2R");
    // And not by accident: another mass changes g.
    let mut heavier = urdf.clone();
    let mass = heavier
        .parameters
        .iter()
        .find(|p| p.name.ends_with("mass"))
        .unwrap()
        .name
        .clone();
    heavier.set_parameter(&mass, 3.0).unwrap();
    assert_ne!(derive(&toml).gravity, derive(&heavier).gravity);
}

fn mm(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..3).map(|k| a[r][k] * b[k][c]).sum()))
}

fn mv(a: &M3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| (0..3).map(|k| a[r][k] * v[k]).sum())
}

fn transpose(a: &M3) -> M3 {
    std::array::from_fn(|r| std::array::from_fn(|c| a[c][r]))
}

fn rot_x(t: f64) -> M3 {
    let (s, c) = t.sin_cos();
    // Multiples of pi/2 only: round away the 6e-17.
    let (s, c) = (s.round(), c.round());
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

/// The 24 rotations that are signed permutations, numbered.
fn signed_permutation(k: usize) -> M3 {
    let perms = [
        [0, 1, 2],
        [1, 2, 0],
        [2, 0, 1],
        [0, 2, 1],
        [2, 1, 0],
        [1, 0, 2],
    ];
    let p = perms[k % 6];
    let signs = [
        1.0,
        if k / 6 % 2 == 0 { 1.0 } else { -1.0 },
        if k / 12 % 2 == 0 { 1.0 } else { -1.0 },
    ];
    let mut m = [[0.0; 3]; 3];
    for (r, &c) in p.iter().enumerate() {
        m[r][c] = signs[r];
    }
    // Make it a rotation (determinant +1).
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if det < 0.0 {
        for c in 0..3 {
            m[0][c] = -m[0][c];
        }
    }
    m
}

/// URDF's roll, pitch, yaw of a rotation (R = Rz(yaw) Ry(pitch) Rx(roll)).
fn rpy(r: &M3) -> [f64; 3] {
    let cp = r[0][0].hypot(r[1][0]);
    if cp > 1e-9 {
        [
            r[2][1].atan2(r[2][2]),
            (-r[2][0]).atan2(cp),
            r[1][0].atan2(r[0][0]),
        ]
    } else {
        [(-r[1][2]).atan2(r[1][1]), (-r[2][0]).atan2(cp), 0.0]
    }
}

fn num(x: f64) -> String {
    // Signed permutations of decimals stay the same decimals.
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x}")
}

struct Row {
    a: f64,
    alpha: f64,
    d: f64,
    prismatic: bool,
    mass: f64,
    com: [f64; 3],
    inertia: M3,
}

/// A modified-DH model file of these rows (theta = 0).
fn dh_toml(rows: &[Row]) -> String {
    let mut s = "name = \"arm\"\ndh = \"modified\"\ngravity = [0, 0, -9.81]\n".to_owned();
    for r in rows {
        let inertia: Vec<String> = r
            .inertia
            .iter()
            .map(|row| format!("[{}]", row.map(num).join(", ")))
            .collect();
        let _ = write!(
            s,
            "[[joints]]\ntype = \"{}\"\na = {}\nalpha = \"{}*pi/2\"\nd = {}\ntheta = 0\nmass = {}\n\
             com = [{}]\ninertia = [{}]\nviscous = 0.1\ncoulomb = 0.05\n",
            if r.prismatic { "prismatic" } else { "revolute" },
            num(r.a),
            (r.alpha / std::f64::consts::FRAC_PI_2).round(),
            num(r.d),
            num(r.mass),
            r.com.map(num).join(", "),
            inertia.join(", ")
        );
    }
    s
}

/// The same arm as a URDF whose link frames are the DH frames turned by `q[i]`.
fn urdf(rows: &[Row], turns: &[M3]) -> String {
    let mut s = "<robot name=\"arm\">\n<link name=\"l0\"/>\n".to_owned();
    let mut prev = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for (i, (r, q)) in rows.iter().zip(turns).enumerate() {
        // DH frame i in DH frame i-1 (at q = 0): Rx(alpha) Tx(a) Tz(d).
        let rot = rot_x(r.alpha);
        let pos = mv(&rot, [r.a, 0.0, r.d]);
        // URDF link frame i = DH frame i turned by q; the parent's is DH frame i-1 by prev.
        let joint_rot = mm(&transpose(&prev), &mm(&rot, q));
        let xyz = mv(&transpose(&prev), pos);
        let axis = mv(&transpose(q), [0.0, 0.0, 1.0]);
        let com = mv(&transpose(q), r.com);
        let inertia = mm(&transpose(q), &mm(&r.inertia, q));
        let [ro, pi, ya] = rpy(&joint_rot);
        let _ = write!(
            s,
            "<link name=\"l{n}\"><inertial><origin xyz=\"{}\" rpy=\"0 0 0\"/><mass value=\"{}\"/>\
             <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/></inertial></link>\n\
             <joint name=\"j{n}\" type=\"{}\"><parent link=\"l{i}\"/><child link=\"l{n}\"/>\
             <origin xyz=\"{}\" rpy=\"{ro} {pi} {ya}\"/><axis xyz=\"{}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"2\"/>\
             <dynamics damping=\"0.1\" friction=\"0.05\"/></joint>\n",
            com.map(num).join(" "),
            num(r.mass),
            num(inertia[0][0]),
            num(inertia[0][1]),
            num(inertia[0][2]),
            num(inertia[1][1]),
            num(inertia[1][2]),
            num(inertia[2][2]),
            if r.prismatic { "prismatic" } else { "revolute" },
            xyz.map(num).join(" "),
            axis.map(num).join(" "),
            n = i + 1,
        );
        prev = *q;
    }
    s + "</robot>\n"
}

#[test]
fn urdf_axes_along_x_y_and_rpy_offsets_equal_the_dh_table() {
    let h = std::f64::consts::FRAC_PI_2;
    let rows = vec![
        Row {
            a: 0.0,
            alpha: 0.0,
            d: 0.3,
            prismatic: false,
            mass: 2.5,
            com: [0.0, -0.05, 0.1],
            inertia: [
                [0.02, 0.001, 0.0],
                [0.001, 0.03, -0.002],
                [0.0, -0.002, 0.01],
            ],
        },
        Row {
            a: 0.1,
            alpha: -h,
            d: 0.0,
            prismatic: false,
            mass: 1.5,
            com: [0.2, 0.0, 0.02],
            inertia: [[0.01, 0.0, 0.003], [0.0, 0.04, 0.0], [0.003, 0.0, 0.04]],
        },
        Row {
            a: 0.4,
            alpha: 0.0,
            d: 0.05,
            prismatic: true,
            mass: 0.8,
            com: [0.0, 0.01, 0.05],
            inertia: [[0.002, 0.0, 0.0], [0.0, 0.003, 0.0], [0.0, 0.0, 0.001]],
        },
        Row {
            a: 0.0,
            alpha: h,
            d: 0.2,
            prismatic: false,
            mass: 0.5,
            com: [0.0, 0.03, 0.0],
            inertia: [
                [0.001, 0.0, 0.0],
                [0.0, 0.001, 0.0002],
                [0.0, 0.0002, 0.002],
            ],
        },
    ];
    let dh = Model::parse(&dh_toml(&rows), "arm.toml").unwrap().model;
    let reference = derive(&dh);
    let mut axes_seen = std::collections::BTreeSet::new();
    for (k, choice) in [[4, 9, 17, 2], [0, 0, 0, 0], [13, 22, 7, 5]]
        .into_iter()
        .enumerate()
    {
        let turns: Vec<M3> = choice.iter().map(|&c| signed_permutation(c)).collect();
        let text = urdf(&rows, &turns);
        let loaded =
            Model::parse_urdf(&text, "arm.urdf", None).unwrap_or_else(|e| panic!("{e}\n{text}"));
        for j in &loaded.model.joints {
            if let robot_symbolic::model::Placement::Frame(f) = &j.placement {
                axes_seen.insert(
                    f.axis
                        .iter()
                        .map(|a| a.to_string())
                        .collect::<Vec<_>>()
                        .join(" "),
                );
            }
        }
        assert_same(
            &reference,
            &derive(&loaded.model),
            &format!("turns {k}\n{text}"),
        );
    }
    // The turns put the axes along x, y and z with both signs.
    assert!(axes_seen.len() >= 4, "{axes_seen:?}");
}
