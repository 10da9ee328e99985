//! The result of a simulation: samples at t = 0, dt, ..., and their CSV output.
//!
//! CSV columns: `t,q1..qN,qd1..qdN,qdd1..qddN,tau1..tauN,kinetic_energy,potential_energy,
//! total_energy` (joint *numbers*, whatever the model calls its joints). Numbers are written
//! in the shortest form that reads back to the same `f64` (plain decimal for
//! 1e-5 <= |x| < 1e16, scientific otherwise), so nothing is lost. Files are written
//! atomically: a temporary file in the same directory, fsync, rename.

use std::fmt::{self, Write as _};
use std::io::{self, Write};
use std::path::Path;

use crate::atomic::write_atomically;

use nalgebra::SVector;

use crate::scheme::IntegratorKind;
use crate::stops::StopHit;

/// Work done by the integrator over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntegratorStats {
    /// Steps taken (fixed-step schemes: the number of intervals).
    pub accepted_steps: usize,
    /// Steps rejected by the error control (always 0 for fixed-step schemes).
    pub rejected_steps: usize,
    /// Evaluations of the right-hand side (torque input + forward dynamics), including those
    /// that give the reported samples their `qdd` and `tau`.
    pub function_evaluations: usize,
}

/// The energy exchanged over a run, integrated by the integrator alongside the state (with
/// the same stages and weights as the state itself, so to the scheme's own order) rather
/// than from the samples afterwards: the energy balance
/// `E(end) - E(0) = input - friction - stops + drift` then measures the integrator's drift.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Work {
    /// Work of the input torques, `integral tau . qd dt`, J.
    pub input: f64,
    /// Energy dissipated by friction, `integral F(qd) . qd dt`, J (>= 0).
    pub friction: f64,
    /// Kinetic energy taken by joint-stop impacts, J (>= 0).
    pub stops: f64,
}

/// The state and derived quantities at one sample time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize> {
    /// Time (s), exactly `i * dt`.
    pub t: f64,
    /// Joint positions.
    pub q: SVector<f64, N>,
    /// Joint velocities.
    pub qd: SVector<f64, N>,
    /// Joint accelerations: forward dynamics at `(t, q, qd)` with torque `tau`.
    pub qdd: SVector<f64, N>,
    /// Joint torques applied at `(t, q, qd)`.
    pub tau: SVector<f64, N>,
    /// Kinetic energy T (J).
    pub kinetic_energy: f64,
    /// Potential energy P (J).
    pub potential_energy: f64,
}

impl<const N: usize> Sample<N> {
    /// T + P.
    #[inline]
    pub fn total_energy(&self) -> f64 {
        self.kinetic_energy + self.potential_energy
    }
}

/// A simulated run of an `N`-joint arm.
#[derive(Clone, PartialEq)]
pub struct Trajectory<const N: usize> {
    model_name: String,
    joint_names: Vec<String>,
    /// Joints in use (see [`crate::Dynamics::dof`]); the CSV and the names cover these.
    dof: usize,
    integrator: IntegratorKind,
    stats: IntegratorStats,
    samples: Vec<Sample<N>>,
    work: Work,
    stop_hits: Vec<StopHit>,
}

impl<const N: usize> Trajectory<N> {
    /// An empty trajectory with room for `capacity` samples (so that pushing does not
    /// allocate during a run).
    pub fn with_capacity(
        model_name: &str,
        joint_names: [&str; N],
        integrator: IntegratorKind,
        capacity: usize,
    ) -> Self {
        Trajectory {
            model_name: model_name.to_owned(),
            joint_names: joint_names.iter().map(|s| (*s).to_owned()).collect(),
            dof: N,
            integrator,
            stats: IntegratorStats::default(),
            samples: Vec::with_capacity(capacity),
            work: Work::default(),
            stop_hits: Vec::new(),
        }
    }

    /// Keeps only the first `dof` joints in the outputs (a padded arm's joints in use).
    pub fn with_dof(mut self, dof: usize) -> Self {
        self.dof = dof.min(N);
        self.joint_names.truncate(self.dof);
        self
    }

    /// Number of joints in use (`N` unless set by [`Trajectory::with_dof`]).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Appends a sample.
    #[inline]
    pub fn push(&mut self, sample: Sample<N>) {
        self.samples.push(sample);
    }

    /// Sets the integrator statistics.
    pub fn set_stats(&mut self, stats: IntegratorStats) {
        self.stats = stats;
    }

    /// Sets the energy exchanged over the run.
    pub fn set_work(&mut self, work: Work) {
        self.work = work;
    }

    /// The energy exchanged over the run, as the integrator integrated it.
    pub fn work(&self) -> Work {
        self.work
    }

    /// Records a joint-stop impact.
    pub fn push_stop_hit(&mut self, hit: StopHit) {
        self.stop_hits.push(hit);
    }

    /// The joint-stop impacts of the run, in time order.
    pub fn stop_hits(&self) -> &[StopHit] {
        &self.stop_hits
    }

    /// The samples, in time order.
    pub fn samples(&self) -> &[Sample<N>] {
        &self.samples
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when there is no sample.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The last sample, if any.
    pub fn last(&self) -> Option<&Sample<N>> {
        self.samples.last()
    }

    /// The model's name.
    pub fn model_name(&self) -> &str {
        &self.model_name
    }

    /// The model's joint names, base to tip.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The integrator that produced the run.
    pub fn integrator(&self) -> IntegratorKind {
        self.integrator
    }

    /// Work done by the integrator.
    pub fn stats(&self) -> IntegratorStats {
        self.stats
    }

    /// Sample times.
    pub fn times(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.t).collect()
    }

