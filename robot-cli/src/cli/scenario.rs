//! Scenario files: the settings of a `simulate` run in TOML, so that a run can be named,
//! shipped (`scenarios/`) and repeated. Command-line flags override them.
//!
//! ```toml
//! description = "sine torque on joint 2, no gravity"
//! model = "planar_2r"          # a built-in name, or a model file relative to this file
//! integrator = "lecture-euler"
//! dt = 0.01
//! duration = 12
//! tau = ["0", "0.5*sin(t)"]    # one expression per joint (t, q1.., qd1..)
//! q0 = [0, 0]                  # numbers or constant expressions ("pi/2")
//! qd0 = [0, 0]
//! set = { g = 0 }              # parameter overrides
//! ```
//!
//! Also `friction = "exact" | "stick-slip" | "smooth"`, `friction_scale`, `rtol`, `atol`, `every`,
//! `rest_tol` and `limits = "stop" | "report"`, as the flags of the same names. Unknown keys are errors; every error names
//! the file, line and column.
//!
//! `robot-sim track` reads the same files plus its own keys (`simulate` refuses them):
//!
//! ```toml
//! from = ["-pi/2", 0]          # start of the move (the arm starts there at rest)
//! to = [0, 0]                  # target
//! via = [[-0.8, 0.6]]          # optional intermediate points
//! move_time = 2
//! profile = "quintic"          # cubic, trapezoid
//! controller = "computed-torque"   # pd-gravity, pd, feedforward
//! kp = [100, 100]
//! kd = [20, 20]
//! tau_max = [50, 20]           # optional torque saturation per joint
//! controller_set = { m2 = 1.2 }    # the controller's model differs from the plant
//! ```

use super::args::{CliError, number};
use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};
use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// A value with the place it came from (`file:line:col (key)`), for error messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Located<T> {
    /// The value.
    pub value: T,
    /// Where it was written.
    pub at: String,
}

/// The settings of a scenario file; `None` where the file says nothing.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scenario {
    /// The file.
    pub path: PathBuf,
    /// Free text about the run.
    pub description: Option<String>,
    /// The model as written (built-in name or path relative to the scenario's directory).
    pub model: Option<Located<String>>,
    /// Integrator name (checked by the caller).
    pub integrator: Option<Located<String>>,
    /// Step, s.
    pub dt: Option<Located<f64>>,
    /// Simulated time, s.
    pub duration: Option<Located<f64>>,
    /// Torque expressions, one per joint.
    pub tau: Option<Located<Vec<String>>>,
    /// Initial joint positions.
    pub q0: Option<Located<Vec<f64>>>,
    /// Initial joint velocities.
    pub qd0: Option<Located<Vec<f64>>>,
    /// Parameter overrides, in name order.
    pub set: Vec<(String, Located<f64>)>,
    /// Friction law name (checked by the caller).
    pub friction: Option<Located<String>>,
    /// Smooth friction velocity scale.
    pub friction_scale: Option<Located<f64>>,
    /// rk45 relative tolerance.
    pub rtol: Option<Located<f64>>,
    /// rk45 absolute tolerance.
    pub atol: Option<Located<f64>>,
    /// GIF frame stride.
    pub every: Option<Located<usize>>,
    /// Speed below which the arm counts as at rest.
    pub rest_tol: Option<Located<f64>>,
    /// What the joints' position limits are: `stop` or `report`.
    pub limits: Option<Located<String>>,
    /// `track`: start of the move.
    pub from: Option<Located<Vec<f64>>>,
    /// `track`: target of the move.
    pub to: Option<Located<Vec<f64>>>,
    /// `track`: intermediate points.
    pub via: Vec<Located<Vec<f64>>>,
    /// `track`: duration of the move, s.
    pub move_time: Option<Located<f64>>,
    /// `track`: profile name (checked by the caller).
    pub profile: Option<Located<String>>,
    /// `track`: controller name (checked by the caller).
    pub controller: Option<Located<String>>,
    /// `track`: proportional gains.
    pub kp: Option<Located<Vec<f64>>>,
    /// `track`: derivative gains.
    pub kd: Option<Located<Vec<f64>>>,
    /// `track`: torque limits.
    pub tau_max: Option<Located<Vec<f64>>>,
    /// `track`: the controller model's parameter overrides, in name order.
    pub controller_set: Vec<(String, Located<f64>)>,
}

