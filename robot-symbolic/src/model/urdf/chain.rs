//! Choosing the serial chain in the URDF tree and lumping everything else onto it.
//!
//! The chain runs from the root link to the tip: the link asked for, or else the one leaf
//! reached through non-fixed joints, carried on to the end of the fixed joints below it when
//! they form one unbranched chain (a tool frame). Fixed joints on the chain are composed into the next
//! movable joint's origin (or, past the last movable joint, into the tool frame); every
//! joint off the chain is held at zero, and the bodies behind it are lumped, like those
//! behind fixed joints, onto the chain link they hang from (onto the fixed base: dropped).

use std::collections::HashMap;
use std::ops::Range;

use super::super::check::{InertiaFault, inertia_fault};
use super::super::diag::Diags;
use super::rigid::{self, Body, Iso};
use super::tree::{Inertial, Kind, Tree};
use super::value::name_list;
use super::value::{Num, Pose};

/// A link's mass, centre of mass and inertia about it, in the link frame.
#[derive(Clone, Debug)]
pub(crate) struct LinkBody {
    pub mass: Num,
    pub com: [Num; 3],
    /// Symmetric, rows first.
    pub inertia: [[Num; 3]; 3],
}

/// One movable joint of the chain.
#[derive(Clone, Debug)]
pub(crate) struct ChainJoint {
    /// Index into [`Tree::joints`].
    pub joint: usize,
    /// The joint frame in the previous chain link's frame (the root's for the first): the
    /// fixed joints before it composed with its own origin.
    pub origin: Pose,
    /// The child link with everything lumped onto it.
    pub body: LinkBody,
    /// The links whose bodies were lumped onto it (massless ones left out).
    pub lumped: Vec<usize>,
}

/// The chain chosen.
#[derive(Clone, Debug)]
pub(crate) struct Chain {
    pub joints: Vec<ChainJoint>,
    /// The tip link's frame in the last chain link's frame, when the tip lies past the last
    /// movable joint.
    pub tool: Option<Pose>,
    /// The tip link: its frame is the end effector.
    pub tip: usize,
    /// Whether the tip was asked for (`tip`), not chosen.
    pub given: bool,
    /// The child of the chain's last movable joint (the tip, or the tip lies past it).
    pub last_moving: usize,
    /// Links fixed below the tip (through fixed joints only), which `tip` could name
    /// instead; filled only for a tip chosen by default.
    pub fixed_beyond: Vec<usize>,
}