    fn series(&self, joint: usize, f: impl Fn(&Sample<N>) -> &SVector<f64, N>) -> Vec<f64> {
        if joint >= N {
            return Vec::new();
        }
        self.samples.iter().map(|s| f(s)[joint]).collect()
    }

    /// Positions of joint `joint` (0-based: joint 0 is `q1`); empty if `joint >= N`.
    pub fn joint_series(&self, joint: usize) -> Vec<f64> {
        self.series(joint, |s| &s.q)
    }

    /// Velocities of joint `joint` (0-based); empty if `joint >= N`.
    pub fn velocity_series(&self, joint: usize) -> Vec<f64> {
        self.series(joint, |s| &s.qd)
    }

    /// Accelerations of joint `joint` (0-based); empty if `joint >= N`.
    pub fn acceleration_series(&self, joint: usize) -> Vec<f64> {
        self.series(joint, |s| &s.qdd)
    }

    /// Torques on joint `joint` (0-based); empty if `joint >= N`.
    pub fn torque_series(&self, joint: usize) -> Vec<f64> {
        self.series(joint, |s| &s.tau)
    }

    /// Kinetic energy at each sample.
    pub fn kinetic_energy_series(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.kinetic_energy).collect()
    }

    /// Potential energy at each sample.
    pub fn potential_energy_series(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.potential_energy).collect()
    }

    /// Total energy at each sample.
    pub fn total_energy_series(&self) -> Vec<f64> {
        self.samples.iter().map(Sample::total_energy).collect()
    }

    /// Joint positions at each sample.
    pub fn positions(&self) -> Vec<SVector<f64, N>> {
        self.samples.iter().map(|s| s.q).collect()
    }

    /// The CSV header line (without newline).
    pub fn csv_header() -> String {
        Self::csv_header_for(N)
    }

    /// The CSV header line of `dof` joints.
    pub fn csv_header_for(dof: usize) -> String {
        let mut h = String::from("t");
        for prefix in ["q", "qd", "qdd", "tau"] {
            for i in 1..=dof {
                let _ = write!(h, ",{prefix}{i}");
            }
        }
        h.push_str(",kinetic_energy,potential_energy,total_energy");
        h
    }

    /// Writes the CSV (header and one line per sample) to `out`.
    pub fn write_csv_to<W: Write>(&self, out: W) -> io::Result<()> {
        self.write_csv_with_columns_to(out, &[], &[])
    }

    /// Writes the CSV with extra columns after the usual ones: `names[k]` heads column `k`,
    /// `columns[k][i]` is its value at sample `i` (a missing value is written as NaN).
    pub fn write_csv_with_columns_to<W: Write>(
        &self,
        mut out: W,
        names: &[String],
        columns: &[Vec<f64>],
    ) -> io::Result<()> {
        let mut header = Self::csv_header_for(self.dof);
        for name in names {
            header.push(',');
            header.push_str(name);
        }
        writeln!(out, "{header}")?;
        let mut line = String::with_capacity(32 * (4 * N + 4));
        for (k, s) in self.samples.iter().enumerate() {
            line.clear();
            push_number(&mut line, s.t);
            for v in [&s.q, &s.qd, &s.qdd, &s.tau] {
                for x in v.iter().take(self.dof) {
                    line.push(',');
                    push_number(&mut line, *x);
                }
            }
            for x in [s.kinetic_energy, s.potential_energy, s.total_energy()] {
                line.push(',');
                push_number(&mut line, x);
            }
            for c in columns.iter().take(names.len()) {
                line.push(',');
                push_number(&mut line, c.get(k).copied().unwrap_or(f64::NAN));
            }
            line.push('\n');
            out.write_all(line.as_bytes())?;
        }
        out.flush()
    }

    /// The CSV as a string.
    pub fn to_csv_string(&self) -> String {
        let mut buf = Vec::new();
        // Writing to a Vec cannot fail.
        let _ = self.write_csv_to(&mut buf);
        String::from_utf8(buf).unwrap_or_default()
    }

    /// [`Trajectory::write_csv_with_columns_to`] into `path`, atomically.
    pub fn write_csv_with_columns(
        &self,
        path: impl AsRef<Path>,
        names: &[String],
        columns: &[Vec<f64>],
    ) -> io::Result<()> {
        write_atomically(
            path.as_ref(),
            |w| self.write_csv_with_columns_to(w, names, columns),
            |e| e,
        )
    }

    /// Writes the CSV to `path` atomically: a temporary file next to it is written, synced
    /// and renamed over `path`, so a reader never sees a half-written file; on error the
    /// temporary file is removed and `path` is left as it was.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> io::Result<()> {
        write_atomically(path.as_ref(), |w| self.write_csv_to(w), |e| e)
    }
}

/// A summary (a full run would print thousands of samples, e.g. inside an error).
impl<const N: usize> fmt::Debug for Trajectory<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Trajectory")
            .field("model_name", &self.model_name)
            .field("joint_names", &self.joint_names)
            .field("dof", &self.dof)
            .field("integrator", &self.integrator)
            .field("stats", &self.stats)
            .field("len", &self.samples.len())
            .field("first", &self.samples.first())
            .field("last", &self.samples.last())
            .finish()
    }
}

/// Shortest round-trip text of `x`, without a 300-digit expansion for tiny or huge values.
fn push_number(out: &mut String, x: f64) {
    let a = x.abs();
    let _ = if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&a) {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}
