//! Times the generated dynamics of the benchmark arms the way `bench/pinocchio/pin_bench`
//! times Pinocchio: the median over batches of calls lasting ~20 ms each, cycling through
//! the same 64 pseudo-random states (the same splitmix64 stream), printed as JSON lines.
//!
//! ```text
//! cargo run --release --example timing [-- [--target-ms 20] [--batches 31] [--arms a,b]
//!                                          [--dump K]]
//! ```
//!
//! `--dump K` prints, instead of timings, the generated code's tau, M, g, V and C at the first
//! K timing states (for `bench/pinocchio/check.py --generated`).
//!
//! For each arm both variants are timed: `params` (`#[robot_sim::model("...")]`, parameters
//! read at run time) and `folded` (`#[robot_sim::model("...", folded)]`, constants baked in).
//! The calls: `fd` = `robot_sim::forward_dynamics` (M, V, g, F, then an LDL^T solve), `id` =
//! `inverse_dynamics`, `M` = `mass_matrix`, `C` = `coriolis_matrix`, `rk4` = one
//! `integrate::rk4_step` with zero torque and dt = 1e-3 (4 forward dynamics and the state
//! update). Ours include friction; Pinocchio's algorithms have none.
//!
//! The 7-, 12- and 20-joint arms (Panda, chain12, chain20) are behind `--cfg timing_big`
//! (their generated code takes a while to compile, and overflows rustc's default stack):
//!
//! ```text
//! RUST_MIN_STACK=268435456 cargo rustc --release --example timing -- --cfg timing_big
//! target/release/examples/timing
//! ```
#![allow(unexpected_cfgs)] // timing_big is set by hand (see above), not by a cargo feature

use std::hint::black_box;
use std::time::Instant;

use robot_sim::Dynamics;
use robot_sim::integrate::{System, rk4_step};
use robot_sim::nalgebra::SVector;
use robot_sim::{FrictionModel, ZeroTorque};

#[robot_sim::model("models/planar_2r.toml")]
struct Planar2R;
#[robot_sim::model("models/planar_2r.toml", folded)]
struct Planar2RFolded;

#[robot_sim::model("models/planar_3r.toml")]
struct Planar3R;
#[robot_sim::model("models/planar_3r.toml", folded)]
struct Planar3RFolded;

#[robot_sim::model("examples/models/puma560.toml")]
struct Puma560;
#[robot_sim::model("examples/models/puma560.toml", folded)]
struct Puma560Folded;

#[cfg(timing_big)]
mod big {
    #[robot_sim::model("examples/models/panda.toml")]
    pub struct Panda;
    #[robot_sim::model("examples/models/panda.toml", folded)]
    pub struct PandaFolded;

    #[robot_sim::model("examples/models/chain12.toml")]
    pub struct Chain12;
    #[robot_sim::model("examples/models/chain12.toml", folded)]
    pub struct Chain12Folded;

    #[robot_sim::model("examples/models/chain20.toml")]
    pub struct Chain20;
    #[robot_sim::model("examples/models/chain20.toml", folded)]
    pub struct Chain20Folded;
}

/// splitmix64, as in pin_bench.cpp.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [-1, 1).
    fn sym(&mut self) -> f64 {
        2.0 * ((self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)) - 1.0
    }
}

const SEED: u64 = 0x5EED_5EED_2025;
const STATES: usize = 64;
const DT: f64 = 1e-3;

struct State<const N: usize> {
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    qdd: SVector<f64, N>,
    tau: SVector<f64, N>,
}

/// For each state in order: q (in +-pi), qd (+-2), qdd (+-5), tau (+-5), joints 1..N.
fn states<const N: usize>() -> Vec<State<N>> {
    let mut rng = SplitMix64(SEED);
    (0..STATES)
        .map(|_| {
            let q = SVector::from_fn(|_, _| std::f64::consts::PI * rng.sym());
            let qd = SVector::from_fn(|_, _| 2.0 * rng.sym());
            let qdd = SVector::from_fn(|_, _| 5.0 * rng.sym());
            let tau = SVector::from_fn(|_, _| 5.0 * rng.sym());
            State { q, qd, qdd, tau }
        })
        .collect()
}

struct Config {
    target_s: f64,
    batches: usize,
    arms: Option<Vec<String>>,
    dump: Option<usize>,
}

/// A figure: the median and the minimum ns per call over the batches, and the batch size.
struct Timing {
    median: f64,
    min: f64,
    iters: usize,
}

/// ns per call of `f(0), f(1), ...` in batches lasting ~`target_s`: the median over batches.
fn measure(cfg: &Config, mut f: impl FnMut(usize)) -> Timing {
    let mut iters = 1usize;
    loop {
        let t0 = Instant::now();
        for i in 0..iters {
            f(i);
        }
        let dt = t0.elapsed().as_secs_f64();
        if dt >= 0.25 * cfg.target_s {
            iters = ((iters as f64 * cfg.target_s / dt) as usize).max(1);
            break;
        }
        iters *= 2;
    }
    let mut per_call = Vec::with_capacity(cfg.batches);
    let mut offset = 0;
    for _ in 0..cfg.batches {
        let t0 = Instant::now();
        for i in 0..iters {
            f(offset + i);
        }
        per_call.push(t0.elapsed().as_secs_f64() * 1e9 / iters as f64);
        offset += iters;
    }
    per_call.sort_by(f64::total_cmp);
    Timing {
        median: per_call[per_call.len() / 2],
        min: per_call[0],
        iters,
    }
}

fn json_vec<const N: usize>(v: &SVector<f64, N>) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(","))
}

