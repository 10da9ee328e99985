//! The page itself: the scene checked, its frames embedded as compact JSON in the template
//! (`head.html`, then the renderer `arm.js`), written atomically.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use super::{HtmlStats, Scene};
use crate::animate::Plane;
use crate::plot::{PlotError, write_atomically};

/// Renders the page and writes it to `path` (atomically). Errors, with no file written,
/// on empty or mismatched input, non-finite values, or an I/O failure.
pub fn write_html(path: &Path, scene: &Scene<'_>) -> Result<HtmlStats, PlotError> {
    let page = render_html(scene).map_err(|reason| PlotError::invalid(path, reason))?;
    write_atomically(path, |w| {
        w.write_all(page.as_bytes())
            .map_err(|e| PlotError::io(path, e))
    })?;
    Ok(HtmlStats {
        frames: scene.times.len(),
        bytes: page.len() as u64,
    })
}

/// The page as text; `Err` says what is wrong with the input.
pub fn render_html(scene: &Scene<'_>) -> Result<String, String> {
    validate(scene)?;
    let data = scene_json(scene);
    let title = html_escape(scene.title);
    // The template's placeholders: the title (HTML text, in the head part) and the data.
    let (head, tail) = TEMPLATE
        .split_once("{{DATA}}")
        .ok_or("template lacks {{DATA}}")?;
    let head = head.replace("{{TITLE}}", &title);
    let mut page = String::with_capacity(head.len() + data.len() + tail.len());
    page.push_str(&head);
    page.push_str(&data);
    page.push_str(tail);
    Ok(page)
}

fn validate(s: &Scene<'_>) -> Result<(), String> {
    let n = s.joints.len();
    let frames = s.times.len();
    if n == 0 {
        return Err("no joints".into());
    }
    if frames == 0 {
        return Err("no frames".into());
    }
    let count = |what: &str, len: usize| {
        if len == frames {
            Ok(())
        } else {
            Err(format!("{len} {what} for {frames} frames"))
        }
    };
    count("joint value rows", s.q.len())?;
    count("point rows", s.points.len())?;
    if let Some(a) = s.axes {
        count("axis rows", a.len())?;
    }
    if let Some(d) = s.desired {
        count("desired points", d.len())?;
    }
    if let Some(j) = s.joints.iter().find(|j| j.axis_at > n) {
        return Err(format!(
            "joint `{}`: axis point {} out of range (0..={n})",
            j.name, j.axis_at
        ));
    }
    if let Some(i) = s.times.iter().position(|t| !t.is_finite()) {
        return Err(format!("time of frame {i} is not finite"));
    }
    if let Some(i) = s.times.windows(2).position(|w| w[1] < w[0]) {
        return Err(format!("times decrease at frame {}", i + 1));
    }
    let finite3 = |p: &[f64; 3]| p.iter().all(|x| x.is_finite());
    for i in 0..frames {
        if s.q[i].len() != n || s.q[i].iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "frame {i}: expected {n} finite joint values, got {:?}",
                s.q[i]
            ));
        }
        if s.points[i].len() != n + 1 || !s.points[i].iter().all(finite3) {
            return Err(format!(
                "frame {i}: expected {} finite points (base and {n} link frames), got {}",
                n + 1,
                s.points[i].len()
            ));
        }
        if let Some(a) = s.axes
            && (a[i].len() != n || !a[i].iter().all(finite3))
        {
            return Err(format!("frame {i}: expected {n} finite axis directions"));
        }
        if let Some(d) = s.desired
            && !finite3(&d[i])
        {
            return Err(format!("frame {i}: desired point is not finite"));
        }
    }
    if !s.gravity.iter().all(|x| x.is_finite()) {
        return Err("gravity is not finite".into());
    }
    Ok(())
}