/// Chooses the chain and lumps the bodies; `None` when there were errors (reported).
pub(crate) fn choose(tree: &Tree, tip: Option<&str>, diags: &mut Diags) -> Option<Chain> {
    let n = tree.links.len();
    let movable = |j: usize| tree.joints[j].kind != Kind::Fixed;
    // Whether a non-fixed joint lies below each link.
    let mut below = vec![false; n];
    for &l in tree.order.iter().rev() {
        below[l] = tree.children[l]
            .iter()
            .any(|&j| movable(j) || below[tree.joints[j].child]);
    }
    let candidates: Vec<usize> = (0..n)
        .filter(|&l| tree.parent[l].is_some_and(movable) && !below[l])
        .collect();
    let root_name = &tree.links[tree.root].name;
    let given = tip.is_some();
    let tip = match tip {
        Some(name) => match tree.links.iter().position(|l| l.name == name) {
            Some(l) => l,
            None => {
                diags.error(
                    tree.span.clone(),
                    format!(
                        "unknown tip link `{}`; the robot's links: {}",
                        super::value::short(name),
                        name_list(tree.links.iter().map(|l| l.name.as_str()))
                    ),
                );
                return None;
            }
        },
        None => match candidates.as_slice() {
            [one] => tool_frame(tree, *one),
            [] => {
                diags.error(
                    tree.span.clone(),
                    "the robot has no movable joint (revolute, continuous or prismatic): there is nothing to simulate",
                );
                return None;
            }
            many => {
                let hint = branch_link(tree, many)
                    .map(|l| {
                        format!(
                            ", or a link on the way to them, e.g. `{}` where the chain branches (what hangs beyond it is lumped onto it)",
                            tree.links[l].name
                        )
                    })
                    .unwrap_or_default();
                diags.error(
                    tree.span.clone(),
                    format!(
                        "the tree branches: the chain from the root `{root_name}` can end at {}; choose the tip link (`--tip NAME`){hint}",
                        name_list(many.iter().map(|&l| tree.links[l].name.as_str()))
                    ),
                );
                return None;
            }
        },
    };
    // The joints from the root to the tip.
    let mut path = Vec::new();
    let mut link = tip;
    while let Some(j) = tree.parent[link] {
        path.push(j);
        link = tree.joints[j].parent;
    }
    path.reverse();
    if !path.iter().any(|&j| movable(j)) {
        diags.error(
            tree.span.clone(),
            format!(
                "the chain from the root `{root_name}` to the tip `{}` has no movable joint",
                tree.links[tip].name
            ),
        );
        return None;
    }
    for &j in &path {
        let joint = &tree.joints[j];
        let problem = match joint.kind {
            Kind::Floating => Some("is floating (6 degrees of freedom)".to_owned()),
            Kind::Planar => Some("is planar (3 degrees of freedom)".to_owned()),
            _ if joint.mimic.is_some() => Some(format!(
                "has a `<mimic>` (it follows joint `{}`, it is not a degree of freedom of its own)",
                joint.mimic.as_deref().unwrap_or("")
            )),
            _ => None,
        };
        if let Some(what) = problem {
            diags.error(
                joint.span.clone(),
                format!(
                    "joint `{}` on the chain `{root_name}` -> `{}` {what}; robot-sim models serial arms of revolute, continuous and prismatic joints (off the chain, such a joint is held at zero)",
                    joint.name, tree.links[tip].name
                ),
            );
        }
    }
    if diags.has_errors() {
        return None;
    }
    let mut on_chain = vec![None; tree.joints.len()];
    for (k, &j) in path.iter().filter(|&&j| movable(j)).enumerate() {
        on_chain[j] = Some(k);
    }
    let by_name: HashMap<&str, usize> = tree
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| (joint.name.as_str(), j))
        .collect();
    // Every link's chain link (None: the fixed base) and its frame in that link's frame.
    let mut anchor: Vec<Option<usize>> = vec![None; n];
    let mut pose = vec![Iso::IDENTITY; n];
    for &l in &tree.order {
        let Some(j) = tree.parent[l] else { continue };
        let joint = &tree.joints[j];
        if let Some(k) = on_chain[j] {
            anchor[l] = Some(k);
        } else {
            anchor[l] = anchor[joint.parent];
            pose[l] = pose[joint.parent].then(&joint.origin.iso());
            if let Some(followed) = &joint.mimic
                && by_name
                    .get(followed.as_str())
                    .is_some_and(|&o| on_chain[o].is_some())
            {
                diags.warning(
                    joint.span.clone(),
                    format!(
                        "joint `{}` follows the chain joint `{followed}` (`<mimic>`), but off the chain it is held at zero",
                        joint.name
                    ),
                );
            }
        }
    }
    // Origins along the chain, fixed joints composed into the next movable one.
    let mut joints = Vec::new();
    let mut acc = Pose::identity();
    let mut fixed_after = false;
    for &j in &path {
        let origin = acc.then(&tree.joints[j].origin);
        if on_chain[j].is_some() {
            joints.push((j, origin));
            acc = Pose::identity();
            fixed_after = false;
        } else {
            acc = origin;
            fixed_after = true;
        }
    }
    let tool = fixed_after.then_some(acc);
    // Bodies: each chain link with what hangs from it.
    let mut hanging: Vec<Vec<usize>> = vec![Vec::new(); joints.len()];
    for &l in &tree.order {
        if let Some(k) = anchor[l] {
            let link = &tree.links[l];
            match &link.inertial {
                None => diags.warning(
                    link.span.start..link.span.start + 1,
                    format!(
                        "link `{}` has no `<inertial>`: it is taken as massless",
                        link.name
                    ),
                ),
                Some(inertial) => check_inertia(inertial, &link.name, diags),
            }
            if tree.parent[l].is_some_and(|j| on_chain[j].is_none()) {
                hanging[k].push(l);
            }
        }
    }
    let joints = joints
        .into_iter()
        .zip(hanging)
        .map(|((j, origin), hang)| {
            let own = tree.joints[j].child;
            let lumped: Vec<usize> = hang
                .into_iter()
                .filter(|&l| {
                    tree.links[l]
                        .inertial
                        .as_ref()
                        .is_some_and(|i| !body_of(i).is_empty())
                })
                .collect();
            let body = lump(tree, own, &lumped, &pose);
            ChainJoint {
                joint: j,
                origin,
                body,
                lumped,
            }
        })
        .collect();
    let last_moving = path
        .iter()
        .rev()
        .find(|&&j| movable(j))
        .map_or(tip, |&j| tree.joints[j].child);
    let fixed_beyond = if given {
        Vec::new()
    } else {
        fixed_below(tree, tip)
    };
    Some(Chain {
        joints,
        tool,
        tip,
        given,
        last_moving,
        fixed_beyond,
    })
}

/// The default end effector past `leaf` (the child of the last movable joint): when what
/// hangs below it is one unbranched chain of fixed joints (xArm7's `link7` -> `link_eef`),
/// its last link, the frame the robot's author gave the tool; else `leaf` itself (the UR5's
/// `wrist_3_link` carries both `ee_link` and `tool0`: which one is the tool is the user's
/// choice, `--tip`).
fn tool_frame(tree: &Tree, leaf: usize) -> usize {
    let mut link = leaf;
    while let [j] = tree.children[link].as_slice() {
        link = tree.joints[*j].child;
    }
    if tree.children[link].is_empty() {
        link
    } else {
        leaf
    }
}

