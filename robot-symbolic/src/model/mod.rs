//! Model files: the schema of a serial arm (DH table, masses, centres of mass, inertias,
//! friction, gravity), its validation, and diagnostics with file, line and column.
//!
//! Loading is a staged pipeline in the style of serde_derive's internals:
//!
//! 1. TOML syntax, by toml's spanned parser (stops at the first syntax error);
//! 2. `schema`: the document's structure, walked by hand so that every unknown key, missing
//!    field and wrong type is reported at its own position in one pass;
//! 3. `check`: semantic checks (unknown parameters, values at the defaults, negative mass,
//!    inertia symmetry and plausibility, names), all collected.
//!
//! A file is accepted when there are no errors; warnings come back with the model in
//! [`Loaded`].
//!
//! ```
//! use robot_symbolic::model::Model;
//! let src = r#"
//! name = "pendulum"
//! dh = "standard"
//! gravity = [0, "-g", 0]
//! [parameters]
//! l = 0.5 # length [m]
//! m = 1.0
//! g = 9.81
//! [[joints]]
//! type = "revolute"
//! a = "l"
//! alpha = 0
//! d = 0
//! theta = 0
//! mass = "m"
//! "#;
//! let loaded = Model::parse(src, "pendulum.toml").unwrap();
//! assert_eq!(loaded.model.joints[0].name, "q1");
//! assert_eq!(loaded.model.parameter("l").unwrap().doc.as_deref(), Some("length [m]"));
//! ```

mod check;
mod decimal;
mod diag;
pub mod exact;
pub mod frame;
mod pexpr;
mod schema;
mod urdf;
mod write;

use std::collections::HashMap;
use std::path::Path;

pub use diag::{Diagnostic, ModelErrors, Severity};
pub use pexpr::{EvalError, Func, MAX_TREE_DEPTH, PExpr, PExprError, PExprErrorKind, excerpt};
pub use urdf::MAX_MODEL_FILE_BYTES;

/// Where the link frames sit relative to the joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DhConvention {
    /// Standard (distal) DH, as in Spong: frame i at the far end of link i, on joint i+1's
    /// axis; T(i-1, i) = Rz(theta) Tz(d) Tx(a) Rx(alpha).
    Standard,
    /// Modified (proximal) DH, as in Craig: frame i on joint i's axis;
    /// T(i-1, i) = Rx(alpha) Tx(a) Rz(theta) Tz(d).
    Modified,
}

/// The kind of a joint, which fixes its joint variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about z: the joint variable is added to `theta`.
    Revolute,
    /// Translation along z: the joint variable is added to `d`.
    Prismatic,
}

/// A named model parameter with its default value.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The name used in expressions.
    pub name: String,
    /// The default value.
    pub value: f64,
    /// The value as text, as [`PExpr::Num`] would hold it: the decimal digits for a TOML
    /// integer, Rust's shortest round-trip `format!("{}", x)` (never an exponent) for a float;
    /// with a leading `-` for negative values (where a `PExpr` would have `Neg(Num(..))`).
    pub value_text: String,
    /// The table's `doc`, else the trailing `# comment` on the parameter's line.
    pub doc: Option<String>,
}

impl Parameter {
    /// The value as an expression: `Num(value_text)`, or `Neg(Num(..))` when negative.
    pub fn value_expr(&self) -> PExpr {
        match self.value_text.strip_prefix('-') {
            Some(digits) => PExpr::Neg(Box::new(PExpr::Num(digits.to_owned()))),
            None => PExpr::Num(self.value_text.clone()),
        }
    }
}

/// A row of the DH table, in the model's [`DhConvention`].
#[derive(Clone, Debug, PartialEq)]
pub struct DhRow {
    /// Link length.
    pub a: PExpr,
    /// Link twist.
    pub alpha: PExpr,
    /// Link offset; for a prismatic joint, the constant added to the joint variable.
    pub d: PExpr,
    /// Joint angle; for a revolute joint, the constant added to the joint variable.
    pub theta: PExpr,
}

/// A joint placed by a general frame, as URDF places it.
///
/// The joint frame sits at `xyz` in the previous link's frame, rotated by `rpy`
/// (fixed-axis roll, pitch, yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)`). The joint turns about,
/// or slides along, `axis` (given in the joint frame), and the link frame is the joint
/// frame moved by the joint: at q = 0 the two coincide.
#[derive(Clone, Debug, PartialEq)]
pub struct JointFrame {
    /// Origin of the joint frame in the previous link's frame.
    pub xyz: [PExpr; 3],
    /// Roll, pitch, yaw of the joint frame relative to the previous link's frame.
    pub rpy: [PExpr; 3],
    /// The joint axis in the joint frame: plain numbers, not all zero (normalized when
    /// lowered).
    pub axis: [PExpr; 3],
}

