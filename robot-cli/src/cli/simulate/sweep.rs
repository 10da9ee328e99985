//! `simulate --sweep`: one run per point of a grid of initial states and parameters, in
//! parallel, one CSV row per run.
//!
//! An axis is `NAME=START:STOP:COUNT` (COUNT values evenly spaced, both ends included) or
//! `NAME=V1,V2,...`; NAME is `q1..qN` or `qd1..qdN` (the initial state) or a model
//! parameter. The grid is every combination, the last axis varying fastest. Each run is the
//! run `simulate` would make with those values (same integrator, friction, stops, torques);
//! its row holds the values, whether it succeeded (the error, else `ok`), the final state,
//! the energies and the energy balance's relative drift, and the number of samples.
//! summary.json says what was swept and how many runs failed.

use super::analysis::Analysis;
use super::plan::{Plan, Prepared, WithArm};
use crate::cli::args::{CliError, number};
use crate::cli::dispatch::Arm;
use crate::cli::interrupt;
use crate::cli::outputs::write_summary;
use crate::cli::staging::Staging;
use robot_sim::symbolic::model::Model;
use robot_sim::{SimConfig, simulate};
use std::fmt::Write as _;
use std::time::Instant;

/// Most runs in one sweep (a row each; beyond, a grid is a mistake more often than not).
pub(super) const MAX_RUNS: usize = 1_000_000;

/// What an axis varies.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum What {
    /// The initial position of joint `i` (0-based).
    Q(usize),
    /// The initial velocity of joint `i`.
    Qd(usize),
    /// A model parameter.
    Param,
}

/// One axis of the grid.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Axis {
    /// As the user wrote it (`q1`, `m2`): the CSV column.
    pub(super) name: String,
    pub(super) what: What,
    pub(super) values: Vec<f64>,
}

/// Parses the `--sweep` axes against the model.
pub(super) fn axes(specs: &[String], model: &Model) -> Result<Vec<Axis>, CliError> {
    let n = model.joints.len();
    let mut axes: Vec<Axis> = Vec::new();
    for spec in specs {
        let bad = |why: String| CliError::input(format!("--sweep `{spec}`: {why}"));
        let (name, range) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected NAME=START:STOP:COUNT or NAME=V1,V2,...".into()))?;
        let name = name.trim();
        let joint = |prefix: &str| -> Option<usize> {
            let k: usize = name.strip_prefix(prefix)?.parse().ok()?;
            (1..=n).contains(&k).then_some(k - 1)
        };
        let what = if let Some(i) = joint("qd") {
            What::Qd(i)
        } else if let Some(i) = joint("q") {
            What::Q(i)
        } else if model.parameters.iter().any(|p| p.name == name) {
            What::Param
        } else {
            let params: Vec<&str> = model.parameters.iter().map(|p| p.name.as_str()).collect();
            return Err(bad(format!(
                "`{name}` is neither q1..q{n}, qd1..qd{n} nor a parameter of {} ({})",
                model.name,
                if params.is_empty() {
                    "it has none".to_owned()
                } else {
                    params.join(", ")
                }
            )));
        };
        if axes.iter().any(|a| a.name == name) {
            return Err(bad(format!("`{name}` is swept twice")));
        }
        let values = values(range, &format!("--sweep {name}"))?;
        axes.push(Axis {
            name: name.to_owned(),
            what,
            values,
        });
    }
    let runs = axes
        .iter()
        .try_fold(1usize, |acc, a| acc.checked_mul(a.values.len()));
    match runs {
        Some(r) if r <= MAX_RUNS => Ok(axes),
        _ => Err(CliError::input(format!(
            "--sweep: the grid has more than {MAX_RUNS} points; sweep fewer values"
        ))),
    }
}

/// `START:STOP:COUNT` or `V1,V2,...`.
fn values(text: &str, what: &str) -> Result<Vec<f64>, CliError> {
    let parts: Vec<&str> = text.split(':').collect();
    match parts.as_slice() {
        [start, stop, count] => {
            let (a, b) = (number(start, what)?, number(stop, what)?);
            let count: usize = count.trim().parse().map_err(|_| {
                CliError::input(format!(
                    "{what}: COUNT `{}` is not a whole number",
                    count.trim()
                ))
            })?;
            match count {
                0 => Err(CliError::input(format!("{what}: COUNT must be at least 1"))),
                1 => Ok(vec![a]),
                c if c > MAX_RUNS => Err(CliError::input(format!(
                    "{what}: COUNT must be at most {MAX_RUNS}"
                ))),
                c => Ok((0..c)
                    .map(|k| a + (b - a) * (k as f64 / (c - 1) as f64))
                    .collect()),
            }
        }
        [list] => list.split(',').map(|v| number(v, what)).collect(),
        _ => Err(CliError::input(format!(
            "{what}: expected START:STOP:COUNT or V1,V2,..., got `{text}`"
        ))),
    }
}

/// The grid's points, the last axis fastest.
fn points(axes: &[Axis]) -> Vec<Vec<f64>> {
    let mut all = vec![Vec::new()];
    for a in axes {
        all = all
            .iter()
            .flat_map(|p| {
                a.values.iter().map(move |v| {
                    let mut p = p.clone();
                    p.push(*v);
                    p
                })
            })
            .collect();
    }
    all
}

/// The outcome of one run: a CSV row after the swept values.
struct Row {
    status: String,
    cells: Vec<f64>,
}

