//! URDF import: a robot description's serial chain as a [`Model`].
//!
//! The pipeline, each stage reporting every problem it finds at its line and column:
//!
//! 1. XML, by roxmltree (size and node limits first; a syntax error stops here);
//! 2. `tree`: the `<link>` and `<joint>` elements directly under `<robot>`, their numbers
//!    with their texts, connected into a tree (one root, one parent per link, no cycle);
//! 3. `chain`: the chain from the root to the tip, fixed joints composed into the movable
//!    joints' origins and the tool frame, everything off the chain lumped onto it
//!    (`rigid`: the f64 rigid-body math);
//! 4. `emit`: the [`Model`]: one general-frame joint per movable joint (`dh = "none"`),
//!    a mass parameter per link, gravity `-g` along z.
//!
//! Numbers that need no arithmetic keep the URDF's decimal text, so that an arm written in
//! URDF gives exactly the equations of the same arm written as a TOML model file.
//!
//! ```
//! use robot_symbolic::model::{Model, PExpr};
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <joint name="swing" type="continuous">
//!     <parent link="base"/> <child link="arm"/> <axis xyz="0 1 0"/>
//!   </joint>
//!   <link name="arm">
//!     <inertial>
//!       <origin xyz="0 0 -0.5"/> <mass value="1.5"/>
//!       <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
//!     </inertial>
//!   </link>
//! </robot>"#;
//! let loaded = Model::parse_urdf(urdf, "pendulum.urdf", None).unwrap();
//! let m = &loaded.model;
//! assert_eq!(m.joints[0].name, "swing");
//! assert_eq!(m.joints[0].mass, PExpr::Param("arm_mass".into()));
//! assert_eq!(m.parameter("arm_mass").unwrap().value, 1.5);
//! assert_eq!(m.joints[0].com[2], PExpr::Neg(Box::new(PExpr::Num("0.5".into()))));
//! assert_eq!(Model::parse(&m.to_toml(), "pendulum.toml").unwrap().model, *m);
//! ```

mod chain;
mod emit;
mod rigid;
mod tree;
mod value;
mod xacro;

use std::io::Read;
use std::path::Path;

use super::diag::Diags;
use super::{Diagnostic, EndEffector, Loaded, Model, ModelErrors, Severity};

/// The largest model file (URDF or TOML) read, in bytes: far above any real one (the
/// Panda's URDF has 15 kB), far below what would take long to parse.
pub const MAX_MODEL_FILE_BYTES: usize = 16 << 20;

/// The most XML nodes (elements, text, comments) a URDF document may have.
const MAX_XML_NODES: u32 = 1_000_000;