/// Where a joint sits relative to the previous link's frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    /// A row of the DH table (`a`, `alpha`, `d`, `theta`), in the model's `dh` convention.
    Dh(DhRow),
    /// A general frame (`origin = { xyz, rpy }`, `axis`).
    Frame(JointFrame),
}

/// A joint's limits, as URDF's `<limit>` gives them; each is optional. They are reported
/// when a run leaves them, never enforced.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Limits {
    /// Lowest position (rad or m).
    pub lower: Option<f64>,
    /// Highest position (rad or m).
    pub upper: Option<f64>,
    /// Highest speed magnitude (rad/s or m/s).
    pub velocity: Option<f64>,
    /// Highest torque or force magnitude (N m or N).
    pub effort: Option<f64>,
}

impl Limits {
    /// Whether no limit is given.
    pub fn is_empty(&self) -> bool {
        *self == Limits::default()
    }
}

/// One joint and the link after it. Lengths in m, angles in rad, masses in kg.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint variable's name (default `q{i}`, 1-based).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// A DH row or a general frame.
    pub placement: Placement,
    /// The link's mass.
    pub mass: PExpr,
    /// The centre of mass in the link frame.
    pub com: [PExpr; 3],
    /// The inertia tensor about the centre of mass, link-frame axes (zeros: point mass).
    /// Validated symmetric.
    pub inertia: [[PExpr; 3]; 3],
    /// Viscous friction coefficient (torque per joint velocity).
    pub viscous: PExpr,
    /// Coulomb friction magnitude (torque times sign of the joint velocity, sign(0) = 0).
    pub coulomb: PExpr,
    /// Position, velocity and effort limits (reported, not enforced).
    pub limits: Limits,
}

impl Joint {
    /// The DH row, if the joint is placed by one.
    pub fn dh_row(&self) -> Option<&DhRow> {
        match &self.placement {
            Placement::Dh(row) => Some(row),
            Placement::Frame(_) => None,
        }
    }
}

/// The end-effector frame in the last link's frame (`tool = { xyz, rpy }`): a URDF tip
/// link past the last moving joint, a tool centre point.
#[derive(Clone, Debug, PartialEq)]
pub struct Tool {
    /// Origin of the end-effector frame in the last link's frame.
    pub xyz: [PExpr; 3],
    /// Its roll, pitch, yaw relative to the last link's frame.
    pub rpy: [PExpr; 3],
}

/// A validated arm model.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The model's name.
    pub name: String,
    /// Free text about the model.
    pub description: Option<String>,
    /// Which DH convention the joints placed by DH rows use; `None` (`dh = "none"`): every
    /// joint is placed by a general frame.
    pub dh: Option<DhConvention>,
    /// Acceleration of gravity in the base frame, m/s^2 (e.g. `[0, -g, 0]` with y up).
    pub gravity: [PExpr; 3],
    /// Parameters in file order.
    pub parameters: Vec<Parameter>,
    /// Joints from base to tip; never empty.
    pub joints: Vec<Joint>,
    /// The end-effector frame in the last link's frame; `None`: the last link's frame.
    pub tool: Option<Tool>,
}

/// A model accepted with possibly some warnings.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// The model.
    pub model: Model,
    /// Warnings (severity [`Severity::Warning`]), in source order.
    pub warnings: Vec<Diagnostic>,
    /// A URDF's end-effector link and how it was chosen; `None` for a TOML model file (its
    /// end effector is the `tool` frame, else the last link's frame).
    pub end_effector: Option<EndEffector>,
}

/// The URDF link whose frame is the model's end effector (the frame of `ee_position`, the
/// end-effector pose and the Jacobian).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EndEffector {
    /// The link (the chain's tip).
    pub link: String,
    /// Whether it was asked for (`--tip`), rather than chosen by default.
    pub given: bool,
    /// The child of the chain's last movable joint: `link` itself, or the link that `link`
    /// is fixed to (a tool frame past it).
    pub last_moving: String,
    /// For a default choice: the links fixed below `link` (through fixed joints only),
    /// which `--tip` can choose instead (the UR5's `ee_link` and `tool0`).
    pub fixed_beyond: Vec<String>,
}

