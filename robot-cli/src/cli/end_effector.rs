//! Which frame is the end effector, in words: the frame of eval's `ee_position`,
//! `ee_rotation` and `jacobian`, and of the end-effector path `simulate` and `track` draw.

use robot_symbolic::model::{EndEffector, Model};

/// The end-effector frame's name: the URDF link, else `tool` (a model file's `tool` frame),
/// else `frame N` (the last link's frame, N the joint count).
pub fn frame_name(model: &Model, ee: Option<&EndEffector>) -> String {
    match ee {
        Some(e) => e.link.clone(),
        None if model.tool.is_some() => "tool".to_owned(),
        None => format!("frame {}", model.joints.len()),
    }
}

/// One line on a URDF's end effector: which link, why, and how to choose another.
pub fn describe(e: &EndEffector) -> String {
    let link = &e.link;
    if e.given {
        return format!("end effector: link `{link}` (--tip)");
    }
    if *link != e.last_moving {
        return format!(
            "end effector: link `{link}`, the tool frame fixed to `{}`, the last movable joint's child (--tip {} for that one)",
            e.last_moving, e.last_moving
        );
    }
    if e.fixed_beyond.is_empty() {
        return format!("end effector: link `{link}`, the last movable joint's child");
    }
    let names: Vec<String> = e.fixed_beyond.iter().map(|l| format!("`{l}`")).collect();
    format!(
        "end effector: link `{link}`, the last movable joint's child; fixed to it: {} (--tip NAME makes one of them the end effector)",
        names.join(", ")
    )
}
