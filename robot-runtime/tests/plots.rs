//! PNG plots and GIF animations: decoded back and checked (size, colours, frames),
//! bad inputs give errors and leave no file behind.
#![cfg(feature = "plots")]

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use robot_runtime::animate::{
    Animation, Plane, choose_plane, project_planar, reach_of, write_frame_png, write_gif,
};
use robot_runtime::plot::{
    Joint, LinePlot, LineStyle, PlotError, Rgb, energy_plot, joints_plot, write_line_plot_png,
};

/// A fresh, empty directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let dir = std::env::temp_dir().join(format!(
            "robot-sim-plots-{}-{nanos}-{name}",
            std::process::id()
        ));
        fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    fn path(&self, file: &str) -> PathBuf {
        self.0.join(file)
    }

    fn entries(&self) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// A damped double-pendulum-like signal.
fn signals(n: usize, dt: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let q1 = t
        .iter()
        .map(|&t| 1.2 * (-0.25 * t).exp() * (2.1 * t).cos() - 0.3)
        .collect();
    let q2 = t
        .iter()
        .map(|&t| 2.0 * (-0.15 * t).exp() * (3.3 * t + 0.5).sin())
        .collect();
    (t, q1, q2)
}

/// The 2R arm's points (origin, elbow, tip) per sample.
fn arm_frames(q1: &[f64], q2: &[f64], a1: f64, a2: f64) -> Vec<Vec<[f64; 2]>> {
    q1.iter()
        .zip(q2)
        .map(|(&q1, &q2)| {
            let p1 = [a1 * q1.cos(), a1 * q1.sin()];
            let p2 = [p1[0] + a2 * (q1 + q2).cos(), p1[1] + a2 * (q1 + q2).sin()];
            vec![[0.0, 0.0], p1, p2]
        })
        .collect()
}

/// Decodes an RGB(A) PNG: (width, height, RGB pixels).
fn decode_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(channels == 3 || channels == 4, "{:?}", info.color_type);
    let px = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, px)
}

fn distinct(px: &[[u8; 3]]) -> usize {
    let mut v = px.to_vec();
    v.sort();
    v.dedup();
    v.len()
}

fn is_red(p: &[u8; 3]) -> bool {
    p[0] > 170 && p[1] < 90 && p[2] < 90
}

fn is_blue(p: &[u8; 3]) -> bool {
    p[2] > 150 && p[0] < 80 && p[1] < 150
}

/// Decodes a GIF: (width, height, frame count, delays).
fn decode_gif(path: &Path) -> (u16, u16, usize, Vec<u16>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (d.width(), d.height());
    let mut delays = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        delays.push(f.delay);
    }
    (w, h, delays.len(), delays)
}

#[test]
fn joints_plot_is_a_1000x600_png_with_red_and_blue_curves() {
    let dir = TempDir::new("joints");
    let (t, q1, q2) = signals(1201, 0.01);
    let path = dir.path("joints.png");
    joints_plot(
        &path,
        "2R arm",
        &t,
        &[Joint::revolute("θ1", &q1), Joint::revolute("θ2", &q2)],
    )
    .unwrap();
    let (w, h, px) = decode_png(&path);
    assert_eq!((w, h), (1000, 600));
    assert!(distinct(&px) > 20, "only {} colours", distinct(&px));
    assert!(px.iter().filter(|p| is_red(p)).count() > 500);
    assert!(px.iter().filter(|p| is_blue(p)).count() > 500);
    // Mostly white background.
    let white = px.iter().filter(|p| **p == [255, 255, 255]).count();
    assert!(white > px.len() / 2);
    assert_eq!(dir.entries(), ["joints.png"]);
}

#[test]
fn joints_plot_with_prismatic_and_constant_joints() {
    let dir = TempDir::new("joints4");
    let (t, q1, q2) = signals(300, 0.01);
    let d3 = vec![0.25; t.len()];
    let q4 = vec![0.0; t.len()];
    let path = dir.path("rrpr.png");
    joints_plot(
        &path,
        "RRPR",
        &t,
        &[
            Joint::revolute("", &q1),
            Joint::revolute("", &q2),
            Joint::prismatic("d3", &d3),
            Joint::revolute("q4", &q4),
        ],
    )
    .unwrap();
    let (w, h, px) = decode_png(&path);
    assert_eq!((w, h), (1000, 600));
    assert!(distinct(&px) > 20);
}

#[test]
fn energy_plot_is_written() {
    let dir = TempDir::new("energy");
    let (t, q1, q2) = signals(500, 0.01);
    let kinetic: Vec<f64> = q1.iter().map(|q| q * q).collect();
    let potential: Vec<f64> = q2.iter().map(|q| 3.0 - q * q).collect();
    let path = dir.path("energy.png");
    energy_plot(&path, "energy", &t, &kinetic, &potential).unwrap();
    let (w, h, px) = decode_png(&path);
    assert_eq!((w, h), (1000, 600));
    assert!(px.iter().filter(|p| is_red(p)).count() > 100);
    assert!(px.iter().filter(|p| is_blue(p)).count() > 100);
}

