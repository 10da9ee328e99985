//! Parameter sweeps: many independent simulations in parallel (rayon), results in input
//! order.
//!
//! Each sweep runs on its own local rayon thread pool of the requested size (`threads = 0`
//! means rayon's default, one thread per core), so a sweep never competes with, or depends
//! on, the global pool. One case is one [`simulate`] call; cases share nothing mutable.

use nalgebra::SVector;
use rayon::prelude::*;
use thiserror::Error;

use crate::batch::{BatchDynamics, rk4_run_lanes};
use crate::dynamics::Dynamics;
use crate::forward::DynamicsError;
use crate::input::TorqueInput;
use crate::integrate::{SimConfig, SimError, simulate};
use crate::lanes::{lane, pack};
use crate::trajectory::Trajectory;

/// One simulation of a sweep.
#[derive(Clone, Debug)]
pub struct Case<const N: usize, D, I> {
    /// The arm (with its parameters).
    pub arm: D,
    /// The torque input.
    pub input: I,
    /// The run's configuration.
    pub config: SimConfig<N>,
}

/// The outcome of one case.
pub type CaseResult<const N: usize> = Result<Trajectory<N>, SimError<N>>;

/// A sweep that could not start.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The thread pool could not be built.
    #[error("could not build a thread pool of {threads} threads: {source}")]
    ThreadPool {
        /// Requested threads.
        threads: usize,
        /// rayon's error.
        source: rayon::ThreadPoolBuildError,
    },
}

/// Runs `f` on a local pool of `threads` threads (0: one per core).
fn with_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> Result<R, SweepError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|source| SweepError::ThreadPool { threads, source })?;
    Ok(pool.install(f))
}

/// Maps `f` over `items` in parallel on `threads` threads, results in input order.
///
/// The general form: `f` may run a simulation and keep only a summary of it, which keeps
/// the memory of large sweeps small.
pub fn par_map<P, R, F>(items: &[P], threads: usize, f: F) -> Result<Vec<R>, SweepError>
where
    P: Sync,
    R: Send,
    F: Fn(&P) -> R + Sync + Send,
{
    with_pool(threads, || items.par_iter().map(&f).collect())
}

/// Simulates every case in parallel; results in the order of `cases`.
pub fn run_cases<const N: usize, D, I>(
    cases: &[Case<N, D, I>],
    threads: usize,
) -> Result<Vec<CaseResult<N>>, SweepError>
where
    D: Dynamics<N> + Sync,
    I: TorqueInput<N> + Sync,
{
    par_map(cases, threads, |c| simulate(&c.arm, &c.input, &c.config))
}

/// Builds a case from each parameter set with `build` and simulates it, in parallel;
/// results in the order of `params`. `build` runs on the worker threads too.
pub fn run_grid<const N: usize, P, D, I, B>(
    params: &[P],
    threads: usize,
    build: B,
) -> Result<Vec<CaseResult<N>>, SweepError>
where
    P: Sync,
    D: Dynamics<N>,
    I: TorqueInput<N>,
    B: Fn(&P) -> Case<N, D, I> + Sync + Send,
{
    par_map(params, threads, |p| {
        let c = build(p);
        simulate(&c.arm, &c.input, &c.config)
    })
}

/// Simulates one arm and input from each initial state `(q0, qd0)`, the rest of the
/// configuration taken from `base`; results in the order of `states`.
pub fn run_initial_states<const N: usize, D, I>(
    arm: &D,
    input: &I,
    base: &SimConfig<N>,
    states: &[(SVector<f64, N>, SVector<f64, N>)],
    threads: usize,
) -> Result<Vec<CaseResult<N>>, SweepError>
where
    D: Dynamics<N> + Sync + ?Sized,
    I: TorqueInput<N> + Sync + ?Sized,
{
    par_map(states, threads, |(q0, qd0)| {
        let config = SimConfig {
            q0: *q0,
            qd0: *qd0,
            ..*base
        };
        simulate(arm, input, &config)
    })
}

/// All pairs `(a, b)` of two parameter lists, `a` varying slowest: a 2-D grid for
/// [`run_grid`].
pub fn grid2<A: Clone, B: Clone>(a: &[A], b: &[B]) -> Vec<(A, B)> {
    a.iter()
        .flat_map(|x| b.iter().map(move |y| (x.clone(), y.clone())))
        .collect()
}

/// Where a state of [`rk4_final_states`] ends: its final `(q, qd)`, or why forward dynamics
/// failed on the way.
pub type FinalState<const N: usize> = Result<(SVector<f64, N>, SVector<f64, N>), DynamicsError>;

/// `steps` RK4 steps of size `dt` from each `(q0, qd0)` under its constant torque `tau`, the
/// states taken `L` at a time over lanes ([`crate::batch`]) and the groups shared out over
/// `threads` threads; the final states in the order of `states`, each bit for bit what
/// [`crate::integrate::rk4_step`] repeated gives (friction
/// [`crate::FrictionModel::Exact`], no joint stops). A group
/// in which some state fails is rerun state by state, so that one failure costs only its
/// own result.
pub fn rk4_final_states<const N: usize, const L: usize, D>(
    arm: &D,
    states: &[[SVector<f64, N>; 3]],
    dt: f64,
    steps: usize,
    threads: usize,
) -> Result<Vec<FinalState<N>>, SweepError>
where
    D: BatchDynamics<N> + Sync + ?Sized,
{
    let groups: Vec<&[[SVector<f64, N>; 3]]> = states.chunks(L).collect();
    let done = par_map(&groups, threads, |group| -> Vec<FinalState<N>> {
        // A short last group repeats its last state in the spare lanes.
        let pick = |j: usize| std::array::from_fn(|k| group[k.min(group.len() - 1)][j]);
        let (q, qd, tau) = (pack::<N, L>(&pick(0)), pack(&pick(1)), pack(&pick(2)));
        match rk4_run_lanes(arm, (q, qd), &tau, dt, steps) {
            Ok((q, qd)) => (0..group.len())
                .map(|k| Ok((lane(&q, k), lane(&qd, k))))
                .collect(),
            Err(_) => group.iter().map(|s| rk4_alone(arm, s, dt, steps)).collect(),
        }
    })?;
    Ok(done.into_iter().flatten().collect::<Vec<_>>())
}

/// One state of [`rk4_final_states`] alone (one lane).
fn rk4_alone<const N: usize, D: BatchDynamics<N> + ?Sized>(
    arm: &D,
    [q0, qd0, tau]: &[SVector<f64, N>; 3],
    dt: f64,
    steps: usize,
) -> FinalState<N> {
    let (q, qd) = rk4_run_lanes::<N, 1, D>(
        arm,
        (pack(&[*q0]), pack(&[*qd0])),
        &pack(&[*tau]),
        dt,
        steps,
    )
    .map_err(|e| e.error)?;
    Ok((lane(&q, 0), lane(&qd, 0)))
}
