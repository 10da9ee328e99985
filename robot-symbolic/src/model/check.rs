//! Stage 2: semantic checks over a structurally complete model. Every problem is collected;
//! values are checked at the default parameter values.

use std::collections::HashMap;

use super::Model;
use super::diag::Diags;
use super::pexpr::name_offsets;
use super::schema::{Located, Sites};

/// Relative tolerance for "numerically equal" inertia entries.
const SYMMETRY_TOL: f64 = 1e-12;

pub(crate) fn check(model: &Model, sites: &Sites, diags: &mut Diags) {
    check_parameter_names(model, sites, diags);
    check_joint_names(model, sites, diags);
    let defined: Vec<&str> = model.parameters.iter().map(|p| p.name.as_str()).collect();
    let is_defined: std::collections::HashSet<&str> = defined.iter().copied().collect();
    let values: HashMap<&str, f64> = model
        .parameters
        .iter()
        .zip(&sites.params)
        .filter(|(_, s)| s.value_ok)
        .map(|(p, _)| (p.name.as_str(), p.value))
        .collect();
    let lookup = |name: &str| values.get(name).copied();

    // Value at the defaults of every expression that could be evaluated.
    let evaluated: Vec<Option<f64>> = sites
        .exprs
        .iter()
        .map(|loc| {
            let params = loc.expr.params();
            let unknown: Vec<&String> = params
                .iter()
                .filter(|p| !is_defined.contains(p.as_str()))
                .collect();
            for name in &unknown {
                diags.error(
                    name_site(loc, name),
                    format!(
                        "unknown parameter `{name}` in {}; {}",
                        loc.what,
                        defined_list(&defined)
                    ),
                );
            }
            // Parameters with a bad value were reported already.
            if !unknown.is_empty() || params.iter().any(|p| lookup(p).is_none()) {
                return None;
            }
            // Before anything else works on it: an exact constant too large to derive with.
            if let Err(e) = super::exact::check(&loc.expr) {
                diags.error(loc.site.span.clone(), format!("{}: {e}", loc.what));
                return None;
            }
            match loc.expr.eval(&lookup) {
                Ok(x) => Some(x),
                Err(msg) => {
                    diags.error(
                        loc.site.span.clone(),
                        format!(
                            "{} cannot be evaluated at the default parameter values: {msg}",
                            loc.what
                        ),
                    );
                    None
                }
            }
        })
        .collect();

    // Whether each link carries mass or inertia at the defaults (None: unknown).
    let mut carries: Vec<Option<bool>> = Vec::with_capacity(model.joints.len());
    for (i, (joint, js)) in model.joints.iter().zip(&sites.joints).enumerate() {
        let number = i + 1;
        let mass = js.mass.and_then(|m| evaluated[m]);
        let no_inertia = js.inertia_span.is_none()
            || js
                .inertia
                .iter()
                .flatten()
                .all(|k| k.and_then(|k| evaluated[k]) == Some(0.0));
        carries.push(match mass {
            Some(m) if m > 0.0 => Some(true),
            Some(_) if no_inertia => Some(false),
            Some(_) => Some(true),
            None => None,
        });
        if let (Some(m), Some(idx)) = (mass, js.mass)
            && m < 0.0
        {
            diags.error(
                sites.exprs[idx].site.span.clone(),
                format!(
                    "joint {number}: negative mass: `{}` is {m} at the default parameter values",
                    joint.mass
                ),
            );
        }
        for (idx, (what, expr)) in js
            .friction
            .iter()
            .zip([("viscous", &joint.viscous), ("coulomb", &joint.coulomb)])
        {
            if let Some(idx) = *idx
                && let Some(v) = evaluated[idx]
                && v < 0.0
            {
                diags.error(
                    sites.exprs[idx].site.span.clone(),
                    format!(
                        "joint {number}: negative {what} friction: `{expr}` is {v} at the default parameter values (friction dissipates: it must be >= 0)"
                    ),
                );
            }
        }
        let Some(inertia_span) = js.inertia_span.clone() else {
            continue;
        };
        let value = |r: usize, c: usize| js.inertia[r][c].and_then(|k| evaluated[k]);
        let mut symmetric = true;
        for (r, c) in [(0, 1), (0, 2), (1, 2)] {
            let (Some(upper), Some(lower)) = (js.inertia[r][c], js.inertia[c][r]) else {
                symmetric = false;
                continue;
            };
            let (eu, el) = (&sites.exprs[upper].expr, &sites.exprs[lower].expr);
            if eu == el {
                continue;
            }
            match (value(r, c), value(c, r)) {
                (Some(x), Some(y)) if close(x, y) => {}
                (Some(x), Some(y)) => {
                    symmetric = false;
                    diags.error(
                        sites.exprs[lower].site.span.clone(),
                        format!(
                            "joint {number}: inertia is not symmetric: inertia[{r}][{c}] = `{eu}` ({x}) but inertia[{c}][{r}] = `{el}` ({y})"
                        ),
                    );
                }
                _ => symmetric = false,
            }
        }
        let mut tensor = [[0.0; 3]; 3];
        for (r, row) in tensor.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate() {
                match value(r, c) {
                    Some(x) => *cell = x,
                    None => symmetric = false,
                }
            }
        }
        if !symmetric {
            continue;
        }
        let nonzero = tensor.iter().flatten().any(|x| *x != 0.0);
        if mass == Some(0.0) && nonzero {
            diags.warning(
                inertia_span.clone(),
                format!("joint {number}: the link has zero mass but a nonzero rotational inertia"),
            );
        }
        if nonzero && let Some((fault, shown)) = inertia_fault(tensor) {
            match fault {
                InertiaFault::NegativeMoment => diags.error(
                    inertia_span,
                    format!(
                        "joint {number}: the inertia has a negative principal moment (principal moments {shown})"
                    ),
                ),
                InertiaFault::Triangle => diags.warning(
                    inertia_span,
                    format!(
                        "joint {number}: the principal moments of inertia ({shown}) violate the triangle inequality I1 + I2 >= I3; no rigid body has this inertia"
                    ),
                ),
            }
        }
    }

    // Links from some joint to the tip that carry nothing: that joint moves no mass, so
    // M(q) is singular at every q and forward dynamics is undefined.
    let mut empty_tail = None;
    for i in (0..carries.len()).rev() {
        if carries[i] != Some(false) {
            break;
        }
        empty_tail = Some(i);
    }
    if let Some(i) = empty_tail {
        let n = carries.len();
        let which = if i + 1 == n {
            format!("link {n} (the last) carries")
        } else {
            format!("links {}..{n} carry", i + 1)
        };
        diags.warning(
            sites.joints[i].table.clone(),
            format!(
                "{which} no mass and no inertia at the default parameter values: joint {} moves nothing, so M(q) is singular for every q (the equations derive, but forward dynamics and simulate fail)",
                i + 1
            ),
        );
    }

    let used: std::collections::HashSet<String> =
        sites.exprs.iter().flat_map(|l| l.expr.params()).collect();
    for (p, s) in model.parameters.iter().zip(&sites.params) {
        if !used.contains(&p.name) {
            diags.warning(
                s.name.clone(),
                format!("parameter `{}` is defined but never used", p.name),
            );
        }
    }
}