#[test]
fn custom_line_plot_size_and_constant_series() {
    let dir = TempDir::new("custom");
    let x = [0.0, 1.0, 2.0, 3.0];
    let y = [5.0; 4];
    let z = [0.0; 4];
    for style in [
        LineStyle::Solid,
        LineStyle::Dashed,
        LineStyle::DashDot,
        LineStyle::Dotted,
    ] {
        let mut plot = LinePlot::new("constant", "x", "y", &x)
            .with_series("five", &y, style, Rgb::GREEN)
            .with_series("zero", &z, style, Rgb::ORANGE);
        plot.width = 640;
        plot.height = 360;
        let path = dir.path("custom.png");
        write_line_plot_png(&path, &plot).unwrap();
        let (w, h, px) = decode_png(&path);
        assert_eq!((w, h), (640, 360));
        assert!(distinct(&px) > 10);
    }
    // Overwriting worked; no temporary files are left.
    assert_eq!(dir.entries(), ["custom.png"]);
}

#[test]
fn bad_plot_inputs_are_errors_and_leave_no_file() {
    let dir = TempDir::new("badplot");
    let path = dir.path("bad.png");
    let x = [0.0, 1.0, 2.0];
    let ok = [1.0, 2.0, 3.0];
    let nan = [1.0, f64::NAN, 3.0];
    let inf = [1.0, f64::INFINITY, 3.0];
    let short = [1.0, 2.0];
    let cases: Vec<LinePlot> = vec![
        LinePlot::new("empty x", "x", "y", &[]),
        LinePlot::new("no series", "x", "y", &x),
        LinePlot::new("nan", "x", "y", &x).with_series("n", &nan, LineStyle::Solid, Rgb::RED),
        LinePlot::new("inf", "x", "y", &x).with_series("i", &inf, LineStyle::Solid, Rgb::RED),
        LinePlot::new("nan x", "x", "y", &nan).with_series("o", &ok, LineStyle::Solid, Rgb::RED),
        LinePlot::new("len", "x", "y", &x).with_series("s", &short, LineStyle::Solid, Rgb::RED),
        LinePlot {
            width: 0,
            ..LinePlot::new("size", "x", "y", &x).with_series("o", &ok, LineStyle::Solid, Rgb::RED)
        },
        LinePlot {
            height: 100_000,
            ..LinePlot::new("size", "x", "y", &x).with_series("o", &ok, LineStyle::Solid, Rgb::RED)
        },
    ];
    for plot in &cases {
        let err = write_line_plot_png(&path, plot).unwrap_err();
        assert!(
            matches!(err, PlotError::InvalidInput { .. }),
            "{}: {err}",
            plot.title
        );
        assert_eq!(err.path(), path);
        assert!(err.to_string().contains("bad.png"), "{err}");
    }
    let err = joints_plot(&path, "none", &x, &[]).unwrap_err();
    assert!(matches!(err, PlotError::InvalidInput { .. }));
    let err = energy_plot(&path, "mismatch", &x, &ok, &short).unwrap_err();
    assert!(matches!(err, PlotError::InvalidInput { .. }));
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());

    // An unwritable location is an I/O error naming the path.
    let missing = dir.path("no/such/dir/plot.png");
    let plot = LinePlot::new("io", "x", "y", &x).with_series("o", &ok, LineStyle::Solid, Rgb::RED);
    let err = write_line_plot_png(&missing, &plot).unwrap_err();
    assert!(matches!(err, PlotError::Io { .. }), "{err}");
    assert_eq!(err.path(), missing);
    assert!(dir.entries().is_empty());
}

#[test]
fn lecture_gif_has_121_frames_and_is_small() {
    let dir = TempDir::new("gif121");
    let (t, q1, q2) = signals(1201, 0.01);
    let frames = arm_frames(&q1, &q2, 1.0, 0.7);
    let anim = Animation::new("2R arm", &frames, &t, 1.7);
    let path = dir.path("arm.gif");
    let stats = write_gif(&path, &anim).unwrap();
    assert_eq!(stats.frames, 121);
    assert_eq!((stats.width, stats.height), (400, 400));
    assert_eq!(stats.bytes, fs::metadata(&path).unwrap().len());
    assert!(stats.bytes < 3_000_000, "{} bytes", stats.bytes);
    let (w, h, n, delays) = decode_gif(&path);
    assert_eq!((w, h, n), (400, 400, 121));
    // Real time: 10 samples of 0.01 s = 10 centiseconds per frame.
    assert!(delays.iter().all(|&d| d == 10), "{delays:?}");
    assert_eq!(dir.entries(), ["arm.gif"]);
}

