//! Random, valid, non-degenerate model files of serial arms, for tests.
//!
//! Everything is deterministic in the seed (a small SplitMix64 generator, no `rand`):
//! [`random_arm_toml`] writes a model file, [`random_state`] a state (q, qd, qdd), and
//! [`arb_arm`] wraps both for proptest.
//!
//! What the arms exercise:
//!
//! - twists alpha from {0, pi/2, -pi/2, pi, a non-multiple of pi/2}, written as `"pi/2"`,
//!   `"-pi/2"`, `"pi"` or a decimal; sometimes a symbolic twist parameter `tw`;
//! - `a` and `d` sometimes exactly 0, sometimes a length parameter `l<i>`;
//! - theta offsets 0, `"pi/2"` or a decimal;
//! - with `prismatic`, about one joint in three prismatic (at least one);
//! - positive masses (some as parameters `m<i>`), COMs with some components exactly 0 (one
//!   sometimes `"l<i>/2"`), inertia tensors R diag(I1, I2, I3) R^T with a random rotation
//!   (or axis-aligned) and principal moments that satisfy the triangle inequality strictly;
//! - gravity along -z, along -y, or a general vector such as `[0.3, -1.2, "-g"]`, with g a
//!   parameter; friction sometimes zero, sometimes a parameter `b<i>`.
//!
//! Every link has positive mass and a positive definite rotational inertia, so every link's
//! spatial inertia is positive definite and M(q) is positive definite at every q.

#![allow(dead_code)]

use proptest::prelude::*;
use std::fmt::Write;
use std::ops::RangeInclusive;

/// SplitMix64: small, fast, good enough for test data.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x6a09_e667_f3bc_c908)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// True with probability p.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// A standard normal deviate (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.unit(); // (0, 1]
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// A decimal with `digits` digits after the point, "0" when it rounds to zero. The value
/// written is what every reader of the file (oracle and symbolic core) sees.
fn num(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".to_owned()
    } else {
        s
    }
}

/// A nonzero decimal in ±[lo, hi), 3 digits.
fn signed(rng: &mut Rng, lo: f64, hi: f64) -> String {
    let m = rng.range(lo, hi);
    num(if rng.chance(0.5) { m } else { -m }, 3)
}

fn quoted(expr: &str) -> String {
    format!("\"{expr}\"")
}

