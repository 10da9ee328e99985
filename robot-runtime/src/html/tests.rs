//! Tests of the page, its frames and the joint geometry.

use super::render::push_num;
use super::*;

type Run = (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<[f64; 3]>>);

fn planar_1r(frames: usize) -> Run {
    let times: Vec<f64> = (0..frames).map(|i| i as f64 * 0.1).collect();
    let q: Vec<Vec<f64>> = times.iter().map(|t| vec![-t]).collect();
    let pts = q
        .iter()
        .map(|q| vec![[0.0; 3], [q[0].cos(), q[0].sin(), 0.0]])
        .collect();
    (times, q, pts)
}

#[test]
fn page_embeds_the_frames_and_loads_nothing() {
    let (times, q, pts) = planar_1r(5);
    let joints = [JointInfo::revolute("th<1>", 0)];
    let axes = vec![vec![[0.0, 0.0, 1.0]]; 5];
    let mut scene = Scene::new("1R \"arm\" </script>", &joints, &times, &q, &pts);
    scene.axes = Some(&axes);
    scene.plane = Some(Plane::XY);
    scene.gravity = [0.0, -9.81, 0.0];
    let page = render_html(&scene).expect("renders");
    assert!(page.starts_with("<!DOCTYPE html>"));
    // The title cannot end the script or inject markup.
    assert_eq!(page.matches("</script>").count(), 3, "{}", &page[..2000]);
    assert!(page.contains("<title>1R &quot;arm&quot; &lt;/script&gt;</title>"));
    let start = page.find("id=\"run-data\">").expect("data") + 14;
    let end = start + page[start..].find("</script>").expect("end");
    let data = &page[start..end];
    assert!(data.contains("\"t\":[0,0.1,0.2,0.3,0.4]"), "{data}");
    assert!(
        data.contains("\"q\":[[0],[-0.1],[-0.2],[-0.3],[-0.4]]"),
        "{data}"
    );
    assert!(data.contains("[0,0,0,0.995,-0.0998,0]"), "{data}");
    assert!(data.contains("\"plane\":\"xy\""), "{data}");
    assert!(data.contains("\"name\":\"th\\u003c1\\u003e\""), "{data}");
    assert!(data.contains("\"axes\":[[0,0,1],"), "{data}");
    assert!(data.contains("\"desired\":null"), "{data}");
    let lower = page.to_ascii_lowercase();
    for bad in [
        "://",
        "src=",
        "href=",
        "import",
        "fetch(",
        "url(",
        "xmlhttprequest",
        "websocket",
        "<link",
        "<img",
        "<iframe",
    ] {
        assert!(!lower.contains(bad), "page contains `{bad}`");
    }
    assert!(page.contains("default-src 'none'"));
}

#[test]
fn bad_input_is_refused() {
    let (times, q, pts) = planar_1r(3);
    let joints = [JointInfo::revolute("q1", 0)];
    let ok = Scene::new("x", &joints, &times, &q, &pts);
    assert!(render_html(&ok).is_ok());
    let mut s = ok.clone();
    s.times = &times[..2];
    assert!(
        render_html(&s)
            .unwrap_err()
            .contains("3 joint value rows for 2 frames")
    );
    let bad_pts = vec![vec![[0.0; 3]]; 3];
    let mut s = ok.clone();
    s.points = &bad_pts;
    assert!(
        render_html(&s)
            .unwrap_err()
            .contains("expected 2 finite points")
    );
    let nan = vec![vec![f64::NAN]; 3];
    let mut s = ok.clone();
    s.q = &nan;
    assert!(render_html(&s).is_err());
    let desired = [[0.0; 3]; 2];
    let mut s = ok.clone();
    s.desired = Some(&desired);
    assert!(render_html(&s).unwrap_err().contains("2 desired points"));
    let far = [JointInfo::revolute("q1", 2)];
    let mut s = ok;
    s.joints = &far;
    assert!(render_html(&s).unwrap_err().contains("out of range"));
}

#[test]
fn desired_path_is_embedded() {
    let (times, q, pts) = planar_1r(2);
    let joints = [JointInfo::prismatic("d1", 0)];
    let desired = [[1.0, 0.0, 0.0], [0.5, 0.25, 0.0]];
    let mut s = Scene::new("x", &joints, &times, &q, &pts);
    s.desired = Some(&desired);
    let page = render_html(&s).expect("renders");
    assert!(page.contains("\"desired\":[[1,0,0],[0.5,0.25,0]]"));
    assert!(page.contains("\"prismatic\":true"));
}

#[test]
fn numbers_are_short() {
    let mut s = String::new();
    for (x, d) in [
        (1.0, 4),
        (-0.00001, 4),
        (0.12345678, 4),
        (-2.5, 6),
        (1e-7, 6),
    ] {
        push_num(&mut s, x, d);
        s.push(' ');
    }
    assert_eq!(s, "1 0 0.1235 -2.5 0 ");
}

#[test]
fn frames_are_decimated_to_the_budget_keeping_the_last() {
    assert_eq!(frame_indices(0, 2), Vec::<usize>::new());
    assert_eq!(frame_indices(1, 2), [0]);
    let all = frame_indices(1201, 7);
    assert_eq!(all.len(), 1201);
    let long = frame_indices(12001, 7);
    assert!(long.len() <= MAX_FRAMES + 1, "{}", long.len());
    assert_eq!(long[1], long[2] - long[1]);
    assert_eq!(*long.last().expect("frames"), 12000);
    let wide = frame_indices(12001, 20);
    assert!(wide.len() * (16 + 50 * 20) <= FRAME_BUDGET_BYTES + 2000);
}