impl Model {
    /// Parses a URDF document into the model of its serial chain; `path` is used only in
    /// diagnostics.
    ///
    /// The chain runs from the root link to `tip`, or, without `tip`, to the one link that
    /// is the child of a non-fixed joint with no non-fixed joint below it (an error lists
    /// the candidates when there are several), carried on to the last link of the fixed
    /// joints below it when they form one unbranched chain (a tool frame: the xArm7's
    /// `link_eef` past `link7`; the UR5's `wrist_3_link` carries two, `ee_link` and
    /// `tool0`, and stays the tip). `tip` may be any link; where the tree branches, it is the
    /// chain's last link (e.g. the Panda's `panda_hand`). The tip's frame is the end
    /// effector ([`Loaded::end_effector`] says which and why). On failure all errors found
    /// are returned (an XML syntax error stops at itself).
    pub fn parse_urdf(source: &str, path: &str, tip: Option<&str>) -> Result<Loaded, ModelErrors> {
        let mut diags = Diags::new(source, path);
        if source.len() > MAX_MODEL_FILE_BYTES {
            diags.error(0..0, too_large(source.len()));
            return finish(diags, None);
        }
        let options = roxmltree::ParsingOptions {
            allow_dtd: false,
            nodes_limit: MAX_XML_NODES,
            ..roxmltree::ParsingOptions::default()
        };
        let doc = match roxmltree::Document::parse_with_options(source, options) {
            Ok(doc) => doc,
            Err(err) => {
                let pos = err.pos();
                let at = offset_of(source, pos.row as usize, pos.col as usize);
                let message = match err {
                    roxmltree::Error::NodesLimitReached => format!(
                        "more than {MAX_XML_NODES} XML nodes; a robot description has far fewer"
                    ),
                    roxmltree::Error::DtdDetected => {
                        "the document has a DTD (`<!DOCTYPE ...>`), which is not read".to_owned()
                    }
                    roxmltree::Error::UnknownNamespace(prefix, _) if prefix == "xacro" => {
                        "an undeclared namespace prefix `xacro`: this is a xacro file, not URDF; expand it first, e.g. `xacro robot.urdf.xacro > robot.urdf`".to_owned()
                    }
                    other => other.to_string().replace(&format!(" at {pos}"), ""),
                };
                diags.error(at..at, format!("XML syntax error: {message}"));
                return finish(diags, None);
            }
        };
        let built = tree::read(doc.root_element(), &mut diags).and_then(|tree| {
            let chain = chain::choose(&tree, tip, &mut diags)?;
            let model = emit::model(&tree, &chain, path, &mut diags);
            let name = |l: usize| tree.links[l].name.clone();
            let end_effector = EndEffector {
                link: name(chain.tip),
                given: chain.given,
                last_moving: name(chain.last_moving),
                fixed_beyond: chain.fixed_beyond.iter().map(|&l| name(l)).collect(),
            };
            Some((model, end_effector))
        });
        finish(diags, built)
    }

    /// Reads a model file of either kind: URDF when the extension is `.urdf` or `.xml`, or
    /// when the text starts (after a byte order mark, whitespace and `#` comment lines)
    /// with `<`; a TOML model file otherwise. `tip` is [`Model::parse_urdf`]'s; given for
    /// a TOML file, it is an error.
    ///
    /// A file that cannot be read, is larger than [`MAX_MODEL_FILE_BYTES`] or is not UTF-8
    /// is an error naming the path.
    pub fn load_with(path: &Path, tip: Option<&str>) -> Result<Loaded, ModelErrors> {
        let shown = path.display().to_string();
        let source = read_text(path, &shown)?;
        Model::parse_with(&source, &shown, tip)
    }

    /// [`Model::load_with`] on text already read: URDF or TOML by `path`'s extension, else
    /// by the text's first character (see there).
    pub fn parse_with(source: &str, path: &str, tip: Option<&str>) -> Result<Loaded, ModelErrors> {
        if is_urdf(Path::new(path), source) {
            return Model::parse_urdf(source, path, tip);
        }
        if let Some(tip) = tip {
            return Err(whole_file(
                path,
                format!(
                    "a tip link (`{}`) is given, but `{path}` is a TOML model file: the tip chooses the chain of a URDF file",
                    value::short(tip)
                ),
            ));
        }
        let text = source.strip_prefix('\u{feff}').unwrap_or(source);
        Model::parse(text, path)
    }
}

fn finish(diags: Diags, built: Option<(Model, EndEffector)>) -> Result<Loaded, ModelErrors> {
    let has_errors = diags.has_errors();
    let (mut errors, warnings) = diags.finish();
    match built {
        Some((model, end_effector)) if !has_errors => Ok(Loaded {
            model,
            warnings,
            end_effector: Some(end_effector),
        }),
        _ => {
            if errors.is_empty() {
                // Cannot happen (no model means an error was reported); never an empty list.
                errors.push(Diagnostic {
                    path: String::new(),
                    line: 0,
                    column: 0,
                    message: "the URDF could not be read".to_owned(),
                    severity: Severity::Error,
                    span: 0..0,
                });
            }
            Err(ModelErrors(errors))
        }
    }
}

fn too_large(bytes: usize) -> String {
    format!(
        "the file has {bytes} bytes; model files are limited to {} MiB",
        MAX_MODEL_FILE_BYTES >> 20
    )
}

