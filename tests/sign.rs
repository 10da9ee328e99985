//! The two copies of MATLAB's `sign`: the runtime's (`robot_sim::sign`, which generated
//! code calls) and the symbolic core's (its tapes, which run-time derived models use, and
//! its constant folding). Neither crate can depend on the other, so this pins them
//! together, bit for bit: sign(0) = sign(-0) = +0, NaN stays the same NaN.

#![cfg(feature = "symbolic")]

use robot_sim::symbolic::expr::sign as symbolic_sign;

fn bits_agree(x: f64) {
    let (a, b) = (robot_sim::sign(x), symbolic_sign(x));
    assert_eq!(a.to_bits(), b.to_bits(), "sign({x:e}) [{:#x}]", x.to_bits());
}

#[test]
fn the_law() {
    for (x, want) in [
        (0.0, 0.0),
        (-0.0, 0.0),
        (2.5, 1.0),
        (-2.5, -1.0),
        (f64::MIN_POSITIVE / 4.0, 1.0),
        (-f64::MIN_POSITIVE / 4.0, -1.0),
        (f64::INFINITY, 1.0),
        (f64::NEG_INFINITY, -1.0),
    ] {
        for s in [robot_sim::sign(x), symbolic_sign(x)] {
            assert_eq!(s.to_bits(), f64::to_bits(want), "sign({x:e}) = {s:e}");
        }
    }
    for nan in [f64::NAN, -f64::NAN, f64::from_bits(0x7ff0_0000_0000_0001)] {
        assert_eq!(robot_sim::sign(nan).to_bits(), nan.to_bits());
        assert_eq!(symbolic_sign(nan).to_bits(), nan.to_bits());
    }
}

#[test]
fn the_two_copies_agree_bit_for_bit() {
    let special = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        f64::MAX,
        f64::MIN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        -f64::NAN,
    ];
    for x in special {
        bits_agree(x);
    }
    // Every exponent and both signs, from a small xorshift over all bit patterns.
    let mut s = 0x2545_f491_4f6c_dd1d_u64;
    for _ in 0..100_000 {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        bits_agree(f64::from_bits(s));
    }
}