/// Appends `x` with at most `decimals` decimals, trailing zeros dropped (`-0` as `0`).
pub(super) fn push_num(out: &mut String, x: f64, decimals: usize) {
    let start = out.len();
    let _ = write!(out, "{x:.decimals$}");
    if out[start..].contains('.') {
        let trimmed = out.trim_end_matches('0').trim_end_matches('.').len();
        out.truncate(trimmed);
    }
    if &out[start..] == "-0" {
        out.truncate(start);
        out.push('0');
    }
}

fn push_nums(out: &mut String, xs: impl IntoIterator<Item = f64>, decimals: usize) {
    out.push('[');
    for (k, x) in xs.into_iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        push_num(out, x, decimals);
    }
    out.push(']');
}

/// A JSON string that is also safe inside `<script>`: `<`, `>`, `&` and the JavaScript
/// line separators are escaped too.
fn push_json_str(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 || matches!(c, '<' | '>' | '&' | '\u{2028}' | '\u{2029}') => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

fn html_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Decimals of the embedded numbers: times 1 µs, joint values 1e-4 rad (0.006°) or
/// 0.1 mm, positions 0.1 mm, axis directions 1e-3.
const T_DECIMALS: usize = 6;
const Q_DECIMALS: usize = 4;
const P_DECIMALS: usize = 4;
const AXIS_DECIMALS: usize = 3;

fn scene_json(s: &Scene<'_>) -> String {
    let frames = s.times.len();
    let n = s.joints.len();
    let mut o = String::with_capacity(frames * (16 + 50 * n) + 1024);
    o.push_str("{\"version\":1,\"title\":");
    push_json_str(&mut o, s.title);
    o.push_str(",\"subtitle\":");
    push_json_str(&mut o, s.subtitle);
    let _ = write!(
        o,
        ",\"samples\":{},\"frames\":{frames}",
        if s.samples == 0 { frames } else { s.samples }
    );
    o.push_str(",\"joints\":[");
    for (k, j) in s.joints.iter().enumerate() {
        if k > 0 {
            o.push(',');
        }
        o.push_str("{\"name\":");
        push_json_str(&mut o, &j.name);
        let _ = write!(
            o,
            ",\"prismatic\":{},\"axis_at\":{}}}",
            j.prismatic, j.axis_at
        );
    }
    o.push_str("],\"plane\":");
    o.push_str(match s.plane {
        None => "null",
        Some(Plane::XY) => "\"xy\"",
        Some(Plane::XZ) => "\"xz\"",
        Some(Plane::YZ) => "\"yz\"",
    });
    o.push_str(",\"gravity\":");
    push_nums(&mut o, s.gravity, 6);
    o.push_str(",\n\"t\":");
    push_nums(&mut o, s.times.iter().copied(), T_DECIMALS);
    o.push_str(",\n\"q\":[");
    for (i, q) in s.q.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        push_nums(&mut o, q.iter().copied(), Q_DECIMALS);
    }
    o.push_str("],\n\"p\":[");
    for (i, pts) in s.points.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        push_nums(&mut o, pts.iter().flatten().copied(), P_DECIMALS);
    }
    o.push_str("],\n\"axes\":");
    match s.axes {
        None => o.push_str("null"),
        Some(axes) => {
            o.push('[');
            for (i, a) in axes.iter().enumerate() {
                if i > 0 {
                    o.push(',');
                }
                push_nums(&mut o, a.iter().flatten().copied(), AXIS_DECIMALS);
            }
            o.push(']');
        }
    }
    o.push_str(",\n\"desired\":");
    match s.desired {
        None => o.push_str("null"),
        Some(d) => {
            o.push('[');
            for (i, p) in d.iter().enumerate() {
                if i > 0 {
                    o.push(',');
                }
                push_nums(&mut o, *p, P_DECIMALS);
            }
            o.push(']');
        }
    }
    o.push('}');
    o
}

/// The page: markup and style, then the renderer (`arm.js`) inlined.
const TEMPLATE: &str = concat!(
    include_str!("head.html"),
    include_str!("arm.js"),
    "</script>\n</body>\n</html>\n"
);
