//! Parallel sweeps give the sequential results, in input order.

// The generated arm in tests/common names the runtime `::robot_sim`.
extern crate robot_runtime as robot_sim;

mod common;

use common::{Params, Planar2R};
use robot_runtime::input::ZeroTorque;
use robot_runtime::integrate::{IntegratorKind, SimConfig, simulate};
use robot_runtime::nalgebra::Vector2;
use robot_runtime::sweep::{Case, grid2, par_map, run_cases, run_grid, run_initial_states};

fn base() -> SimConfig<2> {
    SimConfig::new(
        IntegratorKind::Rk4,
        0.01,
        2.0,
        Vector2::new(0.2, 0.0),
        Vector2::zeros(),
    )
}

#[test]
fn cases_in_parallel_match_sequential_runs() {
    let cases: Vec<Case<2, Planar2R, ZeroTorque>> = (0..12)
        .map(|k| Case {
            arm: Planar2R::new(Params {
                m2: 0.5 + 0.1 * k as f64,
                ..Params::default()
            }),
            input: ZeroTorque,
            config: base(),
        })
        .collect();
    for threads in [1, 2, 0] {
        let results = run_cases(&cases, threads).unwrap();
        assert_eq!(results.len(), cases.len());
        for (case, result) in cases.iter().zip(results) {
            let expected = simulate(&case.arm, &case.input, &case.config).unwrap();
            assert_eq!(result.unwrap(), expected, "threads = {threads}");
        }
    }
}

#[test]
fn grids_and_initial_states() {
    let grid = grid2(&[0.5, 1.0], &[0.0, 0.5, 1.0]);
    assert_eq!(
        grid,
        vec![
            (0.5, 0.0),
            (0.5, 0.5),
            (0.5, 1.0),
            (1.0, 0.0),
            (1.0, 0.5),
            (1.0, 1.0)
        ]
    );
    let results = run_grid(&grid, 2, |&(m2, b)| Case {
        arm: Planar2R::new(Params {
            m2,
            b1: b,
            b2: b,
            ..Params::default()
        }),
        input: ZeroTorque,
        config: base(),
    })
    .unwrap();
    for (&(m2, b), r) in grid.iter().zip(&results) {
        let arm = Planar2R::new(Params {
            m2,
            b1: b,
            b2: b,
            ..Params::default()
        });
        assert_eq!(
            r.as_ref().unwrap(),
            &simulate(&arm, &ZeroTorque, &base()).unwrap()
        );
    }

    let arm = Planar2R::default();
    let states: Vec<_> = (0..5)
        .map(|k| (Vector2::new(0.1 * k as f64, 0.0), Vector2::zeros()))
        .collect();
    let results = run_initial_states(&arm, &ZeroTorque, &base(), &states, 2).unwrap();
    for ((q0, _), r) in states.iter().zip(results) {
        assert_eq!(r.unwrap().samples()[0].q, *q0);
    }

    // Failures stay per case.
    let bad = SimConfig { dt: -1.0, ..base() };
    let results = run_initial_states(&arm, &ZeroTorque, &bad, &states[..2], 1).unwrap();
    assert!(results.iter().all(|r| r.is_err()));

    let squares = par_map(&[1, 2, 3, 4], 2, |x| x * x).unwrap();
    assert_eq!(squares, vec![1, 4, 9, 16]);
}