#[test]
fn gif_frame_count_delay_and_still_frame() {
    let dir = TempDir::new("gifsmall");
    let (t, q1, q2) = signals(50, 0.02);
    let frames = arm_frames(&q1, &q2, 0.5, 0.5);
    let mut anim = Animation::new("", &frames, &t, 1.0);
    anim.every = 7;
    anim.size = 200;
    anim.frame_delay_ms = Some(50);
    let path = dir.path("small.gif");
    let stats = write_gif(&path, &anim).unwrap();
    assert_eq!(stats.frames, 8); // samples 0, 7, ..., 49
    let (w, h, n, delays) = decode_gif(&path);
    assert_eq!((w, h, n), (200, 200, 8));
    assert!(delays.iter().all(|&d| d == 5), "{delays:?}");

    // A static arm still gives one frame per drawn sample.
    let still = vec![vec![[0.0, 0.0], [0.5, 0.0]]; 25];
    let t25: Vec<f64> = (0..25).map(|i| i as f64 * 0.01).collect();
    let mut anim2 = Animation::new("still", &still, &t25, 0.5);
    anim2.size = 128;
    anim2.every = 1;
    anim2.trace = false;
    let path2 = dir.path("still.gif");
    assert_eq!(write_gif(&path2, &anim2).unwrap().frames, 25);
    assert_eq!(decode_gif(&path2).2, 25);

    // One frame as PNG, with the blue arm and the red trace on it.
    let png_path = dir.path("frame.png");
    anim.size = 400;
    write_frame_png(&png_path, &anim, 40).unwrap();
    let (w, h, px) = decode_png(&png_path);
    assert_eq!((w, h), (400, 400));
    assert!(px.iter().filter(|p| is_blue(p)).count() > 50);
    assert!(px.iter().filter(|p| is_red(p)).count() > 20);
    let err = write_frame_png(&dir.path("x.png"), &anim, 50).unwrap_err();
    assert!(matches!(err, PlotError::InvalidInput { .. }));
    assert_eq!(dir.entries(), ["frame.png", "small.gif", "still.gif"]);
}

#[test]
fn bad_animation_inputs_are_errors_and_leave_no_file() {
    let dir = TempDir::new("badgif");
    let path = dir.path("bad.gif");
    let frames = vec![vec![[0.0, 0.0], [1.0, 0.0]]; 3];
    let nan = vec![vec![[0.0, 0.0], [f64::NAN, 0.0]]; 3];
    let hollow: Vec<Vec<[f64; 2]>> = vec![vec![], vec![], vec![]];
    let t = [0.0, 0.1, 0.2];
    let t_nan = [0.0, f64::NAN, 0.2];
    let base = Animation::new("bad", &frames, &t, 1.0);
    let cases = vec![
        Animation::new("empty", &[], &[], 1.0),
        Animation::new("times", &frames, &t[..2], 1.0),
        Animation::new("nan", &nan, &t, 1.0),
        Animation::new("no points", &hollow, &t, 1.0),
        Animation::new("nan time", &frames, &t_nan, 1.0),
        Animation::new("reach", &frames, &t, 0.0),
        Animation::new("reach", &frames, &t, f64::NAN),
        Animation {
            every: 0,
            ..base.clone()
        },
        Animation {
            size: 10,
            ..base.clone()
        },
        Animation {
            size: 100_000,
            ..base.clone()
        },
    ];
    for anim in &cases {
        let err = write_gif(&path, anim).unwrap_err();
        assert!(
            matches!(err, PlotError::InvalidInput { .. }),
            "{}: {err}",
            anim.title
        );
        assert_eq!(err.path(), path);
    }
    let err = write_gif(&dir.path("missing/a.gif"), &base).unwrap_err();
    assert!(matches!(err, PlotError::Io { .. }), "{err}");
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

#[test]
fn drawing_plane_is_the_one_of_least_variation() {
    let planar: Vec<Vec<[f64; 3]>> = (0..20)
        .map(|i| {
            let q = i as f64 * 0.1;
            vec![[0.0, 0.0, 0.3], [q.cos(), q.sin(), 0.3]]
        })
        .collect();
    assert_eq!(choose_plane(&planar), Plane::XY);
    let (plane, pts) = project_planar(&planar);
    assert_eq!(plane, Plane::XY);
    assert_eq!(pts[5][1], [0.5f64.cos(), 0.5f64.sin()]);
    assert_eq!(plane.axis_labels(), ["x [m]", "y [m]"]);

    let xz: Vec<Vec<[f64; 3]>> = planar
        .iter()
        .map(|f| f.iter().map(|p| [p[0], 0.2, p[1]]).collect())
        .collect();
    assert_eq!(choose_plane(&xz), Plane::XZ);
    let yz: Vec<Vec<[f64; 3]>> = planar
        .iter()
        .map(|f| f.iter().map(|p| [-1.0, p[0], p[1]]).collect())
        .collect();
    let (plane, pts) = project_planar(&yz);
    assert_eq!(plane, Plane::YZ);
    assert_eq!(pts[5][1], [0.5f64.cos(), 0.5f64.sin()]);
    // Degenerate inputs do not panic.
    assert_eq!(choose_plane(&[]), Plane::XY);
    assert_eq!(choose_plane(&[vec![[f64::NAN; 3]]]), Plane::XY);

    assert!((reach_of(&[vec![[0.0, 0.0], [3.0, 4.0]]]) - 5.0).abs() < 1e-12);
    assert_eq!(reach_of(&[]), 0.0);
}
