//! The URDF document as links and joints: every `<link>` and `<joint>` that is a direct child
//! of `<robot>` (elements elsewhere, e.g. inside `<transmission>` or `<ros2_control>`, do
//! not count), their numbers read with their texts, the links connected into a tree.
//!
//! Every problem is reported at its own position and reading goes on, so that one pass
//! finds them all; the tree is only connected when the elements read cleanly.

use std::collections::HashMap;
use std::ops::Range;

use roxmltree::Node;

use super::super::diag::Diags;
use super::value::{Angle, Num, Pose, name_list, short, tokens};

/// The joint types of URDF.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

/// A link's `<inertial>`.
#[derive(Clone, Debug)]
pub(crate) struct Inertial {
    /// The inertial frame in the link frame.
    pub origin: Pose,
    pub mass: Num,
    /// `ixx ixy ixz iyy iyz izz`, about the centre of mass in the inertial frame.
    pub inertia: [Num; 6],
    /// The `<inertial>` element.
    pub span: Range<usize>,
}

/// A `<link>`.
#[derive(Clone, Debug)]
pub(crate) struct Link {
    pub name: String,
    /// The element.
    pub span: Range<usize>,
    pub inertial: Option<Inertial>,
}

/// A `<limit>`: each attribute optional.
#[derive(Clone, Debug, Default)]
pub(crate) struct LimitEl {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub velocity: Option<f64>,
    pub effort: Option<f64>,
    pub span: Range<usize>,
}

/// A `<joint>`.
#[derive(Clone, Debug)]
pub(crate) struct Joint {
    pub name: String,
    /// The element.
    pub span: Range<usize>,
    pub kind: Kind,
    /// Indices into [`Tree::links`].
    pub parent: usize,
    pub child: usize,
    pub origin: Pose,
    /// `<axis xyz>` and its span; `None`: the URDF default (1, 0, 0).
    pub axis: Option<([Num; 3], Range<usize>)>,
    pub limit: Option<LimitEl>,
    /// `<dynamics damping friction>`.
    pub damping: Option<Num>,
    pub friction: Option<Num>,
    /// The joint a `<mimic>` follows (its `joint` attribute).
    pub mimic: Option<String>,
}

/// The robot: links, joints, and the tree they form.
#[derive(Clone, Debug)]
pub(crate) struct Tree {
    /// `<robot name>`.
    pub name: String,
    /// The `<robot>` element's start tag.
    pub span: Range<usize>,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// Per link: the joint it is the child of (`None` for the root).
    pub parent: Vec<Option<usize>>,
    /// Per link: the joints it is the parent of, in file order.
    pub children: Vec<Vec<usize>>,
    /// The root link.
    pub root: usize,
    /// Every link once, parents before children.
    pub order: Vec<usize>,
}

/// Reads the `<robot>` element; `None` when there were errors (all reported).
pub(crate) fn read(robot: Node<'_, '_>, diags: &mut Diags) -> Option<Tree> {
    let span = robot.range();
    let head = span.start..span.start + 1;
    if robot.tag_name().name() != "robot" {
        diags.error(
            head,
            format!(
                "the root element is `<{}>`; a URDF file has `<robot>`",
                short(robot.tag_name().name())
            ),
        );
        return None;
    }
    // A xacro file is a template of a URDF: its errors as URDF (no `<link>`: they are in
    // macros) would only mislead, so this comes first and alone.
    if super::xacro::refuse(robot, diags) {
        return None;
    }
    let mut r = Reader {
        diags,
        source: robot.document().input_text(),
    };
    let name = r.required(robot, "name", "`<robot>`").unwrap_or_default();
    let mut links: Vec<Link> = Vec::new();
    let mut raw_joints = Vec::new();
    let mut link_index: HashMap<String, usize> = HashMap::new();
    let mut joint_names: HashMap<String, Range<usize>> = HashMap::new();
    for node in robot.children().filter(Node::is_element) {
        if node.tag_name().namespace().is_some() {
            continue;
        }
        match node.tag_name().name() {
            "link" => {
                let link = r.link(node);
                if let Some(first) = link_index.get(&link.name) {
                    let (line, _) = r.diags.index().line_col(links[*first].span.start);
                    r.diags.error(
                        r.attr_span(node, "name"),
                        format!(
                            "duplicate link name `{}`; line {line} has it already",
                            link.name
                        ),
                    );
                } else {
                    link_index.insert(link.name.clone(), links.len());
                }
                links.push(link);
            }
            "joint" => {
                let name = r.required(node, "name", "`<joint>`").unwrap_or_default();
                if let Some(first) = joint_names.get(&name) {
                    let (line, _) = r.diags.index().line_col(first.start);
                    r.diags.error(
                        r.attr_span(node, "name"),
                        format!("duplicate joint name `{name}`; line {line} has it already"),
                    );
                } else {
                    joint_names.insert(name.clone(), node.range());
                }
                raw_joints.push((name, node));
            }
            _ => {}
        }
    }
    if links.is_empty() {
        r.diags.error(head.clone(), "the robot has no `<link>`");
    }
    let mut joints = Vec::new();
    for (name, node) in raw_joints {
        if let Some(j) = r.joint(name, node, &link_index) {
            joints.push(j);
        }
    }
    if r.diags.has_errors() {
        return None;
    }
    connect(name, head, links, joints, r.diags)
}

