//! The lecture's equations (5) to (8), typed in by hand, against both derivations: every
//! term must be exactly equal (structural equality of canonical forms).

use robot_symbolic::{Equations, Expr, Method, Notation, ParamMode, Printer, model::Model};

fn derive(method: Method) -> Equations {
    let src = include_str!("../../models/planar_2r.toml");
    let model = Model::parse(src, "models/planar_2r.toml")
        .expect("lecture model loads")
        .model;
    Equations::derive(&model, &ParamMode::Symbolic, method).expect("derivation")
}

/// (5)-(8) of docs/lecture.md with L1 = a1, L2 = a2 and g = +9.81 along -y.
const LECTURE: [(&str, &str); 10] = [
    ("M11", "m1*a1^2 + m2*a1^2 + m2*a2^2 + 2*m2*a1*a2*cos(q2)"),
    ("M12", "m2*a2^2 + m2*a1*a2*cos(q2)"),
    ("M21", "m2*a2^2 + m2*a1*a2*cos(q2)"),
    ("M22", "m2*a2^2"),
    ("V1", "-m2*a1*a2*sin(q2)*qd2^2 - 2*m2*a1*a2*sin(q2)*qd1*qd2"),
    ("V2", "m2*a1*a2*sin(q2)*qd1^2"),
    ("g1", "g*((m1*a1 + m2*a1)*cos(q1) + m2*a2*cos(q1 + q2))"),
    ("g2", "g*m2*a2*cos(q1 + q2)"),
    ("F1", "b1*qd1 + c1*sign(qd1)"),
    ("F2", "b2*qd2 + c2*sign(qd2)"),
];

fn term<'a>(eq: &'a Equations, name: &str) -> &'a Expr {
    let idx = |c: u8| (c - b'1') as usize;
    let b = name.as_bytes();
    match b[0] {
        b'M' => &eq.mass_matrix[idx(b[1])][idx(b[2])],
        b'V' => &eq.other_effects[idx(b[1])],
        b'g' => &eq.gravity[idx(b[1])],
        b'F' => &eq.friction[idx(b[1])],
        _ => unreachable!("term names are M, V, g, F"),
    }
}

#[test]
fn every_lecture_term_is_exactly_equal() {
    for method in [Method::NewtonEuler, Method::Lagrange] {
        let eq = derive(method);
        let p = Printer::new(&eq.symbols, Notation::Text);
        for (name, text) in LECTURE {
            let expected = Expr::parse(text, &eq.symbols).expect("lecture term parses");
            let got = term(&eq, name);
            assert_eq!(
                got,
                &expected,
                "{method:?} {name}: derived {} but the lecture has {}",
                p.expr(got),
                p.expr(&expected)
            );
        }
    }
}

#[test]
fn a_wrong_term_is_caught() {
    // The comparison can fail: the wrong gravity sign of the lecture's first run is not equal.
    let eq = derive(Method::NewtonEuler);
    let wrong = Expr::parse("-g*m2*a2*cos(q1 + q2)", &eq.symbols).unwrap();
    assert_ne!(term(&eq, "g2"), &wrong);
    let swapped = Expr::parse("m2*a1*a2*sin(q2)*qd2^2", &eq.symbols).unwrap();
    assert_ne!(term(&eq, "V2"), &swapped);
}

#[test]
fn lecture_notation() {
    let eq = derive(Method::NewtonEuler);
    let p = Printer::new(&eq.symbols, Notation::Text);
    assert_eq!(
        p.expr(&eq.mass_matrix[0][0]),
        "m1 a1^2 + m2 a1^2 + m2 a2^2 + 2 m2 a1 a2 C2"
    );
    assert_eq!(p.expr(&eq.gravity[1]), "m2 a2 g C12");
    assert_eq!(p.expr(&eq.other_effects[1]), "m2 a1 a2 S2 qd1^2");
}

#[test]
fn code_notation_round_trips() {
    let eq = derive(Method::NewtonEuler);
    let p = Printer::new(&eq.symbols, Notation::Code);
    for e in eq
        .mass_matrix
        .iter()
        .flatten()
        .chain(&eq.other_effects)
        .chain(&eq.gravity)
        .chain(&eq.friction)
    {
        assert_eq!(&Expr::parse(&p.expr(e), &eq.symbols).unwrap(), e);
    }
    assert_eq!(
        Expr::parse(&p.expr(&eq.kinetic_energy), &eq.symbols).unwrap(),
        eq.kinetic_energy
    );
}
