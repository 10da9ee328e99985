//! Unit tests of the profiles: boundary conditions, derivatives, continuity, limits.

use super::poly::shift;
use super::*;
use nalgebra::SVector;

type V2 = SVector<f64, 2>;

fn q0() -> V2 {
    V2::from([-std::f64::consts::FRAC_PI_2, 0.3])
}
fn q1() -> V2 {
    V2::from([0.0, -0.4])
}

/// qd and qdd are the derivatives of q and qd (central differences).
fn check_derivatives(p: &Profile<2>) {
    let (a, b) = (p.start_time(), p.end_time());
    let h = 1e-6;
    let breaks = p.breaks();
    for k in 1..200 {
        let t = a + (b - a) * k as f64 / 200.0;
        if breaks.iter().any(|x| (x - t).abs() < 10.0 * h) {
            continue;
        }
        let (m, d, pl) = (p.at(t - h), p.at(t), p.at(t + h));
        let qd = (pl.q - m.q) / (2.0 * h);
        let qdd = (pl.qd - m.qd) / (2.0 * h);
        assert!((qd - d.qd).amax() < 1e-6, "qd at {t}: {qd} vs {}", d.qd);
        assert!(
            (qdd - d.qdd).amax() < 1e-5,
            "qdd at {t}: {qdd} vs {}",
            d.qdd
        );
    }
}

/// Position and velocity are continuous (across piece boundaries too).
fn check_continuous(p: &Profile<2>, accel: bool) {
    for t in p.breaks() {
        let (l, r) = (p.at(t - 1e-9), p.at(t + 1e-9));
        assert!((l.q - r.q).amax() < 1e-7, "q jumps at {t}");
        assert!((l.qd - r.qd).amax() < 1e-6, "qd jumps at {t}");
        if accel {
            assert!((l.qdd - r.qdd).amax() < 1e-5, "qdd jumps at {t}");
        }
    }
}

#[test]
fn quintic_boundary_conditions() {
    let p = Profile::point_to_point(Shape::Quintic, q0(), q1(), 0.5, 2.0).unwrap();
    let s = p.at(0.5);
    let e = p.at(2.5);
    assert!((s.q - q0()).amax() < 1e-15 && s.qd.amax() < 1e-15 && s.qdd.amax() < 1e-15);
    let inner = p.pieces[0].eval(2.5);
    assert!((inner.q - q1()).amax() < 1e-12, "{}", inner.q);
    assert!(inner.qd.amax() < 1e-12 && inner.qdd.amax() < 1e-12);
    assert_eq!(e.q, inner.q);
    // Holds before and after.
    assert_eq!(p.at(0.0).q, q0());
    assert!((p.at(9.0).q - q1()).amax() < 1e-12);
    // Symmetric: half way at the middle.
    assert!((p.at(1.5).q - (q0() + q1()) / 2.0).amax() < 1e-12);
    // Peak speed 15/8 d/T.
    assert!((p.at(1.5).qd[0] - 15.0 / 8.0 * (q1()[0] - q0()[0]) / 2.0).abs() < 1e-12);
    check_derivatives(&p);
    check_continuous(&p, true);
}

#[test]
fn cubic_boundary_conditions() {
    let p = Profile::point_to_point(Shape::Cubic, q0(), q1(), 0.0, 1.5).unwrap();
    let inner = p.pieces[0].eval(1.5);
    assert!((inner.q - q1()).amax() < 1e-12 && inner.qd.amax() < 1e-12);
    assert!(p.at(0.0).qd.amax() < 1e-15);
    // Peak speed 3/2 d/T, acceleration +-6 d/T^2 at the ends.
    let d = q1() - q0();
    assert!((p.at(0.75).qd - d * (1.5 / 1.5)).amax() < 1e-12);
    assert!((p.pieces[0].eval(0.0).qdd - d * (6.0 / 2.25)).amax() < 1e-12);
    check_derivatives(&p);
    check_continuous(&p, false);
}

