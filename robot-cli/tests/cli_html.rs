//! `arm.html`, the interactive 3-D page `simulate` writes: what it embeds, that nothing in
//! it loads from anywhere, its size, the GIF's `--view`, and (with headless Chromium) that
//! it renders the arm where the trajectory puts it, without errors.
//!
//! The browser tests need Chromium (`/usr/bin/chromium`, or `ROBOT_SIM_CHROMIUM=<path>`).
//! Without it they are skipped with a message, unless `ROBOT_SIM_BROWSER_TESTS=require`
//! (set by `.ci/run`, which installs Chromium) or `CI` is set: then they fail.

mod common;

use common::{TempDir, robot_sim, run_ok, summary};
use serde_json::Value;
use std::fs;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The page's embedded run data.
fn page_data(html: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"run-data\">";
    let start = html.find(open).expect("run data") + open.len();
    let end = start + html[start..].find("</script>").expect("end of run data");
    serde_json::from_str(&html[start..end]).expect("run data is JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(f).collect()
}

/// Anything that would make a browser load something: URLs and the attributes, CSS and
/// script calls that take one.
fn network_references(html: &str) -> Vec<String> {
    let lower = html.to_ascii_lowercase();
    let patterns = [
        "://",
        "src=",
        "src =",
        "href=",
        "href =",
        "import",
        "fetch(",
        "fetch (",
        "url(",
        "xmlhttprequest",
        "websocket",
        "eventsource",
        "sendbeacon",
        "<link",
        "<img",
        "<iframe",
        "<object",
        "<embed",
        "srcset",
        "//cdn",
        "www.",
    ];
    patterns
        .iter()
        .filter(|p| lower.contains(*p))
        .map(|p| {
            let at = lower.find(p).unwrap_or(0);
            let ctx = &html[at.saturating_sub(40)..(at + 40).min(html.len())];
            format!("`{p}` in ...{ctx}...")
        })
        .collect()
}

#[test]
fn the_page_embeds_the_run_and_loads_nothing() {
    let dir = TempDir::new("default");
    let out = run_ok("simulate", &dir, &[]);
    assert!(out.contains("arm.html (1201 frames"), "{out}");
    let html = fs::read_to_string(dir.join("arm.html")).expect("arm.html");
    assert!(html.starts_with("<!DOCTYPE html>"));
    let refs = network_references(&html);
    assert!(refs.is_empty(), "the page refers to the network: {refs:#?}");
    assert!(html.contains("default-src 'none'"), "CSP forbids loading");

    let d = page_data(&html);
    assert_eq!(d["title"], "planar_2r (lecture-euler)");
    assert_eq!(d["plane"], "xy");
    assert_eq!(nums(&d["gravity"]), [0.0, -9.81, 0.0]);
    assert_eq!(d["samples"], 1201);
    let joints = d["joints"].as_array().expect("joints");
    assert_eq!(joints.len(), 2);
    assert_eq!(joints[0]["name"], "q1");
    assert_eq!(joints[1]["prismatic"], false);
    // Standard DH: joint i turns about z_{i-1}, through the base and the elbow.
    assert_eq!(
        (&joints[0]["axis_at"], &joints[1]["axis_at"]),
        (&0.into(), &1.into())
    );

    // Every sample, with the trajectory's times and joint values and the lecture's
    // kinematics: (x1, y1) = a1 (C1, S1), (x2, y2) = (x1, y1) + a2 (C12, S12).
    let csv = fs::read_to_string(dir.join("trajectory.csv")).expect("csv");
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().expect("number")).collect())
        .collect();
    let t = nums(&d["t"]);
    let q = d["q"].as_array().expect("q");
    let p = d["p"].as_array().expect("p");
    let axes = d["axes"].as_array().expect("axes");
    assert_eq!(
        (t.len(), q.len(), p.len(), axes.len()),
        (1201, 1201, 1201, 1201)
    );
    for (i, row) in rows.iter().enumerate() {
        assert!((t[i] - row[0]).abs() < 1e-6, "t at {i}");
        let qi = nums(&q[i]);
        assert!(
            (qi[0] - row[1]).abs() < 1e-4 && (qi[1] - row[2]).abs() < 1e-4,
            "q at {i}"
        );
        let (q1, q2) = (row[1], row[2]);
        let (x1, y1) = (0.5 * q1.cos(), 0.5 * q1.sin());
        let (x2, y2) = (x1 + 0.4 * (q1 + q2).cos(), y1 + 0.4 * (q1 + q2).sin());
        let pi = nums(&p[i]);
        let want = [0.0, 0.0, 0.0, x1, y1, 0.0, x2, y2, 0.0];
        assert!(
            pi.iter().zip(want).all(|(a, b)| (a - b).abs() < 2e-4),
            "points at {i}: {pi:?} vs {want:?}"
        );
        assert_eq!(nums(&axes[i]), [0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    }
    assert_eq!(d["desired"], Value::Null);

    let s = summary(&dir);
    assert_eq!(s["html"]["frames"], 1201);
    assert_eq!(s["html"]["every"], 1);
    assert_eq!(s["gif"]["view"], "xy");
    assert!(
        s["outputs"]
            .as_array()
            .expect("outputs")
            .contains(&"arm.html".into())
    );
}

#[test]
fn a_spatial_arm_gets_its_axes_and_an_isometric_gif() {
    let dir = TempDir::new("puma");
    run_ok(
        "simulate",
        &dir,
        &["examples/models/puma560.toml", "--duration", "0.5"],
    );
    let html = fs::read_to_string(dir.join("arm.html")).expect("arm.html");
    assert!(network_references(&html).is_empty());
    let d = page_data(&html);
    assert_eq!(d["plane"], Value::Null, "the PUMA is spatial");
    assert_eq!(nums(&d["gravity"]), [0.0, 0.0, -9.81]);
    let p0 = nums(&d["p"][0]);
    assert_eq!(p0.len(), 3 * 7, "base and six link frames");
    // At q = 0 (Corke's PUMA): joint 1 about z0, joint 2 about z1 = -y... the first two
    // axes are those of the base and of frame 1 (alpha1 = pi/2 turns z into -y).
    let a0 = nums(&d["axes"][0]);
    assert_eq!(&a0[..6], [0.0, 0.0, 1.0, 0.0, -1.0, 0.0]);
    let s = summary(&dir);
    assert_eq!(s["gif"]["view"], "iso");
    assert_eq!(s["html"]["frames"], 51);
}

#[test]
fn a_seven_joint_twelve_second_page_stays_under_two_megabytes() {
    let dir = TempDir::new("panda");
    run_ok(
        "simulate",
        &dir,
        &["examples/models/panda.toml", "--duration", "12"],
    );
    let bytes = fs::metadata(dir.join("arm.html")).expect("arm.html").len();
    assert!(bytes < 2_000_000, "arm.html is {bytes} bytes");
    let d = page_data(&fs::read_to_string(dir.join("arm.html")).expect("arm.html"));
    assert_eq!(d["frames"], 1201, "every sample of the default sampling");
    assert_eq!(d["joints"].as_array().expect("joints").len(), 7);
    // Modified DH: joint i turns about z_i, through o_i.
    assert_eq!(d["joints"][0]["axis_at"], 1);
}

#[test]
fn long_runs_are_decimated_keeping_the_last_sample() {
    let dir = TempDir::new("long");
    run_ok("simulate", &dir, &["--dt", "0.001", "--duration", "12"]);
    let d = page_data(&fs::read_to_string(dir.join("arm.html")).expect("arm.html"));
    let t = nums(&d["t"]);
    assert!(t.len() <= 3001, "{} frames", t.len());
    assert!((t[t.len() - 1] - 12.0).abs() < 1e-9);
    assert_eq!(d["samples"], 12001);
    let every = summary(&dir)["html"]["every"].as_u64().expect("every") as f64;
    assert!(every > 1.0);
    assert!((t[1] - t[0] - every * 1e-3).abs() < 1e-9);
    assert!(
        d["subtitle"]
            .as_str()
            .expect("subtitle")
            .contains("of 12001 samples")
    );
}

#[test]
fn gif_view_flag() {
    let dir = TempDir::new("view");
    run_ok("simulate", &dir, &["--duration", "0.2", "--view", "iso"]);
    assert_eq!(summary(&dir)["gif"]["view"], "iso");
    run_ok("simulate", &dir, &["--duration", "0.2", "--view", "XZ"]);
    assert_eq!(summary(&dir)["gif"]["view"], "xz");
    let bad = TempDir::new("badview");
    let (code, _, err) = robot_sim(&["simulate", "--view", "top", "--out", bad.s()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--view: unknown view `top`; valid: xy, xz, yz, iso"),
        "{err}"
    );
    assert!(!bad.path().exists(), "nothing written on bad input");
}

// ---- in a real browser ----------------------------------------------------------------

/// The Chromium to use, or `None` (then the browser tests skip, unless required).
fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("ROBOT_SIM_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let candidates = ["/usr/bin/chromium", "/usr/bin/chromium-browser"];
    candidates.iter().map(PathBuf::from).find(|p| p.is_file())
}

fn browser_required() -> bool {
    std::env::var("ROBOT_SIM_BROWSER_TESTS").is_ok_and(|v| v == "require")
        || std::env::var_os("CI").is_some()
}

/// Chromium, or a skip message (`None`); a panic if the browser tests are required.
fn browser_or_skip(test: &str) -> Option<PathBuf> {
    match chromium() {
        Some(p) => Some(p),
        None if browser_required() => panic!(
            "{test}: Chromium not found (/usr/bin/chromium or ROBOT_SIM_CHROMIUM) but the \
             browser tests are required here (ROBOT_SIM_BROWSER_TESTS=require or CI)"
        ),
        None => {
            eprintln!(
                "SKIPPED {test}: Chromium not found (install Debian's `chromium` or set \
                 ROBOT_SIM_CHROMIUM); .ci/run installs it and runs this test"
            );
            None
        }
    }
}

/// What one headless load of the page gave.
struct Shot {
    /// RGB pixels, row-major.
    rgb: Vec<u8>,
    width: usize,
    height: usize,
    /// The DOM after the scripts ran.
    dom: String,
    /// Chromium's log (console messages land here).
    log: String,
}

const WIDTH: usize = 1000;
const HEIGHT: usize = 800;

/// Loads `page#fragment` in headless Chromium: a screenshot of the viewport and the DOM.
fn load(chromium: &Path, page: &Path, fragment: &str, png: &Path) -> Shot {
    let profile = TempDir::new(&format!(
        "profile-{}",
        png.file_stem().and_then(|s| s.to_str()).unwrap_or("x")
    ));
    fs::create_dir_all(profile.path()).expect("profile dir");
    let url = format!("file://{}#{fragment}", page.display());
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=3000",
        ])
        .arg(format!("--user-data-dir={}", profile.s()))
        .arg(format!("--window-size={WIDTH},{HEIGHT}"))
        .arg(format!("--screenshot={}", png.display()))
        .arg("--dump-dom")
        .arg(&url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", chromium.display()));
    // Read both pipes on threads (a full pipe would block Chromium), with a deadline.
    let mut stdout = child.stdout.take().expect("stdout");
    let mut stderr = child.stderr.take().expect("stderr");
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let deadline = Instant::now() + Duration::from_secs(90);
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait for chromium") {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium took more than 90 s on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let dom = out.join().expect("stdout reader");
    let log = err.join().expect("stderr reader");
    assert!(
        status.success(),
        "chromium failed on {url}: {status}\n{log}"
    );
    let file = fs::File::open(png).unwrap_or_else(|e| panic!("no screenshot of {url}: {e}\n{log}"));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("screenshot is a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("PNG decodes");
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("screenshot colour type {other:?}"),
    };
    let (width, height) = (info.width as usize, info.height as usize);
    let rgb = buf[..width * height * channels]
        .chunks_exact(channels)
        .flat_map(|px| [px[0], px[1], px[2]])
        .collect();
    Shot {
        rgb,
        width,
        height,
        dom,
        log,
    }
}

impl Shot {
    /// The value of `attr` on the `#state` element the page fills after drawing.
    fn state(&self, attr: &str) -> String {
        let start = self
            .dom
            .find("<div id=\"state\"")
            .expect("#state in the DOM");
        let tag = &self.dom[start..start + self.dom[start..].find('>').expect("tag end")];
        let key = format!("{attr}=\"");
        let at = tag
            .find(&key)
            .unwrap_or_else(|| panic!("no {attr} in {tag}"))
            + key.len();
        tag[at..at + tag[at..].find('"').expect("quote")].to_owned()
    }

    /// The text of `#errors` (errors the page caught: window.onerror, console.error).
    fn errors(&self) -> String {
        let open = "<pre id=\"errors\">";
        let start = self.dom.find(open).expect("#errors in the DOM") + open.len();
        let end = start + self.dom[start..].find("</pre>").expect("end of #errors");
        self.dom[start..end].to_owned()
    }

    /// Console messages and load failures in Chromium's log.
    fn console_problems(&self) -> Vec<&str> {
        self.log
            .lines()
            .filter(|l| {
                l.contains("CONSOLE")
                    || l.contains("Uncaught")
                    || l.contains("Refused to")
                    || l.contains("net::ERR")
            })
            .collect()
    }

    /// Number of distinct colours (a blank page has one or two).
    fn colours(&self) -> usize {
        let mut seen = std::collections::HashSet::new();
        for px in self.rgb.chunks_exact(3) {
            seen.insert((px[0], px[1], px[2]));
        }
        seen.len()
    }

    /// Pixels differing from `other`'s.
    fn differing(&self, other: &Shot) -> usize {
        self.rgb
            .chunks_exact(3)
            .zip(other.rgb.chunks_exact(3))
            .filter(|(a, b)| a != b)
            .count()
    }

    /// Centre of the largest blob of the end-effector marker's colour (#9467bd): the
    /// marker is a disc of radius 7 px; the only other purple is the key's short line.
    fn end_effector(&self) -> (f64, f64) {
        let (w, h) = (self.width, self.height);
        let purple = |i: usize| {
            let px = &self.rgb[3 * i..3 * i + 3];
            let d = |a: u8, b: u8| (i32::from(a) - i32::from(b)).abs();
            d(px[0], 0x94) <= 12 && d(px[1], 0x67) <= 12 && d(px[2], 0xbd) <= 12
        };
        let mut seen = vec![false; w * h];
        let mut best: (usize, f64, f64) = (0, 0.0, 0.0);
        for start in 0..w * h {
            if seen[start] || !purple(start) {
                continue;
            }
            let (mut n, mut sx, mut sy) = (0usize, 0.0, 0.0);
            let mut stack = vec![start];
            seen[start] = true;
            while let Some(i) = stack.pop() {
                let (x, y) = (i % w, i / w);
                n += 1;
                sx += x as f64;
                sy += y as f64;
                let mut push = |j: usize| {
                    if !seen[j] && purple(j) {
                        seen[j] = true;
                        stack.push(j);
                    }
                };
                if x > 0 {
                    push(i - 1);
                }
                if x + 1 < w {
                    push(i + 1);
                }
                if y > 0 {
                    push(i - w);
                }
                if y + 1 < h {
                    push(i + w);
                }
            }
            if n > best.0 {
                best = (n, sx / n as f64, sy / n as f64);
            }
        }
        assert!(
            best.0 >= 80,
            "no end-effector marker found (largest purple blob {} px)",
            best.0
        );
        (best.1, best.2)
    }
}

/// The frame nearest to `t` and its end-effector position, from the page's data.
fn frame_at(d: &Value, t: f64) -> (usize, [f64; 3]) {
    let times = nums(&d["t"]);
    let i = (0..times.len())
        .min_by(|&a, &b| (times[a] - t).abs().total_cmp(&(times[b] - t).abs()))
        .expect("frames");
    let p = nums(&d["p"][i]);
    let k = p.len() - 3;
    (i, [p[k], p[k + 1], p[k + 2]])
}

/// Loads the page at each time and checks what every load must show.
fn shots(chromium: &Path, dir: &TempDir, times: &[&str]) -> (Value, Vec<Shot>) {
    let page = dir.join("arm.html");
    let d = page_data(&fs::read_to_string(&page).expect("arm.html"));
    let shots: Vec<Shot> = times
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let png = dir.join(&format!("shot{k}.png"));
            let s = load(chromium, &page, &format!("t={t}"), &png);
            assert_eq!((s.width, s.height), (WIDTH, HEIGHT), "screenshot size");
            assert_eq!(s.errors(), "", "errors on the page at t={t}");
            let problems = s.console_problems();
            assert!(problems.is_empty(), "console at t={t}: {problems:#?}");
            assert_eq!(s.state("data-ready"), "1", "the page drew at t={t}");
            assert_eq!(s.state("data-playing"), "false", "a fragment pauses");
            let (want, _) = frame_at(&d, t.parse().expect("time"));
            assert_eq!(s.state("data-frame"), want.to_string(), "frame at t={t}");
            assert!(s.colours() > 200, "blank screenshot at t={t}");
            s
        })
        .collect();
    for i in 0..shots.len() {
        for j in i + 1..shots.len() {
            let n = shots[i].differing(&shots[j]);
            assert!(
                n > 2000,
                "t={} and t={} look alike ({n} pixels differ)",
                times[i],
                times[j]
            );
        }
    }
    (d, shots)
}