/// A random rotation matrix (from a uniformly random unit quaternion).
fn random_rotation(rng: &mut Rng) -> [[f64; 3]; 3] {
    let mut qv = [0.0; 4];
    loop {
        for x in &mut qv {
            *x = rng.normal();
        }
        let n = qv.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 1e-3 {
            for x in &mut qv {
                *x /= n;
            }
            break;
        }
    }
    let [w, x, y, z] = qv;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// A rotational inertia as TOML: R diag(I1, I2, I3) R^T, principal moments in [0.01, 0.1)
/// with I3 strictly inside (|I1 - I2|, I1 + I2) by a margin far above the rounding to six
/// digits. Axis-aligned (exactly diagonal) one time in four.
fn inertia(rng: &mut Rng) -> String {
    let i1 = rng.range(0.01, 0.1);
    let i2 = rng.range(0.01, 0.1);
    let margin = 0.002;
    let i3 = rng.range((i1 - i2).abs() + margin, i1 + i2 - margin);
    let mut moments = [i1, i2, i3];
    // Shuffle so that the "third" moment is not always on the same axis.
    for k in (1..3).rev() {
        moments.swap(k, rng.below(k + 1));
    }
    let r = if rng.chance(0.25) {
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    } else {
        random_rotation(rng)
    };
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            t[i][j] = (0..3).map(|k| r[i][k] * moments[k] * r[j][k]).sum();
            t[j][i] = t[i][j];
        }
    }
    let rows: Vec<String> = t
        .iter()
        .map(|row| {
            let cells: Vec<String> = row.iter().map(|x| num(*x, 6)).collect();
            format!("[{}]", cells.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

/// A random general frame: origin and rpy (zeros, exact and snapped quarter turns,
/// decimals, parameters) and an axis (signed coordinate axes, exact and rounded unit
/// vectors), as the keys of a `[[joints]]` table.
fn random_frame(rng: &mut Rng, params: &mut Vec<(String, String)>, number: usize) -> String {
    let xyz: Vec<String> = (0..3)
        .map(|k| match rng.below(4) {
            0 | 1 => "0".to_owned(),
            2 if k == 0 => {
                let name = format!("x{number}");
                params.push((name.clone(), signed(rng, 0.05, 0.6)));
                quoted(&name)
            }
            _ => signed(rng, 0.05, 0.6),
        })
        .collect();
    let rpy: Vec<String> = (0..3)
        .map(|_| match rng.below(7) {
            0 | 1 => "0".to_owned(),
            2 => quoted("pi/2"),
            3 => quoted("-pi/2"),
            4 => "1.5707963267948966".to_owned(),
            5 => "3.14159265359".to_owned(),
            _ => signed(rng, 0.1, 1.4),
        })
        .collect();
    let axis = match rng.below(6) {
        0 => "[1, 0, 0]".to_owned(),
        1 => "[0, 1, 0]".to_owned(),
        2 => "[0, 0, -1]".to_owned(),
        3 => "[0, 0.6, 0.8]".to_owned(),
        4 => "[0, -1, 0]".to_owned(),
        _ => {
            let v: Vec<f64> = (0..3).map(|_| rng.range(-1.0, 1.0)).collect();
            format!(
                "[{}, {}, {}]",
                num(v[0], 4),
                num(v[1], 4),
                num(v[2] + 1.5, 4)
            )
        }
    };
    format!(
        "origin = {{ xyz = [{}], rpy = [{}] }}\naxis = {axis}\n",
        xyz.join(", "),
        rpy.join(", ")
    )
}

/// A random model file of an `n`-joint arm. `dh` is `"standard"` or `"modified"` (DH rows),
/// `"none"` (every joint placed by a general frame) or `"mixed"` (standard DH rows and
/// frames alternating, frames on the even joints); with `prismatic`, about one joint in
/// three (and at least one) is prismatic.
pub fn random_arm_toml(seed: u64, n: usize, dh: &str, prismatic: bool) -> String {
    assert!(n >= 1, "an arm has at least one joint");
    assert!(
        matches!(dh, "standard" | "modified" | "none" | "mixed"),
        "dh must be \"standard\", \"modified\", \"none\" or \"mixed\", not {dh:?}"
    );
    let frames = |i: usize| dh == "none" || (dh == "mixed" && i % 2 == 1);
    let mut rng = Rng::new(
        seed.wrapping_mul(0x2545_f491_4f6c_dd1d)
            ^ (n as u64) << 48
            ^ u64::from(dh == "modified") << 40
            ^ u64::from(dh == "none") << 42
            ^ u64::from(dh == "mixed") << 43
            ^ u64::from(prismatic) << 41,
    );
    let mut params: Vec<(String, String)> = vec![("g".into(), "9.81".into())];
    let gravity = match rng.below(4) {
        0 => "[0, 0, \"-g\"]".to_owned(),
        1 => "[0, \"-g\", 0]".to_owned(),
        2 => "[0.3, -1.2, \"-g\"]".to_owned(),
        _ => {
            params.push(("gx".into(), signed(&mut rng, 0.5, 3.0)));
            format!("[\"gx\", {}, \"-g/2\"]", signed(&mut rng, 0.5, 3.0))
        }
    };

    let mut kinds: Vec<bool> = (0..n).map(|_| prismatic && rng.chance(1.0 / 3.0)).collect();
    if prismatic && !kinds.contains(&true) {
        let k = rng.below(n);
        kinds[k] = true;
    }
    // Which joints get a symbolic mass (joint 1 usually), and whether a symbolic twist.
    let mass_params: Vec<bool> = (0..n)
        .map(|i| {
            if i == 0 {
                rng.chance(0.7)
            } else {
                rng.chance(0.25)
            }
        })
        .collect();
    let twist_joint = rng.chance(0.3).then(|| rng.below(n));

    let mut joints = String::new();
    for i in 0..n {
        let number = i + 1;
        let kind = if kinds[i] { "prismatic" } else { "revolute" };
        let alpha = if twist_joint == Some(i) {
            params.push(("tw".into(), signed(&mut rng, 0.2, 1.3)));
            quoted("tw")
        } else {
            match rng.below(5) {
                0 => "0".to_owned(),
                1 => quoted("pi/2"),
                2 => quoted("-pi/2"),
                3 => quoted("pi"),
                _ => signed(&mut rng, 0.2, 1.3),
            }
        };
        // a and d: zero, a decimal, or a length parameter.
        let length =
            |rng: &mut Rng, params: &mut Vec<(String, String)>, which: &str| match rng.below(6) {
                0 | 1 => "0".to_owned(),
                2 => {
                    let name = format!("{which}{number}");
                    params.push((name.clone(), signed(rng, 0.05, 0.6)));
                    quoted(&name)
                }
                _ => signed(rng, 0.05, 0.6),
            };
        let a = length(&mut rng, &mut params, "l");
        let d = length(&mut rng, &mut params, "h");
        let theta = match rng.below(5) {
            0 | 1 => "0".to_owned(),
            2 => quoted("pi/2"),
            _ => signed(&mut rng, 0.1, 3.0),
        };
        let mass_value = num(rng.range(0.5, 3.0), 3);
        let mass = if mass_params[i] {
            let name = format!("m{number}");
            params.push((name.clone(), mass_value));
            quoted(&name)
        } else {
            mass_value
        };
        let com: Vec<String> = (0..3)
            .map(|k| {
                if rng.chance(0.3) {
                    "0".to_owned()
                } else if k == 0 && a.starts_with("\"l") && rng.chance(0.5) {
                    // Half the link length, through the parameter.
                    quoted(&format!("{}/2", a.trim_matches('"')))
                } else {
                    signed(&mut rng, 0.01, 0.25)
                }
            })
            .collect();
        let inertia = inertia(&mut rng);
        let viscous = match rng.below(4) {
            0 => "0".to_owned(),
            1 => {
                let name = format!("b{number}");
                params.push((name.clone(), num(rng.range(0.01, 0.5), 3)));
                quoted(&name)
            }
            _ => num(rng.range(0.01, 0.5), 3),
        };
        let coulomb = if rng.chance(0.5) {
            "0".to_owned()
        } else {
            num(rng.range(0.01, 0.5), 3)
        };
        let place = if frames(i) {
            random_frame(&mut rng, &mut params, number)
        } else {
            format!("a = {a}\nalpha = {alpha}\nd = {d}\ntheta = {theta}\n")
        };
        let _ = write!(
            joints,
            "\n[[joints]]\ntype = \"{kind}\"\n{place}\
             mass = {mass}\ncom = [{}]\ninertia = {inertia}\nviscous = {viscous}\ncoulomb = {coulomb}\n",
            com.join(", ")
        );
    }

    let mut out = format!(
        "# Random arm: seed {seed}, {n} joints, {dh} DH{}.\nname = \"random_{seed}\"\ndh = \"{}\"\ngravity = {gravity}\n\n[parameters]\n",
        if prismatic {
            ", with prismatic joints"
        } else {
            ""
        },
        if dh == "mixed" { "standard" } else { dh }
    );
    for (name, value) in &params {
        let _ = writeln!(out, "{name} = {value}");
    }
    out + &joints
}

/// A random state (q, qd, qdd), each entry uniform in [-2, 2).
pub fn random_state(seed: u64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = Rng::new(seed ^ 0x5851_f42d_4c95_7f2d);
    let mut draw = || (0..n).map(|_| rng.range(-2.0, 2.0)).collect::<Vec<f64>>();
    let q = draw();
    let qd = draw();
    let qdd = draw();
    (q, qd, qdd)
}

/// A random arm with its description, as [`arb_arm`] yields it.
#[derive(Clone, Debug)]
pub struct ArbArm {
    /// The model file.
    pub toml: String,
    /// Number of joints.
    pub n: usize,
    /// "standard" or "modified".
    pub dh: &'static str,
    /// Whether prismatic joints were asked for.
    pub prismatic: bool,
    /// A seed for [`random_state`].
    pub seed: u64,
}

/// Proptest strategy: a random arm with `n` in `n_range` joints, either DH convention,
/// with or without prismatic joints, and a state seed.
pub fn arb_arm(n_range: RangeInclusive<usize>) -> impl Strategy<Value = ArbArm> {
    (n_range, any::<u64>(), any::<bool>(), any::<bool>()).prop_map(
        |(n, seed, modified, prismatic)| {
            let dh = if modified { "modified" } else { "standard" };
            ArbArm {
                toml: random_arm_toml(seed, n, dh, prismatic),
                n,
                dh,
                prismatic,
                seed,
            }
        },
    )
}

/// Proptest strategy: (model file, state seed), as [`arb_arm`] without the description.
pub fn arb_arm_toml(n_range: RangeInclusive<usize>) -> impl Strategy<Value = (String, u64)> {
    arb_arm(n_range).prop_map(|a| (a.toml, a.seed))
}

/// Proptest strategy: a random arm placed by general frames (`"none"`) or by standard DH
/// rows and frames alternating (`"mixed"`), with `n` in `n_range` joints.
pub fn arb_framed_arm(n_range: RangeInclusive<usize>) -> impl Strategy<Value = ArbArm> {
    (n_range, any::<u64>(), any::<bool>(), any::<bool>()).prop_map(|(n, seed, mixed, prismatic)| {
        let dh = if mixed { "mixed" } else { "none" };
        ArbArm {
            toml: random_arm_toml(seed, n, dh, prismatic),
            n,
            dh,
            prismatic,
            seed,
        }
    })
}