#[test]
fn trapezoid_blends_and_limits() {
    let p = Profile::point_to_point(Shape::Trapezoid, q0(), q1(), 0.0, 3.0).unwrap();
    let d = q1() - q0();
    // Cruise at 1.5 d/T from T/3 to 2T/3, constant acceleration before.
    assert!((p.at(1.5).qd - d * 0.5).amax() < 1e-12);
    assert!((p.at(0.5).qdd - d * (4.5 / 9.0)).amax() < 1e-12);
    assert!((p.at(2.99999).q - q1()).amax() < 1e-8);
    assert!((p.at(3.0).q - q1()).amax() < 1e-12);
    check_derivatives(&p);
    check_continuous(&p, false);

    // Limits: the move stretches to the slowest joint's shortest time.
    let vmax = V2::from([1.0, 1.0]);
    let amax = V2::from([2.0, 10.0]);
    let p = Profile::trapezoid(q0(), q1(), 0.0, 0.1, vmax, amax).unwrap();
    let dist = std::f64::consts::FRAC_PI_2;
    let tmin = dist / 1.0 + 1.0 / 2.0; // pi/2 >= v^2/a: cruise reached
    assert!((p.end_time() - tmin).abs() < 1e-12, "{}", p.end_time());
    let peak: f64 = (0..=1000)
        .map(|k| p.at(tmin * k as f64 / 1000.0).qd[0].abs())
        .fold(0.0, f64::max);
    assert!((peak - 1.0).abs() < 1e-9, "{peak}");
    for k in 0..=1000 {
        let x = p.at(tmin * k as f64 / 1000.0);
        assert!(x.qd[1].abs() <= 1.0 + 1e-12 && x.qdd[0].abs() <= 2.0 + 1e-12);
        assert!(x.qdd[1].abs() <= 10.0 + 1e-12);
    }
    assert!((p.at(tmin).q - q1()).amax() < 1e-12);
    check_derivatives(&p);
    check_continuous(&p, false);
    // Triangle when the cruise speed is out of reach.
    assert!((lspb_min_time(1.0, 10.0, 1.0) - 2.0).abs() < 1e-15);
    assert!(Profile::trapezoid(q0(), q1(), 0.0, 1.0, V2::from([0.0, 1.0]), amax).is_err());
}

#[test]
fn via_points_pass_through() {
    let pts = [q0(), V2::from([-0.5, 0.5]), V2::from([0.2, 0.1]), q1()];
    let times = [0.0, 1.0, 1.8, 3.0];
    for shape in [Shape::Cubic, Shape::Quintic, Shape::Trapezoid] {
        let p = Profile::via_points(shape, &times, &pts).unwrap();
        for (t, q) in times.iter().zip(&pts) {
            assert!((p.at(*t).q - q).amax() < 1e-12, "{shape:?} at {t}");
        }
        assert!(p.at(0.0).qd.amax() < 1e-15);
        assert!(p.pieces.last().unwrap().eval(3.0).qd.amax() < 1e-12);
        // Joint 1 keeps going up through point 2: a non-zero velocity there.
        if shape != Shape::Trapezoid {
            assert!(p.at(1.0).qd[0] > 0.1);
            // Joint 2 turns at point 2: at rest there.
            assert!(p.at(1.0).qd[1].abs() < 1e-12);
        }
        check_derivatives(&p);
        check_continuous(&p, shape == Shape::Quintic);
    }
    assert!(Profile::via_points(Shape::Cubic, &[0.0, 0.0], &pts[..2]).is_err());
}

#[test]
fn bad_input() {
    for t in [0.0, -1.0, f64::NAN] {
        let e = Profile::point_to_point(Shape::Quintic, q0(), q1(), 0.0, t).unwrap_err();
        assert!(e.to_string().contains("move time must be > 0"), "{e}");
    }
    let bad = V2::from([f64::NAN, 0.0]);
    assert!(Profile::point_to_point(Shape::Cubic, q0(), bad, 0.0, 1.0).is_err());
    assert!("bogus".parse::<Shape>().is_err());
    assert_eq!("trapezoid".parse::<Shape>().unwrap(), Shape::Trapezoid);
}

#[test]
fn taylor_shift() {
    let c = [1.0, -2.0, 0.5, 3.0, -1.0, 0.25];
    let p = |s: f64| c.iter().rev().fold(0.0, |acc, k| acc * s + k);
    let d = 0.7;
    let sh = shift(&c, d);
    let ps = |s: f64| sh.iter().rev().fold(0.0, |acc, k| acc * s + k);
    for s in [-1.0, 0.0, 0.3, 2.0] {
        assert!((ps(s) - p(s + d)).abs() < 1e-12);
    }
}