impl Scenario {
    /// Where the file sets a key that only `track` reads (the first such key), if it does.
    pub fn track_setting(&self) -> Option<&str> {
        let lists = [&self.from, &self.to, &self.kp, &self.kd, &self.tau_max];
        let strings = [&self.profile, &self.controller];
        lists
            .into_iter()
            .flatten()
            .map(|l| l.at.as_str())
            .chain(strings.into_iter().flatten().map(|l| l.at.as_str()))
            .chain(self.move_time.iter().map(|l| l.at.as_str()))
            .chain(self.via.iter().map(|l| l.at.as_str()))
            .chain(self.controller_set.iter().map(|(_, l)| l.at.as_str()))
            .next()
    }

    /// The directory relative model paths are resolved against.
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new(""))
    }
}

/// A number written as a TOML number or as a constant expression string (`"pi/2"`).
#[derive(Debug, Clone, PartialEq)]
enum Num {
    Value(f64),
    Text(String),
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Num;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or an expression string")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num::Value(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num::Value(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Num, E> {
                Ok(Num::Value(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Num, E> {
                Ok(Num::Text(v.to_owned()))
            }
        }
        d.deserialize_any(V)
    }
}

impl Num {
    /// As a number (expressions evaluated); `at` names it in errors.
    fn number(&self, at: &str) -> Result<f64, CliError> {
        match self {
            Num::Value(v) if v.is_finite() => Ok(*v),
            Num::Value(v) => Err(CliError::input(format!("{at}: {v} is not a finite number"))),
            Num::Text(t) => number(t, at),
        }
    }

    /// As a torque expression (numbers written back as text).
    fn expression(&self) -> String {
        match self {
            Num::Value(v) => format!("{v:?}"),
            Num::Text(t) => t.clone(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    description: Option<String>,
    model: Option<Spanned<String>>,
    integrator: Option<Spanned<String>>,
    dt: Option<Spanned<Num>>,
    duration: Option<Spanned<Num>>,
    tau: Option<Spanned<Vec<Num>>>,
    q0: Option<Spanned<Vec<Spanned<Num>>>>,
    qd0: Option<Spanned<Vec<Spanned<Num>>>>,
    set: Option<BTreeMap<String, Spanned<Num>>>,
    friction: Option<Spanned<String>>,
    friction_scale: Option<Spanned<Num>>,
    rtol: Option<Spanned<Num>>,
    atol: Option<Spanned<Num>>,
    every: Option<Spanned<usize>>,
    rest_tol: Option<Spanned<Num>>,
    limits: Option<Spanned<String>>,
    from: Option<Spanned<Vec<Spanned<Num>>>>,
    to: Option<Spanned<Vec<Spanned<Num>>>>,
    via: Option<Vec<Spanned<Vec<Spanned<Num>>>>>,
    move_time: Option<Spanned<Num>>,
    profile: Option<Spanned<String>>,
    controller: Option<Spanned<String>>,
    kp: Option<Spanned<Vec<Spanned<Num>>>>,
    kd: Option<Spanned<Vec<Spanned<Num>>>>,
    tau_max: Option<Spanned<Vec<Spanned<Num>>>>,
    controller_set: Option<BTreeMap<String, Spanned<Num>>>,
}

/// 1-based line and column (in characters) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Reads and checks a scenario file.
pub fn load(path: &Path) -> Result<Scenario, CliError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("cannot read scenario file `{shown}`: {e}")))?;
    parse(&text, path)
}