/// Runs the grid on `arm` and writes `sweep.csv` into the plan's `--out`.
pub(super) fn execute<const N: usize, A: Arm<N> + Sync>(
    arm: &A,
    prep: Prepared<N>,
    p: &Plan,
) -> Result<(), CliError> {
    let dof = p.target.model.joints.len();
    let grid = points(&p.sweep);
    let started = Instant::now();
    interrupt::install();
    let run = |point: &Vec<f64>| -> Row {
        // After Ctrl-C the remaining runs are skipped (and nothing is written).
        if interrupt::requested() {
            return failed("interrupted".to_owned(), dof);
        }
        let mut arm = arm.clone();
        let mut config: SimConfig<N> = prep.config;
        for (axis, &v) in p.sweep.iter().zip(point) {
            match axis.what {
                What::Q(i) => config.q0[i] = v,
                What::Qd(i) => config.qd0[i] = v,
                What::Param => {
                    if let Err(e) = arm.set_value(&axis.name, v) {
                        return failed(e, dof);
                    }
                }
            }
        }
        let input = WithArm {
            torque: &prep.input,
            arm: &arm,
        };
        match simulate(&arm, &input, &config) {
            Err(e) => failed(e.to_string(), dof),
            Ok(traj) => match Analysis::of(&arm, &traj, p) {
                Err(e) => failed(e.to_string(), dof),
                Ok(a) => {
                    let last = a.last;
                    let mut cells = vec![last.t];
                    cells.extend(last.q.iter().take(dof));
                    cells.extend(last.qd.iter().take(dof));
                    cells.extend([
                        last.kinetic_energy,
                        last.potential_energy,
                        a.relative_drift,
                        traj.len() as f64,
                    ]);
                    Row {
                        status: "ok".to_owned(),
                        cells,
                    }
                }
            },
        }
    };
    let rows = robot_sim::sweep::par_map(&grid, p.threads, run)
        .map_err(|e| CliError::input(format!("--threads: {e}")))?;
    interrupt::check(&p.out)?;
    let elapsed = started.elapsed().as_secs_f64();
    let csv = table(p, dof, &grid, &rows);
    let bad = rows.iter().filter(|r| r.status != "ok").count();
    let stage = Staging::new(&p.out)?;
    std::fs::write(stage.path().join("sweep.csv"), csv)
        .map_err(|e| stage.failed("sweep.csv", e))?;
    // summary.json lists the outputs, which is how the next run into --out knows them ours.
    let axes: Vec<serde_json::Value> = p
        .sweep
        .iter()
        .map(|a| serde_json::json!({ "name": a.name, "values": a.values }))
        .collect();
    let summary = serde_json::json!({
        "model": p.target.model.name,
        "model_file": p.target.model_file,
        "integrator": p.config.integrator.to_string(),
        "dt": p.config.dt,
        "duration": p.config.duration,
        "sweep": { "axes": axes, "runs": rows.len(), "ok": rows.len() - bad, "failed": bad },
        "elapsed_s": elapsed,
        "outputs": ["sweep.csv", "summary.json"],
    });
    write_summary(&stage, &summary)?;
    interrupt::check(&p.out)?;
    stage.commit()?;
    say!(
        "swept {} runs in {elapsed:.2} s ({:.0} runs/s, {} threads): {} ok, {bad} failed",
        rows.len(),
        rows.len() as f64 / elapsed.max(1e-9),
        if p.threads == 0 {
            "all".to_owned()
        } else {
            p.threads.to_string()
        },
        rows.len() - bad,
    );
    say!("wrote {}", p.out.join("sweep.csv").display());
    Ok(())
}

fn failed(why: String, dof: usize) -> Row {
    Row {
        status: why,
        cells: vec![f64::NAN; 1 + 2 * dof + 4],
    }
}

/// sweep.csv: a header, then one row per run in grid order; a failed run's numbers are
/// empty and its status is the error (quoted).
fn table(p: &Plan, dof: usize, grid: &[Vec<f64>], rows: &[Row]) -> String {
    let mut out = String::from("run");
    for a in &p.sweep {
        let _ = write!(out, ",{}", a.name);
    }
    out.push_str(",status,t_end");
    for prefix in ["q", "qd"] {
        for i in 1..=dof {
            let _ = write!(out, ",{prefix}{i}_end");
        }
    }
    out.push_str(",kinetic_end,potential_end,relative_drift,samples\n");
    for (k, (point, row)) in grid.iter().zip(rows).enumerate() {
        let _ = write!(out, "{k}");
        for v in point {
            let _ = write!(out, ",{v}");
        }
        let _ = write!(out, ",\"{}\"", row.status.replace('"', "\"\""));
        for v in &row.cells {
            if v.is_nan() {
                out.push(',');
            } else {
                let _ = write!(out, ",{v}");
            }
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_lists() {
        assert_eq!(values("0:1:3", "x").unwrap(), vec![0.0, 0.5, 1.0]);
        assert_eq!(values("2:5:1", "x").unwrap(), vec![2.0]);
        assert_eq!(
            values("1,-2,pi/2", "x").unwrap(),
            vec![1.0, -2.0, std::f64::consts::FRAC_PI_2]
        );
        for bad in ["0:1:0", "0:1:x", "0:1", "0:1:2:3", "a,b"] {
            assert!(values(bad, "x").is_err(), "{bad}");
        }
    }

    #[test]
    fn the_last_axis_varies_fastest() {
        let axis = |name: &str, v: &[f64]| Axis {
            name: name.into(),
            what: What::Param,
            values: v.to_vec(),
        };
        let grid = points(&[axis("a", &[1.0, 2.0]), axis("b", &[3.0, 4.0, 5.0])]);
        assert_eq!(grid.len(), 6);
        assert_eq!(grid[0], vec![1.0, 3.0]);
        assert_eq!(grid[1], vec![1.0, 4.0]);
        assert_eq!(grid[3], vec![2.0, 3.0]);
    }
}