#[test]
fn the_gif_views_match_the_page_camera() {
    use crate::animate::{View, planar_plane, project_view};
    // Isometric, like the page's default spatial camera: from (1, 1, 1), z up.
    let iso = |p| View::Iso.project(p);
    let [u, v] = iso([1.0, 1.0, 1.0]);
    assert!(
        u.abs() < 1e-12 && v.abs() < 1e-12,
        "the view direction is a point"
    );
    assert!(iso([0.0, 0.0, 1.0])[1] > 0.0, "z up");
    assert!(iso([1.0, 0.0, 0.0])[0] < 0.0 && iso([0.0, 1.0, 0.0])[0] > 0.0);
    assert_eq!("XZ".parse::<View>(), Ok(View::Plane(Plane::XZ)));
    assert!(
        "top"
            .parse::<View>()
            .unwrap_err()
            .contains("xy, xz, yz, iso")
    );
    let flat = vec![vec![[0.0, 0.0, 0.2], [1.0, 0.5, 0.2]]];
    assert_eq!(planar_plane(&flat), Some(Plane::XY));
    assert_eq!(View::default_for(&flat), View::Plane(Plane::XY));
    let spatial = vec![vec![[0.0; 3], [1.0, 0.5, 0.2]]];
    assert_eq!(planar_plane(&spatial), None);
    assert_eq!(View::default_for(&spatial), View::Iso);
    let [a, b] = project_view(&spatial, View::Plane(Plane::YZ))[0][1];
    assert_eq!((a, b), (0.5, 0.2));
}

#[test]
fn joint_axes_follow_both_conventions_and_frames() {
    // Planar 2R in standard DH: both axes along z, through the base and o_1.
    let std_row = |a: f64, alpha: f64| JointRow {
        mount: Mount::Standard {
            a,
            alpha,
            d: 0.0,
            theta: 0.0,
        },
        prismatic: false,
    };
    let mod_row = |a: f64, alpha: f64| JointRow {
        mount: Mount::Modified {
            a,
            alpha,
            d: 0.0,
            theta: 0.0,
        },
        prismatic: false,
    };
    let rows = [std_row(0.5, 0.0), std_row(0.4, 0.0)];
    let (o, z) = joint_axes(&rows, &[0.0, 1.0]);
    assert!((o[0][0] - 0.5).abs() < 1e-12 && o[0][1].abs() < 1e-12);
    assert!((o[1][0] - (0.5 + 0.4 * 1f64.cos())).abs() < 1e-12);
    assert!((o[1][1] - 0.4 * 1f64.sin()).abs() < 1e-12);
    assert_eq!(z, [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]);
    assert_eq!(axis_points(&rows), [0, 1]);
    // Standard: a twist of pi/2 on joint 1 tilts joint 2's axis (z_1) to -y.
    let (_, z) = joint_axes(
        &[std_row(0.0, std::f64::consts::FRAC_PI_2), std_row(0.3, 0.0)],
        &[0.0, 0.0],
    );
    assert!((z[1][1] + 1.0).abs() < 1e-12, "{z:?}");
    // Modified: the twist of row 2 acts before joint 2, whose axis is z_2 = -y.
    let rows = [
        mod_row(0.0, 0.0),
        mod_row(0.0, -std::f64::consts::FRAC_PI_2),
    ];
    let (o, z) = joint_axes(&rows, &[0.0, 0.3]);
    assert!((z[1][1] - 1.0).abs() < 1e-12, "{z:?}");
    assert!((z[0][2] - 1.0).abs() < 1e-12 && z[0][0].abs() < 1e-12);
    assert!(o[1].iter().all(|x| x.abs() < 1e-12));
    assert_eq!(axis_points(&rows), [1, 2]);
    // A prismatic joint moves its frame along its axis.
    let slide = JointRow {
        mount: Mount::Standard {
            a: 0.0,
            alpha: 0.0,
            d: 0.1,
            theta: 0.0,
        },
        prismatic: true,
    };
    let (o, _) = joint_axes(&[slide], &[0.2]);
    assert!((o[0][2] - 0.3).abs() < 1e-12);
    // A frame: origin 1 m up, rolled by pi/2, turning about its y axis, which the roll
    // has laid along base z; the next frame sits 0.5 m along its x.
    let frame = |xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3]| JointRow {
        mount: Mount::Frame { xyz, rpy, axis },
        prismatic: false,
    };
    let rows = [
        frame(
            [0.0, 0.0, 1.0],
            [std::f64::consts::FRAC_PI_2, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ),
        frame([0.5, 0.0, 0.0], [0.0; 3], [1.0, 0.0, 0.0]),
    ];
    let (o, z) = joint_axes(&rows, &[std::f64::consts::FRAC_PI_2, 0.0]);
    assert!((z[0][2] - 1.0).abs() < 1e-12, "{z:?}");
    assert!((o[0][2] - 1.0).abs() < 1e-12, "{o:?}");
    // Turned by pi/2 about base z, frame 1's x points along base y.
    assert!(
        (o[1][1] - 0.5).abs() < 1e-12 && (o[1][2] - 1.0).abs() < 1e-12,
        "{o:?}"
    );
    assert!((z[1][1] - 1.0).abs() < 1e-12, "{z:?}");
    assert_eq!(axis_points(&rows), [1, 2]);
}