/// The links below `link` through fixed joints only, breadth first.
fn fixed_below(tree: &Tree, link: usize) -> Vec<usize> {
    let mut out = vec![link];
    let mut i = 0;
    while i < out.len() {
        for &j in &tree.children[out[i]] {
            if tree.joints[j].kind == Kind::Fixed {
                out.push(tree.joints[j].child);
            }
        }
        i += 1;
    }
    out.remove(0);
    out
}

/// The link where all candidate tips branch apart (their deepest common ancestor), if a
/// movable joint lies above it.
fn branch_link(tree: &Tree, candidates: &[usize]) -> Option<usize> {
    let n = tree.links.len();
    let mut count = vec![0usize; n];
    for &c in candidates {
        count[c] = 1;
    }
    for &l in tree.order.iter().rev() {
        if let Some(j) = tree.parent[l] {
            let p = tree.joints[j].parent;
            count[p] += count[l];
        }
    }
    // The last link in breadth-first order that holds every candidate is the deepest.
    let lca = *tree
        .order
        .iter()
        .rev()
        .find(|&&l| count[l] == candidates.len())?;
    let mut link = lca;
    while let Some(j) = tree.parent[link] {
        if tree.joints[j].kind != Kind::Fixed {
            return Some(lca);
        }
        link = tree.joints[j].parent;
    }
    None
}

/// A link's body in its own frame (inertia rotated out of the inertial frame).
fn body_of(i: &Inertial) -> Body {
    let t = &i.inertia;
    let v = |k: usize| t[k].value;
    let tensor = [[v(0), v(1), v(2)], [v(1), v(3), v(4)], [v(2), v(4), v(5)]];
    Body {
        mass: i.mass.value,
        com: [0, 1, 2].map(|k| i.origin.xyz[k].value),
        inertia: rigid::rotate_tensor(&i.origin.rot(), &tensor),
    }
}

/// The chain link `own` with the bodies of `lumped` (their frames in `pose`) lumped on.
fn lump(tree: &Tree, own: usize, lumped: &[usize], pose: &[Iso]) -> LinkBody {
    let inertial = tree.links[own].inertial.as_ref();
    if lumped.is_empty() {
        let Some(i) = inertial else {
            return LinkBody {
                mass: Num::zero(),
                com: [Num::zero(), Num::zero(), Num::zero()],
                inertia: std::array::from_fn(|_| [Num::zero(), Num::zero(), Num::zero()]),
            };
        };
        let inertia = if i.origin.rpy.iter().all(|a| a.is_zero()) {
            let t = &i.inertia;
            let at = |k: usize| t[k].clone();
            [
                [at(0), at(1), at(2)],
                [at(1), at(3), at(4)],
                [at(2), at(4), at(5)],
            ]
        } else {
            body_of(i).inertia.map(|row| row.map(Num::computed))
        };
        return LinkBody {
            mass: i.mass.clone(),
            com: i.origin.xyz.clone(),
            inertia: symmetric(inertia),
        };
    }
    let mut bodies: Vec<Body> = inertial.map(body_of).into_iter().collect();
    for &l in lumped {
        if let Some(i) = &tree.links[l].inertial {
            bodies.push(body_of(i).moved(&pose[l]));
        }
    }
    let b = rigid::combine(&bodies);
    LinkBody {
        mass: Num::computed(b.mass),
        com: b.com.map(Num::computed),
        inertia: symmetric(b.inertia.map(|row| row.map(Num::computed))),
    }
}

/// The upper triangle mirrored (computed tensors can differ in the last bit).
fn symmetric(mut t: [[Num; 3]; 3]) -> [[Num; 3]; 3] {
    for (r, c) in [(1, 0), (2, 0), (2, 1)] {
        t[r][c] = t[c][r].clone();
    }
    t
}

/// A body that enters the dynamics: a negative principal moment of inertia is an error, one
/// that no rigid body has (the triangle inequality broken) a warning; round-off is neither
/// (see [`inertia_fault`]).
fn check_inertia(i: &Inertial, link: &str, diags: &mut Diags) {
    let t = &i.inertia;
    let v = |k: usize| t[k].value;
    let tensor = [[v(0), v(1), v(2)], [v(1), v(3), v(4)], [v(2), v(4), v(5)]];
    if tensor.iter().flatten().all(|x| *x == 0.0) {
        return;
    }
    let Some((fault, shown)) = inertia_fault(tensor) else {
        return;
    };
    let span: Range<usize> = i.span.start..i.span.start + 1;
    match fault {
        InertiaFault::NegativeMoment => diags.error(
            span,
            format!(
                "link `{link}`: the inertia has a negative principal moment (principal moments {shown})"
            ),
        ),
        InertiaFault::Triangle => diags.warning(
            span,
            format!(
                "link `{link}`: the principal moments of inertia ({shown}) violate the triangle inequality I1 + I2 >= I3; no rigid body has this inertia"
            ),
        ),
    }
}