#[test]
fn browser_shows_the_lecture_arm_where_the_trajectory_puts_it() {
    let Some(chromium) =
        browser_or_skip("browser_shows_the_lecture_arm_where_the_trajectory_puts_it")
    else {
        return;
    };
    let dir = TempDir::new("browser-2r");
    run_ok("simulate", &dir, &[]);
    let times = ["0", "0.8", "11"];
    let (d, shots) = shots(&chromium, &dir, &times);
    // The planar arm is seen straight on, x right and y up: screen = c + s (x, -y).
    // Fit s and c on the first two end-effector positions, predict the third.
    let world: Vec<[f64; 3]> = times
        .iter()
        .map(|t| frame_at(&d, t.parse().expect("t")).1)
        .collect();
    let px: Vec<(f64, f64)> = shots.iter().map(Shot::end_effector).collect();
    let (dwx, dwy) = (world[1][0] - world[0][0], world[1][1] - world[0][1]);
    let (dpx, dpy) = (px[1].0 - px[0].0, px[1].1 - px[0].1);
    let s = (dpx * dwx - dpy * dwy) / (dwx * dwx + dwy * dwy);
    assert!(
        s > 100.0,
        "scale {s} px/m; end effector at {px:?} for {world:?}"
    );
    // No rotation: the cross term vanishes.
    let rot = (dpx * dwy + dpy * dwx) / (dwx * dwx + dwy * dwy);
    assert!(rot.abs() < 0.03 * s, "rotated view: {rot} vs {s}");
    let c = (px[0].0 - s * world[0][0], px[0].1 + s * world[0][1]);
    let predicted = (c.0 + s * world[2][0], c.1 - s * world[2][1]);
    let err = (predicted.0 - px[2].0).hypot(predicted.1 - px[2].1);
    assert!(
        err < 4.0,
        "end effector at t=11 drawn at {:?}, the trajectory puts it at {predicted:?}",
        px[2]
    );
    // At t = 0 it is out to the right (q = 0); hanging down at t = 11 it is below
    // where it started and left of it.
    assert!(px[2].1 > px[0].1 + 0.8 * s && px[2].0 < px[0].0 - 0.8 * s);
}