impl Model {
    /// Parses and validates a model file's text. `path` is used only in diagnostics.
    ///
    /// On failure all errors found are returned (a TOML syntax error stops at itself).
    pub fn parse(source: &str, path: &str) -> Result<Loaded, ModelErrors> {
        let mut diags = diag::Diags::new(source, path);
        let root = match toml::de::DeTable::parse(source) {
            Ok(root) => root,
            Err(err) => {
                let span = err.span().unwrap_or(0..0);
                diags.error(
                    span,
                    format!("TOML syntax error: {}", err.message().trim_end()),
                );
                return Err(ModelErrors(diags.finish().0));
            }
        };
        let (model, sites) = schema::build(source, &root, &mut diags);
        check::check(&model, &sites, &mut diags);
        let has_errors = diags.has_errors();
        let (errors, warnings) = diags.finish();
        if has_errors {
            Err(ModelErrors(errors))
        } else {
            Ok(Loaded {
                model,
                warnings,
                end_effector: None,
            })
        }
    }

    /// Reads and parses a model file; an unreadable file is an error naming the path.
    pub fn load(path: &Path) -> Result<Loaded, ModelErrors> {
        let shown = path.display().to_string();
        match std::fs::read_to_string(path) {
            Ok(source) => Model::parse(&source, &shown),
            Err(err) => Err(ModelErrors(vec![Diagnostic {
                path: shown.clone(),
                line: 0,
                column: 0,
                message: format!("cannot read model file `{shown}`: {err}"),
                severity: Severity::Error,
                span: 0..0,
            }])),
        }
    }

    /// The parameter of that name.
    pub fn parameter(&self, name: &str) -> Option<&Parameter> {
        self.parameters.iter().find(|p| p.name == name)
    }

    /// Changes a parameter's default value (and its `value_text`).
    ///
    /// Only the name and finiteness are checked; the model is not re-validated (a negative
    /// mass, say, is then the caller's business).
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), SetParameterError> {
        if !value.is_finite() {
            return Err(SetParameterError::NotFinite {
                name: name.to_owned(),
                value,
            });
        }
        let known: Vec<String> = self.parameters.iter().map(|p| p.name.clone()).collect();
        let Some(p) = self.parameters.iter_mut().find(|p| p.name == name) else {
            return Err(SetParameterError::Unknown {
                name: name.to_owned(),
                known,
            });
        };
        p.value = value;
        p.value_text = format!("{}", if value == 0.0 { 0.0 } else { value });
        Ok(())
    }

    /// What is physically impossible at the parameters' current values (after
    /// [`Model::set_parameter`]): a negative mass or a negative viscous or Coulomb friction
    /// coefficient, one message per joint and quantity.
    pub fn value_errors(&self) -> Vec<String> {
        let lookup = self.parameter_values();
        let mut out = Vec::new();
        for (i, j) in self.joints.iter().enumerate() {
            for (what, e) in [
                ("mass", &j.mass),
                ("viscous friction", &j.viscous),
                ("coulomb friction", &j.coulomb),
            ] {
                if let Ok(v) = e.eval(&lookup)
                    && v < 0.0
                {
                    out.push(format!(
                        "joint {} ({}): negative {what}: `{}` is {v} (it must be >= 0)",
                        i + 1,
                        j.name,
                        excerpt(&e.to_string())
                    ));
                }
            }
        }
        out
    }

    /// A lookup of the parameters' current values, as [`PExpr::eval`] takes it:
    /// `expr.eval(&model.parameter_values())`.
    pub fn parameter_values(&self) -> impl Fn(&str) -> Option<f64> + '_ {
        move |name| self.parameter(name).map(|p| p.value)
    }

    /// The parameters' current values by name (an owned copy, e.g. to vary some).
    pub fn parameter_map(&self) -> HashMap<String, f64> {
        self.parameters
            .iter()
            .map(|p| (p.name.clone(), p.value))
            .collect()
    }
}

/// Why [`Model::set_parameter`] refused a value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetParameterError {
    /// The value is infinite or NaN.
    #[error("parameter `{name}`: {value} is not a finite number")]
    NotFinite {
        /// The parameter.
        name: String,
        /// The value refused.
        value: f64,
    },
    /// The model has no parameter of that name.
    #[error("unknown parameter `{name}`; {}", known_parameters(.known))]
    Unknown {
        /// The name asked for.
        name: String,
        /// The model's parameters, in file order.
        known: Vec<String>,
    },
}

/// `the model has: a, b` (or that it has none), for messages.
fn known_parameters(known: &[String]) -> String {
    if known.is_empty() {
        "the model has no parameters".to_owned()
    } else {
        format!("the model has: {}", known.join(", "))
    }
}