/// Links the joints into a tree: one parent per link, one root, no cycle.
fn connect(
    name: String,
    span: Range<usize>,
    links: Vec<Link>,
    joints: Vec<Joint>,
    diags: &mut Diags,
) -> Option<Tree> {
    let n = links.len();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    let mut children = vec![Vec::new(); n];
    for (j, joint) in joints.iter().enumerate() {
        match parent[joint.child] {
            Some(first) => diags.error(
                joint.span.clone(),
                format!(
                    "link `{}` is the child of joint `{}` and of joint `{}`; a link has one parent",
                    links[joint.child].name, joints[first].name, joint.name
                ),
            ),
            None => parent[joint.child] = Some(j),
        }
        children[joint.parent].push(j);
    }
    if diags.has_errors() {
        return None;
    }
    let roots: Vec<usize> = (0..n).filter(|&l| parent[l].is_none()).collect();
    let root = match roots.as_slice() {
        [root] => *root,
        [] => {
            diags.error(
                span,
                "no root link: every link is the child of a joint, so the joints form a cycle",
            );
            return None;
        }
        many => {
            diags.error(
                span,
                format!(
                    "{} root links (links that are no joint's child): {}; a URDF has exactly one, the others must hang from it by joints",
                    many.len(),
                    name_list(many.iter().map(|&l| links[l].name.as_str()))
                ),
            );
            return None;
        }
    };
    // Breadth first from the root; with one parent per link, what it misses lies on cycles.
    let mut order = vec![root];
    let mut i = 0;
    while i < order.len() {
        for &j in &children[order[i]] {
            order.push(joints[j].child);
        }
        i += 1;
    }
    if order.len() < n {
        let mut reached = vec![false; n];
        for &l in &order {
            reached[l] = true;
        }
        let start = (0..n).find(|&l| !reached[l])?;
        // Walk up from the missed link until a link repeats: that is the cycle.
        let mut seen = vec![false; n];
        let mut link = start;
        while !seen[link] {
            seen[link] = true;
            let Some(j) = parent[link] else { break };
            link = joints[j].parent;
        }
        let mut cycle = Vec::new();
        let first = link;
        while let Some(j) = parent[link] {
            cycle.push(j);
            link = joints[j].parent;
            if link == first || cycle.len() > n {
                break;
            }
        }
        cycle.reverse();
        let at = cycle.first().map_or(span, |&j| joints[j].span.clone());
        diags.error(
            at,
            format!(
                "the joints {} form a cycle; links `{}` and on do not hang from the root `{}`",
                name_list(cycle.iter().map(|&j| joints[j].name.as_str())),
                links[start].name,
                links[root].name
            ),
        );
        return None;
    }
    Some(Tree {
        name,
        span,
        links,
        joints,
        parent,
        children,
        root,
        order,
    })
}

struct Reader<'d, 's> {
    diags: &'d mut Diags<'s>,
    source: &'d str,
}

impl Reader<'_, '_> {
    /// The span of an attribute's value, else of the element's start.
    fn attr_span(&self, node: Node<'_, '_>, attr: &str) -> Range<usize> {
        node.attribute_node(attr)
            .map(|a| a.range_value())
            .unwrap_or_else(|| node.range().start..node.range().start + 1)
    }

