//! xacro, ROS's XML macro language, recognised before anything else: a xacro file is a
//! template of a URDF, and what it lacks as URDF (`<link>`s: they are in macros; numbers:
//! they are `${...}`) would only mislead.

use std::ops::Range;

use roxmltree::Node;

use super::super::diag::Diags;
use super::value::short;

/// The elements of xacro's own language (a call of a macro is any other `<xacro:NAME>`).
const XACRO_DIRECTIVES: [&str; 10] = [
    "macro",
    "include",
    "property",
    "arg",
    "if",
    "unless",
    "call",
    "insert_block",
    "element",
    "attribute",
];

/// The first sign that the document is xacro, not URDF: an element of xacro's language
/// (`<xacro:macro>`, `<xacro:include>`, ...), or `${...}` / `$(...)` in an attribute of a
/// `<link>` or `<joint>` (or of an element inside one). A generated URDF keeps the
/// `xmlns:xacro` declaration and xacro in comments; neither counts.
fn xacro_sign(robot: Node<'_, '_>) -> Option<(Range<usize>, String)> {
    for node in robot.descendants().filter(Node::is_element) {
        let tag = node.tag_name();
        if tag.namespace().is_some_and(|ns| ns.contains("xacro"))
            && XACRO_DIRECTIVES.contains(&tag.name())
        {
            let start = node.range().start;
            return Some((start..start + 1, format!("`<xacro:{}>`", tag.name())));
        }
    }
    let in_urdf = robot
        .children()
        .filter(|n| n.is_element() && ["link", "joint"].contains(&n.tag_name().name()));
    for node in in_urdf.flat_map(|n| n.descendants().filter(Node::is_element)) {
        for a in node.attributes() {
            if a.value().contains("${") || a.value().contains("$(") {
                return Some((
                    a.range_value(),
                    format!("`{}=\"{}\"`", a.name(), short(a.value())),
                ));
            }
        }
    }
    None
}

/// Reports a xacro file (one error, at its first sign) and says whether it was one.
pub(crate) fn refuse(robot: Node<'_, '_>, diags: &mut Diags) -> bool {
    let Some((at, what)) = xacro_sign(robot) else {
        return false;
    };
    diags.error(
        at,
        format!(
            "this is a xacro file, not URDF ({what}): expand it first, e.g. `xacro robot.urdf.xacro > robot.urdf` (ROS's xacro, or `pip install xacro`), and give robot-sim the URDF"
        ),
    );
    true
}