/// Names no parameter nor joint variable may take: the constant, the time, the functions.
const RESERVED: &[&str] = &["pi", "t", "sin", "cos", "tan", "sqrt"];

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Whether `name` is `prefix` followed by one or more digits.
fn is_numbered(name: &str, prefix: &str) -> bool {
    name.strip_prefix(prefix)
        .is_some_and(|rest| !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit()))
}

/// Why `name` cannot be a symbol name, if it cannot.
pub(crate) fn bad_symbol_name(name: &str) -> Option<&'static str> {
    if !is_identifier(name) {
        Some("names must be identifiers ([A-Za-z_][A-Za-z0-9_]*)")
    } else if RESERVED.contains(&name) {
        Some("`pi`, `t`, `sin`, `cos`, `tan` and `sqrt` are reserved")
    } else if is_numbered(name, "qd") || is_numbered(name, "qdd") {
        Some("names qd<digits> and qdd<digits> are reserved for joint velocities and accelerations")
    } else {
        None
    }
}

/// Why `name` cannot be a parameter name, if it cannot.
pub(crate) fn bad_parameter_name(name: &str) -> Option<&'static str> {
    bad_symbol_name(name).or_else(|| {
        is_numbered(name, "q").then_some("names q<digits> are reserved for joint variables")
    })
}

fn check_parameter_names(model: &Model, sites: &Sites, diags: &mut Diags) {
    for (p, s) in model.parameters.iter().zip(&sites.params) {
        if let Some(why) = bad_parameter_name(&p.name) {
            diags.error(
                s.name.clone(),
                format!("bad parameter name `{}`: {why}", p.name),
            );
        }
    }
}