/// Parses a scenario file's text; `path` names it in errors and anchors relative paths.
pub fn parse(text: &str, path: &Path) -> Result<Scenario, CliError> {
    let shown = path.display().to_string();
    let at = |span: Range<usize>, key: &str| {
        let (l, c) = line_col(text, span.start);
        format!("{shown}:{l}:{c}: {key}")
    };
    let raw: Raw = toml::from_str(text).map_err(|e| {
        let (l, c) = line_col(text, e.span().map_or(0, |s| s.start));
        CliError::input(format!("{shown}:{l}:{c}: {}", e.message().trim_end()))
    })?;
    let num = |v: Option<Spanned<Num>>, key: &str| -> Result<Option<Located<f64>>, CliError> {
        v.map(|s| {
            let at = at(s.span(), key);
            Ok(Located {
                value: s.get_ref().number(&at)?,
                at,
            })
        })
        .transpose()
    };
    let string = |v: Option<Spanned<String>>, key: &str| {
        v.map(|s| Located {
            at: at(s.span(), key),
            value: s.into_inner(),
        })
    };
    let list = |v: Option<Spanned<Vec<Spanned<Num>>>>, key: &str| -> Result<_, CliError> {
        v.map(|s| {
            let whole = at(s.span(), key);
            let value = s
                .into_inner()
                .into_iter()
                .enumerate()
                .map(|(i, x)| {
                    x.get_ref()
                        .number(&at(x.span(), &format!("{key}[{}]", i + 1)))
                })
                .collect::<Result<Vec<f64>, CliError>>()?;
            Ok(Located { value, at: whole })
        })
        .transpose()
    };
    let mut set = Vec::new();
    for (name, v) in raw.set.unwrap_or_default() {
        let here = at(v.span(), &format!("set.{name}"));
        let value = v.get_ref().number(&here)?;
        set.push((name, Located { value, at: here }));
    }
    let mut controller_set = Vec::new();
    for (name, v) in raw.controller_set.unwrap_or_default() {
        let here = at(v.span(), &format!("controller_set.{name}"));
        let value = v.get_ref().number(&here)?;
        controller_set.push((name, Located { value, at: here }));
    }
    let mut via = Vec::new();
    for (k, p) in raw.via.unwrap_or_default().into_iter().enumerate() {
        if let Some(l) = list(Some(p), &format!("via[{}]", k + 1))? {
            via.push(l);
        }
    }
    Ok(Scenario {
        path: path.to_path_buf(),
        description: raw.description,
        model: string(raw.model, "model"),
        integrator: string(raw.integrator, "integrator"),
        dt: num(raw.dt, "dt")?,
        duration: num(raw.duration, "duration")?,
        tau: raw.tau.map(|s| Located {
            at: at(s.span(), "tau"),
            value: s.get_ref().iter().map(Num::expression).collect(),
        }),
        q0: list(raw.q0, "q0")?,
        qd0: list(raw.qd0, "qd0")?,
        set,
        friction: string(raw.friction, "friction"),
        friction_scale: num(raw.friction_scale, "friction_scale")?,
        rtol: num(raw.rtol, "rtol")?,
        atol: num(raw.atol, "atol")?,
        every: raw.every.map(|s| Located {
            at: at(s.span(), "every"),
            value: *s.get_ref(),
        }),
        rest_tol: num(raw.rest_tol, "rest_tol")?,
        limits: string(raw.limits, "limits"),
        from: list(raw.from, "from")?,
        to: list(raw.to, "to")?,
        via,
        move_time: num(raw.move_time, "move_time")?,
        profile: string(raw.profile, "profile"),
        controller: string(raw.controller, "controller"),
        kp: list(raw.kp, "kp")?,
        kd: list(raw.kd, "kd")?,
        tau_max: list(raw.tau_max, "tau_max")?,
        controller_set,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Result<Scenario, CliError> {
        parse(text, Path::new("s.toml"))
    }

    #[test]
    fn reads_every_key() {
        let s = p(
            "description = \"x\"\nmodel = \"planar_2r\"\ndt = 0.01\nduration = 12\n\
                   tau = [\"0\", \"0.5*sin(t)\"]\nq0 = [\"pi/2\", -1]\nset = { g = -9.81 }\n",
        )
        .unwrap();
        assert_eq!(s.dt.unwrap().value, 0.01);
        assert_eq!(s.duration.unwrap().value, 12.0);
        assert_eq!(s.tau.unwrap().value, vec!["0", "0.5*sin(t)"]);
        let q0 = s.q0.unwrap();
        assert!((q0.value[0] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(q0.at, "s.toml:6:6: q0");
        assert_eq!(s.set[0].0, "g");
        assert_eq!(s.set[0].1.value, -9.81);
    }

    #[test]
    fn errors_name_line_and_column() {
        let e = p("dt = 0.01\nbogus = 1\n").unwrap_err().message;
        assert!(e.starts_with("s.toml:2:1:") && e.contains("bogus"), "{e}");
        let e = p("dt = 0.01\nq0 = [0, \"x+\"]\n").unwrap_err().message;
        assert!(e.starts_with("s.toml:2:10: q0[2]"), "{e}");
        let e = p("dt = [\n").unwrap_err().message;
        assert!(e.starts_with("s.toml:"), "{e}");
        let e = p("every = -3\n").unwrap_err().message;
        assert!(e.starts_with("s.toml:1:9:"), "{e}");
    }
}