    fn required(&mut self, node: Node<'_, '_>, attr: &str, what: &str) -> Option<String> {
        match node.attribute(attr) {
            Some(v) => Some(v.to_owned()),
            None => {
                self.diags.error(
                    node.range().start..node.range().start + 1,
                    format!("{what} has no `{attr}` attribute"),
                );
                None
            }
        }
    }

    /// The first child element of that name.
    fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
        node.children()
            .find(|c| c.is_element() && c.tag_name().name() == tag)
    }

    /// A list of `n` numbers in attribute `attr` (`None` when the attribute is missing or
    /// wrong; wrong is reported).
    fn numbers(&mut self, node: Node<'_, '_>, attr: &str, n: usize, of: &str) -> Option<Vec<Num>> {
        let a = node.attribute_node(attr)?;
        let value = a.value();
        let span = a.range_value();
        let verbatim = self.source.get(span.clone()) == Some(value);
        let mut out = Vec::new();
        let mut ok = true;
        let mut count = 0;
        for (offset, token) in tokens(value) {
            count += 1;
            if count > n {
                continue;
            }
            match Num::parse(token) {
                Ok(num) => out.push(num),
                Err(msg) => {
                    let at = if verbatim {
                        span.start + offset..span.start + offset + token.len()
                    } else {
                        span.clone()
                    };
                    // (`${...}` never gets here: see `xacro`.)
                    self.diags.error(at, format!("`{attr}` of {of}: {msg}"));
                    ok = false;
                }
            }
        }
        if count != n {
            let shape = if n == 1 {
                "one number"
            } else {
                "three numbers"
            };
            self.diags.error(
                span,
                format!("`{attr}` of {of} must be {shape}, found {count}"),
            );
            return None;
        }
        ok.then_some(out)
    }

    fn number(&mut self, node: Node<'_, '_>, attr: &str, of: &str) -> Option<Num> {
        self.numbers(node, attr, 1, of).and_then(|mut v| v.pop())
    }

    fn vec3(&mut self, node: Node<'_, '_>, attr: &str, of: &str) -> Option<[Num; 3]> {
        let v = self.numbers(node, attr, 3, of)?;
        let mut it = v.into_iter();
        Some([it.next()?, it.next()?, it.next()?])
    }

    /// `<origin xyz rpy>` (both default to zeros); an rpy angle that is a multiple of pi/2
    /// to double precision is taken as exactly it.
    fn origin(&mut self, parent: Node<'_, '_>, of: &str) -> Pose {
        let mut pose = Pose::identity();
        let Some(node) = Self::child(parent, "origin") else {
            return pose;
        };
        if let Some(xyz) = self.vec3(node, "xyz", of) {
            pose.xyz = xyz;
        }
        if let Some(rpy) = self.vec3(node, "rpy", of) {
            // Exact multiples of pi/2 (to double precision) snap; the rest stays as written.
            pose.rpy = rpy.map(Angle::new);
        }
        pose
    }

    fn link(&mut self, node: Node<'_, '_>) -> Link {
        let name = self.required(node, "name", "`<link>`").unwrap_or_default();
        let of = format!("link `{name}`");
        let inertial = Self::child(node, "inertial").and_then(|i| self.inertial(i, &of));
        Link {
            name,
            span: node.range(),
            inertial,
        }
    }

    fn inertial(&mut self, node: Node<'_, '_>, of: &str) -> Option<Inertial> {
        let origin = self.origin(node, &format!("the inertial origin of {of}"));
        let at = node.range().start..node.range().start + 1;
        let mass = match Self::child(node, "mass") {
            None => {
                self.diags
                    .error(at.clone(), format!("{of}: `<inertial>` has no `<mass>`"));
                None
            }
            Some(m) => match self.number(m, "value", &format!("the mass of {of}")) {
                Some(mass) if mass.value < 0.0 => {
                    self.diags.error(
                        self.attr_span(m, "value"),
                        format!("{of}: negative mass {}", mass.value),
                    );
                    None
                }
                Some(mass) => Some(mass),
                None => {
                    if m.attribute("value").is_none() {
                        self.diags.error(
                            m.range().start..m.range().start + 1,
                            format!("{of}: `<mass>` has no `value` attribute"),
                        );
                    }
                    None
                }
            },
        };
        let inertia = match Self::child(node, "inertia") {
            None => {
                self.diags
                    .error(at.clone(), format!("{of}: `<inertial>` has no `<inertia>`"));
                None
            }
            Some(el) => {
                let mut out = Vec::new();
                for attr in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
                    match self.number(el, attr, &format!("the inertia of {of}")) {
                        Some(v) => out.push(v),
                        None if el.attribute(attr).is_none() => self.diags.error(
                            el.range().start..el.range().start + 1,
                            format!("{of}: `<inertia>` has no `{attr}` attribute"),
                        ),
                        None => {}
                    }
                }
                <[Num; 6]>::try_from(out).ok()
            }
        };
        Some(Inertial {
            origin,
            mass: mass?,
            inertia: inertia?,
            span: node.range(),
        })
    }

    fn joint(
        &mut self,
        name: String,
        node: Node<'_, '_>,
        link_index: &HashMap<String, usize>,
    ) -> Option<Joint> {
        let of = format!("joint `{name}`");
        let kind = match node.attribute("type") {
            None => {
                self.diags.error(
                    node.range().start..node.range().start + 1,
                    format!("{of} has no `type` attribute"),
                );
                None
            }
            Some(t) => match t {
                "revolute" => Some(Kind::Revolute),
                "continuous" => Some(Kind::Continuous),
                "prismatic" => Some(Kind::Prismatic),
                "fixed" => Some(Kind::Fixed),
                "floating" => Some(Kind::Floating),
                "planar" => Some(Kind::Planar),
                other => {
                    self.diags.error(
                        self.attr_span(node, "type"),
                        format!(
                            "{of}: unknown joint type `{}`; URDF has revolute, continuous, prismatic, fixed, floating and planar",
                            short(other)
                        ),
                    );
                    None
                }
            },
        };
        let end = |r: &mut Self, tag: &str| -> Option<usize> {
            let Some(el) = Self::child(node, tag) else {
                r.diags.error(
                    node.range().start..node.range().start + 1,
                    format!("{of} has no `<{tag}>`"),
                );
                return None;
            };
            let link = r.required(el, "link", &format!("`<{tag}>` of {of}"))?;
            match link_index.get(&link) {
                Some(&l) => Some(l),
                None => {
                    r.diags.error(
                        r.attr_span(el, "link"),
                        format!(
                            "{of}: its {tag} link `{}` is not a `<link>` of the robot",
                            short(&link)
                        ),
                    );
                    None
                }
            }
        };
        let parent = end(self, "parent");
        let child = end(self, "child");
        let origin = self.origin(node, &of);
        let axis = Self::child(node, "axis").and_then(|a| {
            let v = self.vec3(a, "xyz", &format!("the axis of {of}"))?;
            Some((v, self.attr_span(a, "xyz")))
        });
        let limit = Self::child(node, "limit").map(|el| {
            let what = format!("the limit of {of}");
            let mut get = |attr: &str| self.number(el, attr, &what).map(|n| n.value);
            LimitEl {
                lower: get("lower"),
                upper: get("upper"),
                velocity: get("velocity"),
                effort: get("effort"),
                span: el.range().start..el.range().start + 1,
            }
        });
        let (mut damping, mut friction) = (None, None);
        if let Some(el) = Self::child(node, "dynamics") {
            let what = format!("the dynamics of {of}");
            for (attr, slot) in [("damping", &mut damping), ("friction", &mut friction)] {
                let Some(v) = self.number(el, attr, &what) else {
                    continue;
                };
                if v.value < 0.0 {
                    self.diags.error(
                        self.attr_span(el, attr),
                        format!(
                            "{of}: negative {attr} {} (friction dissipates: it must be >= 0)",
                            v.value
                        ),
                    );
                }
                *slot = Some(v);
            }
        }
        let mimic =
            Self::child(node, "mimic").map(|m| m.attribute("joint").unwrap_or("").to_owned());
        Some(Joint {
            name,
            span: node.range(),
            kind: kind?,
            parent: parent?,
            child: child?,
            origin,
            axis,
            limit,
            damping,
            friction,
            mimic,
        })
    }
}