fn check_joint_names(model: &Model, sites: &Sites, diags: &mut Diags) {
    // First joint of each name, and the well-named parameters: hashed, so that a file of
    // 100,000 joints is checked in linear time.
    let mut first_of: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    let parameter_names: std::collections::HashSet<&str> = model
        .parameters
        .iter()
        // A clash with a badly named parameter was reported with that parameter.
        .filter(|p| bad_parameter_name(&p.name).is_none())
        .map(|p| p.name.as_str())
        .collect();
    for (i, (joint, js)) in model.joints.iter().zip(&sites.joints).enumerate() {
        let number = i + 1;
        let span = js.name.clone().unwrap_or_else(|| js.table.clone());
        let earlier = *first_of.entry(joint.name.as_str()).or_insert(i);
        if let Some(why) = bad_symbol_name(&joint.name) {
            diags.error(
                span,
                format!("joint {number}: bad joint name `{}`: {why}", joint.name),
            );
            continue;
        }
        if earlier < i {
            let first = earlier;
            let defaulted = if js.name.is_none() {
                " (the default name of this joint)"
            } else {
                ""
            };
            diags.error(
                span,
                format!(
                    "joint {number}: duplicate joint name `{}`{defaulted}; joint {} has it already",
                    joint.name,
                    first + 1
                ),
            );
        } else if parameter_names.contains(joint.name.as_str()) {
            diags.error(
                span,
                format!(
                    "joint {number}: joint name `{}` is also the name of a parameter",
                    joint.name
                ),
            );
        }
    }
}

/// Where `name` first appears inside the expression (the whole value for a TOML number).
fn name_site(loc: &Located, name: &str) -> std::ops::Range<usize> {
    loc.text
        .as_deref()
        .and_then(|text| name_offsets(text).into_iter().find(|(n, _)| n == name))
        .map(|(_, offset)| loc.site.at(offset))
        .map(|r| r.start..r.start + name.len())
        .unwrap_or_else(|| loc.site.span.clone())
}

fn defined_list(defined: &[&str]) -> String {
    if defined.is_empty() {
        "the model defines no parameters (add them under `[parameters]`)".to_owned()
    } else {
        format!("defined: {}", defined.join(", "))
    }
}

/// Inertias up to this size (kg m^2) count as round-off: a body of 1 microgram and 30
/// micrometres has more; exporters write 1e-20 and 2.4e-35 for zero.
pub(crate) const INERTIA_ROUNDOFF: f64 = 1e-15;

/// What no rigid body's inertia has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum InertiaFault {
    /// A principal moment below zero.
    NegativeMoment,
    /// Principal moments I1 + I2 < I3.
    Triangle,
}

/// The fault of a symmetric inertia tensor, if any, with its principal moments as text.
///
/// The tolerance is relative to the body's own scale (1e-9 of its largest principal moment)
/// plus [`INERTIA_ROUNDOFF`], so that round-off-level entries (an exporter's `ixz="2.4e-35"`
/// on an otherwise zero tensor) are taken for the zeros they are.
pub(crate) fn inertia_fault(tensor: [[f64; 3]; 3]) -> Option<(InertiaFault, String)> {
    let mut m = symmetric_eigenvalues(tensor);
    m.sort_by(f64::total_cmp);
    let scale = m[0].abs().max(m[2].abs());
    let tol = 1e-9 * scale + INERTIA_ROUNDOFF;
    let fault = if m[0] < -tol {
        InertiaFault::NegativeMoment
    } else if m[0] + m[1] < m[2] - tol {
        InertiaFault::Triangle
    } else {
        return None;
    };
    Some((fault, super::decimal::list(&m)))
}

fn close(x: f64, y: f64) -> bool {
    (x - y).abs() <= SYMMETRY_TOL * x.abs().max(y.abs())
}

/// Eigenvalues of a symmetric 3x3 matrix by cyclic Jacobi rotations (robust, and 3x3 needs
/// only a handful of sweeps).
fn symmetric_eigenvalues(mut a: [[f64; 3]; 3]) -> [f64; 3] {
    for _sweep in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let diag = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-30 * diag.max(f64::MIN_POSITIVE) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A <- J^T A J with the rotation J in the (p, q) plane.
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (row_p, row_q) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * row_p[k] - s * row_q[k];
                a[q][k] = s * row_p[k] + c * row_q[k];
            }
        }
    }
    [a[0][0], a[1][1], a[2][2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_eigenvalues() {
        let mut ev = symmetric_eigenvalues([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        ev.sort_by(f64::total_cmp);
        for (got, want) in ev.iter().zip([1.0, 3.0, 5.0]) {
            assert!((got - want).abs() < 1e-12, "{ev:?}");
        }
        let mut ev = symmetric_eigenvalues([[4.0, 1.0, 2.0], [1.0, 3.0, 0.5], [2.0, 0.5, 1.0]]);
        ev.sort_by(f64::total_cmp);
        let trace: f64 = ev.iter().sum();
        assert!((trace - 8.0).abs() < 1e-12);
        // det = 4(3 - 0.25) - 1(1 - 1) + 2(0.5 - 6) = 11 - 11 = 0
        assert!(ev[0].abs() < 1e-12, "{ev:?}");
    }
}