fn whole_file(path: &str, message: String) -> ModelErrors {
    ModelErrors(vec![Diagnostic {
        path: path.to_owned(),
        line: 0,
        column: 0,
        message,
        severity: Severity::Error,
        span: 0..0,
    }])
}

/// The file's text: at most [`MAX_MODEL_FILE_BYTES`], UTF-8.
fn read_text(path: &Path, shown: &str) -> Result<String, ModelErrors> {
    let cannot =
        |err: std::io::Error| whole_file(shown, format!("cannot read model file `{shown}`: {err}"));
    let file = std::fs::File::open(path).map_err(cannot)?;
    if let Ok(meta) = file.metadata()
        && meta.is_file()
        && meta.len() > MAX_MODEL_FILE_BYTES as u64
    {
        return Err(whole_file(shown, too_large(meta.len() as usize)));
    }
    let mut bytes = Vec::new();
    file.take(MAX_MODEL_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() > MAX_MODEL_FILE_BYTES {
        return Err(whole_file(shown, too_large(bytes.len())));
    }
    String::from_utf8(bytes).map_err(|err| {
        let bytes = err.as_bytes();
        let valid = err.utf8_error().valid_up_to();
        let prefix = std::str::from_utf8(&bytes[..valid]).unwrap_or("");
        let what = if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
            "the file is UTF-16 text; model files are UTF-8 (save it as UTF-8)".to_owned()
        } else {
            format!(
                "the file is not UTF-8 text (byte 0x{:02x} at offset {valid}); model files are UTF-8",
                bytes.get(valid).copied().unwrap_or(0)
            )
        };
        let mut diags = Diags::new(prefix, shown);
        diags.error(valid..valid, what);
        ModelErrors(diags.finish().0)
    })
}

/// Whether a file is URDF: by its extension, else by its first character.
fn is_urdf(path: &Path, source: &str) -> bool {
    if let Some(ext) = path.extension().and_then(|e| e.to_str())
        && (ext.eq_ignore_ascii_case("urdf") || ext.eq_ignore_ascii_case("xml"))
    {
        return true;
    }
    let mut rest = source.strip_prefix('\u{feff}').unwrap_or(source);
    loop {
        rest = rest.trim_start();
        match rest.strip_prefix('#') {
            Some(comment) => rest = comment.split_once('\n').map_or("", |(_, after)| after),
            None => return rest.starts_with('<'),
        }
    }
}

/// The byte offset of a 1-based line and column (in characters), clamped to the text.
fn offset_of(source: &str, row: usize, col: usize) -> usize {
    let mut start = 0;
    for _ in 1..row {
        match source[start..].find('\n') {
            Some(i) => start += i + 1,
            None => return source.len(),
        }
    }
    let line = &source[start..];
    let within = line
        .char_indices()
        .take_while(|(_, c)| *c != '\n')
        .nth(col.saturating_sub(1))
        .map_or_else(|| line.find('\n').unwrap_or(line.len()), |(i, _)| i);
    start + within
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_of_positions() {
        let s = "ab\ncdé\nx";
        assert_eq!(offset_of(s, 1, 1), 0);
        assert_eq!(offset_of(s, 2, 1), 3);
        assert_eq!(offset_of(s, 2, 3), 5);
        assert_eq!(offset_of(s, 2, 4), 7);
        assert_eq!(offset_of(s, 2, 9), 7);
        assert_eq!(offset_of(s, 3, 1), 8);
        assert_eq!(offset_of(s, 9, 1), s.len());
    }

    #[test]
    fn kinds_by_extension_and_content() {
        assert!(is_urdf(Path::new("a.URDF"), "name = 1"));
        assert!(is_urdf(Path::new("a.xml"), ""));
        assert!(is_urdf(Path::new("a"), "\u{feff}  \n<robot/>"));
        assert!(is_urdf(Path::new("a.toml"), "# note\n  # more\n<robot/>"));
        assert!(!is_urdf(Path::new("a.toml"), "# <robot>\nname = 1"));
        assert!(!is_urdf(Path::new("a"), ""));
    }
}