fn json_mat<const N: usize>(m: &robot_sim::nalgebra::SMatrix<f64, N, N>) -> String {
    let rows: Vec<String> = (0..N)
        .map(|r| {
            let items: Vec<String> = (0..N).map(|c| format!("{:?}", m[(r, c)])).collect();
            format!("[{}]", items.join(","))
        })
        .collect();
    format!("[{}]", rows.join(","))
}

fn dump<const N: usize, D: Dynamics<N>>(arm: &D, variant: &str, k: usize) {
    for s in states::<N>().iter().take(k) {
        let t = arm.terms(&s.q, &s.qd);
        println!(
            "{{\"arm\":\"{}\",\"variant\":\"{variant}\",\"q\":{},\"qd\":{},\"qdd\":{},\"tau\":{},\"M\":{},\"g\":{},\"V\":{},\"F\":{},\"C\":{}}}",
            arm.model_name(),
            json_vec(&s.q),
            json_vec(&s.qd),
            json_vec(&s.qdd),
            json_vec(&arm.inverse_dynamics(&s.q, &s.qd, &s.qdd)),
            json_mat(&t.mass_matrix),
            json_vec(&t.gravity),
            json_vec(&t.other_effects),
            json_vec(&t.friction),
            json_mat(&arm.coriolis_matrix(&s.q, &s.qd)),
        );
    }
}

fn bench<const N: usize, D: Dynamics<N>>(arm: &D, variant: &str, cfg: &Config) {
    let s = states::<N>();
    let name = arm.model_name().to_owned();
    // Every state must have a forward dynamics (else the timing would measure error paths).
    for (k, st) in s.iter().enumerate() {
        if let Err(e) = robot_sim::forward_dynamics(arm, &st.q, &st.qd, &st.tau) {
            panic!("{name}: forward dynamics fails at timing state {k}: {e}");
        }
    }
    let report = |algo: &str, call: &str, t: Timing| {
        println!(
            "{{\"impl\":\"robot-sim\",\"variant\":\"{variant}\",\"arm\":\"{name}\",\"dof\":{N},\"algo\":\"{algo}\",\"call\":\"{call}\",\"ns\":{:.3},\"min_ns\":{:.3},\"iters\":{},\"batches\":{}}}",
            t.median, t.min, t.iters, cfg.batches
        );
    };
    report(
        "fd",
        "forward_dynamics",
        measure(cfg, |i| {
            let st = &s[i % STATES];
            black_box(robot_sim::forward_dynamics(
                black_box(arm),
                black_box(&st.q),
                black_box(&st.qd),
                black_box(&st.tau),
            ))
            .ok();
        }),
    );
    report(
        "id",
        "inverse_dynamics",
        measure(cfg, |i| {
            let st = &s[i % STATES];
            black_box(black_box(arm).inverse_dynamics(
                black_box(&st.q),
                black_box(&st.qd),
                black_box(&st.qdd),
            ));
        }),
    );
    report(
        "M",
        "mass_matrix",
        measure(cfg, |i| {
            let st = &s[i % STATES];
            black_box(black_box(arm).mass_matrix(black_box(&st.q)));
        }),
    );
    report(
        "C",
        "coriolis_matrix",
        measure(cfg, |i| {
            let st = &s[i % STATES];
            black_box(black_box(arm).coriolis_matrix(black_box(&st.q), black_box(&st.qd)));
        }),
    );
    let system = System::new(arm, &ZeroTorque, FrictionModel::Exact);
    report(
        "rk4",
        "integrate::rk4_step",
        measure(cfg, |i| {
            let st = &s[i % STATES];
            black_box(rk4_step(
                black_box(&system),
                0.0,
                black_box(&st.q),
                black_box(&st.qd),
                DT,
            ))
            .ok();
        }),
    );
}

fn run<const N: usize, P: Dynamics<N>, F: Dynamics<N>>(params: &P, folded: &F, cfg: &Config) {
    let name = params.model_name();
    if let Some(arms) = &cfg.arms
        && !arms.iter().any(|a| a == name)
    {
        return;
    }
    match cfg.dump {
        Some(k) => {
            dump(params, "params", k);
            dump(folded, "folded", k);
        }
        None => {
            bench(params, "params", cfg);
            bench(folded, "folded", cfg);
        }
    }
}

fn parse_args() -> Config {
    let mut cfg = Config {
        target_s: 0.020,
        batches: 31,
        arms: None,
        dump: None,
    };
    let mut args = std::env::args().skip(1);
    let usage = "usage: timing [--target-ms MS] [--batches N] [--arms a,b,...] [--dump K]";
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .unwrap_or_else(|| panic!("{a} needs a value; {usage}"))
        };
        match a.as_str() {
            "--target-ms" => cfg.target_s = value().parse::<f64>().expect("--target-ms") * 1e-3,
            "--batches" => cfg.batches = value().parse().expect("--batches"),
            "--arms" => cfg.arms = Some(value().split(',').map(str::to_owned).collect()),
            "--dump" => cfg.dump = Some(value().parse().expect("--dump")),
            "-h" | "--help" => {
                println!("{usage}");
                std::process::exit(0);
            }
            _ => panic!("unknown argument {a}; {usage}"),
        }
    }
    assert!(cfg.batches > 0 && cfg.target_s > 0.0, "{usage}");
    cfg
}

fn main() {
    let cfg = parse_args();
    run(&Planar2R::default(), &Planar2RFolded, &cfg);
    run(&Planar3R::default(), &Planar3RFolded, &cfg);
    run(&Puma560::default(), &Puma560Folded, &cfg);
    #[cfg(timing_big)]
    {
        run(&big::Panda::default(), &big::PandaFolded, &cfg);
        run(&big::Chain12::default(), &big::Chain12Folded, &cfg);
        run(&big::Chain20::default(), &big::Chain20Folded, &cfg);
    }
}