#[test]
fn browser_shows_a_spatial_arm_moving_the_right_way() {
    let Some(chromium) = browser_or_skip("browser_shows_a_spatial_arm_moving_the_right_way") else {
        return;
    };
    let dir = TempDir::new("browser-puma");
    run_ok(
        "simulate",
        &dir,
        &["examples/models/puma560.toml", "--duration", "3"],
    );
    let times = ["0", "1"];
    let (d, shots) = shots(&chromium, &dir, &times);
    let w0 = frame_at(&d, 0.0).1;
    let w1 = frame_at(&d, 1.0).1;
    let p0 = shots[0].end_effector();
    let p1 = shots[1].end_effector();
    // The default camera looks along -(1, 1, 1), z up, like the isometric GIF: screen
    // right (y - x)/sqrt(2), up (2z - x - y)/sqrt(6). Perspective bends that a little:
    // the drawn motion must point within 25 degrees of it.
    let d = [w1[0] - w0[0], w1[1] - w0[1], w1[2] - w0[2]];
    let want = (
        (d[1] - d[0]) / 2f64.sqrt(),
        -(2.0 * d[2] - d[0] - d[1]) / 6f64.sqrt(),
    );
    let got = (p1.0 - p0.0, p1.1 - p0.1);
    let cos = (want.0 * got.0 + want.1 * got.1) / (want.0.hypot(want.1) * got.0.hypot(got.1));
    assert!(
        cos > 25f64.to_radians().cos(),
        "end effector moved {got:?} px for {d:?} m (expected along {want:?}): {p0:?} -> {p1:?}"
    );
    assert!(got.0.hypot(got.1) > 30.0, "it visibly moves: {got:?}");
}
