//! The `simulate` and `models` subcommands, run as a user runs them, and the run-time
//! derived dynamics against the compiled-in code.

mod common;

use common::{TempDir, robot_sim, root, run_ok};
use robot_sim::models::{Planar2R, Planar3R};
use robot_sim::nalgebra::SVector;
use robot_sim::runtime_model::RuntimeModel;
use robot_sim::symbolic::model::Model;
use robot_sim::{Dynamics, ExprTorque, IntegratorKind, SimConfig, Trajectory, simulate};
use serde_json::Value;
use std::f64::consts::FRAC_PI_2;
use std::fs;
use std::path::Path;

/// The CSV: header and rows of numbers.
fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = fs::read_to_string(path).expect("trajectory.csv");
    let mut lines = text.lines();
    let header = lines.next().expect("header").to_owned();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse::<f64>().expect("number"))
                .collect()
        })
        .collect();
    (header, rows)
}

fn summary(dir: &TempDir) -> Value {
    serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).expect("summary.json"))
        .expect("summary is JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

const HEADER_2R: &str =
    "t,q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2,kinetic_energy,potential_energy,total_energy";

#[test]
fn default_run_is_the_lecture_arm_hanging_down_with_all_outputs() {
    let dir = TempDir::new("default");
    let out = run_ok("simulate", &dir, &[]);
    assert!(out.contains("model: planar_2r (compiled in)"), "{out}");
    assert!(
        out.contains("came to rest at q = [-1.571, 0.000] rad"),
        "{out}"
    );

    let (header, rows) = read_csv(&dir.join("trajectory.csv"));
    assert_eq!(header, HEADER_2R);
    assert_eq!(rows.len(), 1201);
    let last = rows.last().expect("rows");
    assert!((last[0] - 12.0).abs() < 1e-12);
    assert!((last[1] + FRAC_PI_2).abs() < 1e-2, "theta1 = {}", last[1]);
    assert!(last[2].abs() < 1e-2, "theta2 = {}", last[2]);

    for name in ["joints.png", "energy.png"] {
        let file = fs::File::open(dir.join(name)).expect(name);
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .expect("PNG header");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("PNG decodes");
        assert_eq!((info.width, info.height), (1000, 600), "{name}");
    }

    let file = fs::File::open(dir.join("arm.gif")).expect("arm.gif");
    let bytes = file.metadata().expect("metadata").len();
    assert!(bytes < 4_000_000, "arm.gif is {bytes} bytes");
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opts.read_info(file).expect("GIF header");
    assert_eq!((dec.width(), dec.height()), (400, 400));
    let mut frames = 0;
    while dec.read_next_frame().expect("GIF frame decodes").is_some() {
        frames += 1;
    }
    assert_eq!(frames, 121, "every 10th of 1201 samples");

    let s = summary(&dir);
    assert_eq!(s["model"], "planar_2r");
    assert_eq!(s["dynamics"], "compiled in");
    assert_eq!(s["integrator"], "lecture-euler");
    assert_eq!(f(&s["dt"]), 0.01);
    assert_eq!(f(&s["duration"]), 12.0);
    assert_eq!(s["steps"], 1200);
    assert_eq!(s["stats"]["accepted_steps"], 1200);
    for (k, v) in [
        ("m1", 2.0),
        ("m2", 1.0),
        ("a1", 0.5),
        ("a2", 0.4),
        ("g", 9.81),
    ] {
        assert_eq!(f(&s["parameters"][k]), v, "{k}");
    }
    for k in ["b1", "b2", "c1", "c2"] {
        assert_eq!(f(&s["parameters"][k]), 0.5, "{k}");
    }
    assert_eq!(f(&s["final"]["t"]), 12.0);
    assert!((f(&s["final"]["q"][0]) + FRAC_PI_2).abs() < 1e-2);
    // Falling from rest at P = 0 to hanging down: E = -g (m1 a1 + m2 (a1 + a2)).
    let hanging = -9.81 * (2.0 * 0.5 + 0.9);
    assert!((f(&s["energy"]["change"]) - hanging).abs() < 1e-2, "{s}");
    assert!(f(&s["energy"]["max_abs_deviation"]) >= f(&s["energy"]["change"]).abs());
    // The change is friction's loss (no input works here) plus the scheme's drift.
    let e = &s["energy"];
    assert_eq!(f(&e["input_work"]), 0.0);
    assert!(f(&e["friction_loss"]) > 0.0);
    let balance = f(&e["input_work"]) - f(&e["friction_loss"]) + f(&e["drift"]);
    assert!((balance - f(&e["change"])).abs() < 1e-9, "{s}");
    assert_eq!(s["rest"]["at_rest"], true);
    assert!(f(&s["rest"]["since_t"]) > 5.0 && f(&s["rest"]["since_t"]) < 11.0);
    assert_eq!(s["gif"]["frames"], 121);
    assert!((f(&s["gif"]["reach"]) - 0.9).abs() < 1e-12);
}

#[test]
fn no_plots_writes_only_csv_and_summary() {
    let dir = TempDir::new("noplots");
    run_ok("simulate", &dir, &["--no-plots", "--duration", "1"]);
    let mut names: Vec<String> = fs::read_dir(dir.path())
        .expect("out dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["summary.json", "trajectory.csv"]);
    assert_eq!(read_csv(&dir.join("trajectory.csv")).1.len(), 101);
}

#[test]
fn options_reach_the_run() {
    let dir = TempDir::new("options");
    let out = run_ok(
        "simulate",
        &dir,
        &[
            "planar_2r",
            "--integrator",
            "rk4",
            "--dt",
            "0.005",
            "--duration",
            "0.5",
            "--q0",
            "-0.5,1.2",
            "--qd0",
            "0,-1",
            "--tau",
            "0",
            "--tau",
            "-0.5*sin(t)",
            "--set",
            "g=-9.81",
            "--set",
            "m2=1.5",
            "--no-plots",
        ],
    );
    assert!(out.contains("rk4"), "{out}");
    let (_, rows) = read_csv(&dir.join("trajectory.csv"));
    assert_eq!(rows.len(), 101);
    assert_eq!(&rows[0][1..5], &[-0.5, 1.2, 0.0, -1.0]);
    let t = rows[50][0];
    assert!(
        (rows[50][8] + 0.5 * t.sin()).abs() < 1e-12,
        "tau2 at t = {t}"
    );
    let s = summary(&dir);
    assert_eq!(s["integrator"], "rk4");
    assert_eq!(f(&s["parameters"]["g"]), -9.81);
    assert_eq!(f(&s["parameters"]["m2"]), 1.5);
    assert_eq!(s["tau"][1], "-0.5*sin(t)");

    // rk45 with smooth friction, the 3R arm.
    let dir = TempDir::new("rk45");
    let out = run_ok(
        "simulate",
        &dir,
        &[
            "planar_3r",
            "--integrator",
            "rk45",
            "--friction",
            "smooth",
            "--rtol",
            "1e-8",
            "--duration",
            "1",
            "--no-plots",
        ],
    );
    assert!(out.contains("model: planar_3r (compiled in)"), "{out}");
    let s = summary(&dir);
    assert_eq!(s["friction"]["smooth"], 0.01);
    assert_eq!(s["rtol"], 1e-8);
    assert_eq!(
        read_csv(&dir.join("trajectory.csv")).1[0].len(),
        1 + 4 * 3 + 3
    );
}

#[test]
fn scenario_files_and_flag_overrides() {
    let dir = TempDir::new("scenario");
    let out = run_ok(
        "simulate",
        &dir,
        &["--scenario", "scenarios/sine-joint2.toml", "--no-plots"],
    );
    assert!(out.contains("scenario: sine torque on joint 2"), "{out}");
    let s = summary(&dir);
    assert_eq!(s["tau"][1], "0.5*sin(t)");
    assert_eq!(f(&s["parameters"]["g"]), 0.0);
    assert_eq!(s["scenario"], "scenarios/sine-joint2.toml");
    assert_eq!(s["rest"]["at_rest"], false);
    assert_eq!(read_csv(&dir.join("trajectory.csv")).1.len(), 1201);

    // Flags win over the file.
    let dir = TempDir::new("scenario-override");
    run_ok(
        "simulate",
        &dir,
        &[
            "--scenario",
            "scenarios/sine-joint2.toml",
            "--duration",
            "2",
            "--set",
            "g=1",
            "--tau",
            "0",
            "--tau",
            "0",
            "--no-plots",
        ],
    );
    let s = summary(&dir);
    assert_eq!(f(&s["duration"]), 2.0);
    assert_eq!(f(&s["parameters"]["g"]), 1.0);
    assert_eq!(f(&s["parameters"]["c1"]), 0.5);
    assert_eq!(s["tau"][1], "0");

    // A model file next to the scenario, named relative to it.
    let dir = TempDir::new("scenario-relative");
    fs::create_dir_all(dir.path()).expect("mkdir");
    let model =
        fs::read_to_string(root().join("models/planar_2r.toml")).expect("model") + "# a copy\n";
    fs::write(dir.join("arm.toml"), model).expect("write model");
    fs::write(
        dir.join("s.toml"),
        "model = \"arm.toml\"\nduration = 0.5\nq0 = [\"pi/2\", 0]\ndescription = \"relative\"\n",
    )
    .expect("write scenario");
    let out_dir = dir.join("out");
    let (code, out, err) = robot_sim(&[
        "simulate",
        "--scenario",
        dir.join("s.toml").to_str().expect("path"),
        "--out",
        out_dir.to_str().expect("path"),
        "--no-plots",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("(derived at run time)"), "{out}");
    let (_, rows) = read_csv(&out_dir.join("trajectory.csv"));
    assert_eq!(rows[0][1], FRAC_PI_2);
}

/// The lecture's table (docs/lecture.md): what each shipped scenario must show.
#[test]
fn the_lecture_runs_show_what_the_lecture_saw() {
    let run = |name: &str| {
        let dir = TempDir::new(&format!("lecture-{name}"));
        let scen = format!("scenarios/{name}.toml");
        run_ok("simulate", &dir, &["--scenario", &scen, "--no-plots"]);
        let s = summary(&dir);
        assert_eq!(s["integrator"], "lecture-euler", "{name}");
        assert_eq!(f(&s["dt"]), 0.01, "{name}");
        assert_eq!(f(&s["duration"]), 12.0, "{name}");
        let q = |i: usize| f(&s["final"]["q"][i]);
        (s.clone(), q(0), q(1))
    };
    let (s, q1, q2) = run("gravity-friction");
    assert!((q1 + FRAC_PI_2).abs() < 1e-2 && q2.abs() < 1e-2, "{s}");
    assert_eq!(s["rest"]["at_rest"], true);
    let (s, q1, q2) = run("wrong-sign");
    assert!(
        (q1 - FRAC_PI_2).abs() < 1e-2 && q2.abs() < 1e-2,
        "swings up and holds: {s}"
    );
    let (s, _, _) = run("viscous-only");
    assert_eq!(s["rest"]["at_rest"], false, "not settled after 12 s");
    let (s, _, _) = run("no-friction");
    assert!(f(&s["energy"]["drift"]) > 1.0, "Euler gains energy: {s}");
    let (s, q1, q2) = run("no-gravity");
    assert_eq!((q1, q2), (0.0, 0.0));
    assert_eq!(s["rest"]["at_rest"], true);
    let (s, q1, _) = run("step-joint1");
    assert!(
        q1 > 0.05 && s["rest"]["at_rest"] == false,
        "moves slowly: {s}"
    );
    let (s, q1, q2) = run("sine-joint2");
    assert!(q1.abs() < 0.05 && q2.abs() < 0.2, "small oscillation: {s}");
    let (s, q1, q2) = run("sine-viscous-only");
    assert!(q1.abs() > 0.05 && q2.abs() > 0.05, "both links move: {s}");
    assert_eq!(s["rest"]["at_rest"], false);
}

#[test]
fn bad_input_is_one_line_exit_2_and_writes_nothing() {
    let dir = TempDir::new("bad");
    fs::create_dir_all(dir.path()).expect("mkdir");
    let bad_scenario = dir.join("bad.toml");
    fs::write(&bad_scenario, "dt = 0.01\nwind = 3\n").expect("write");
    let bad_q0 = dir.join("q0.toml");
    fs::write(&bad_q0, "q0 = [0, 0, 0]\n").expect("write");
    let bad_model = dir.join("broken.toml");
    fs::write(
        &bad_model,
        "name = \"x\"\n[[joints]]\ntype = \"revolute\"\n",
    )
    .expect("write");
    let (bs, bq, bm) = (
        bad_scenario.to_str().expect("path"),
        bad_q0.to_str().expect("path"),
        bad_model.to_str().expect("path"),
    );
    let cases: &[(&[&str], &str)] = &[
        (&["no/such/model.toml"], "no/such/model.toml"),
        (&[bm], "broken.toml:"),
        (&["--dt", "abc"], "--dt: `abc` is not a number"),
        (&["--dt", "0"], "--dt: must be > 0"),
        (&["--dt", "-0.01"], "--dt: must be > 0"),
        (&["--duration", "0"], "--duration: must be > 0"),
        (&["--q0", "1,2,3"], "--q0: expected 2"),
        (&["--qd0", "1"], "--qd0: expected 2"),
        (&["--q0", "1,x"], "--q0[2]"),
        (&["--set", "mass=3"], "unknown parameter `mass`"),
        (&["--set", "m1"], "expected name=value"),
        (
            &["--tau", "0", "--tau", "sin(t"],
            "torque expression for joint 2",
        ),
        (&["--tau", "0", "--tau", "q7"], "unknown variable `q7`"),
        (&["--tau", "0"], "expected 2 torque expressions"),
        (
            &["--integrator", "leapfrog"],
            "unknown integrator `leapfrog`",
        ),
        (&["--friction", "sticky"], "unknown friction law `sticky`"),
        (&["--every", "0"], "--every: must be at least 1"),
        (
            &["--scenario", "no-such-scenario.toml"],
            "cannot read scenario file",
        ),
        (&["--scenario", bs], "bad.toml:2:1:"),
        (&["--scenario", bq], "q0.toml:1:6: q0: expected 2 values"),
        (&["planar_3r", "--q0", "0,0"], "--q0: expected 3"),
        (&["--dt", "1", "--duration", "0.5"], "shorter than one step"),
    ];
    for (args, phrase) in cases {
        let out = dir.join("out");
        let mut all = vec!["simulate"];
        all.extend_from_slice(args);
        all.extend(["--out", out.to_str().expect("path")]);
        let (code, stdout, err) = robot_sim(&all);
        assert_eq!(code, 2, "{args:?}: {stdout} {err}");
        assert!(err.contains(phrase), "{args:?}: `{err}` lacks `{phrase}`");
        assert!(err.starts_with("robot-sim: error: "), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} created --out");
    }
    // --out naming a file.
    let file = dir.join("a-file");
    fs::write(&file, "").expect("write");
    let (code, _, err) = robot_sim(&["simulate", "--out", file.to_str().expect("path")]);
    assert_eq!(code, 2);
    assert!(err.contains("not a directory"), "{err}");
}

#[test]
fn a_run_that_blows_up_exits_1_and_writes_nothing() {
    let dir = TempDir::new("blowup");
    let (code, _, err) = robot_sim(&["simulate", "--tau", "1e6*t", "--tau", "0", "--out", dir.s()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("blew up at t = "), "{err}");
    assert!(err.contains("(step "), "{err}");
    assert!(!dir.path().exists());
}

#[test]
fn models_and_help() {
    let (code, out, err) = robot_sim(&["models"]);
    assert_eq!(code, 0, "{err}");
    for needle in [
        "planar_2r",
        "planar_3r",
        "models/planar_2r.toml",
        "Planar RR arm",
    ] {
        assert!(out.contains(needle), "{out}");
    }
    let (code, out, _) = robot_sim(&["models", "planar_2r"]);
    assert_eq!(code, 0);
    assert!(out.contains("m1 = 2") && out.contains("--set"), "{out}");
    let (code, out, _) = robot_sim(&["models", "--json"]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(v[1]["joints"], 3);
    let (code, _, err) = robot_sim(&["models", "planar_9r"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown built-in model `planar_9r`"), "{err}");
    for sub in ["simulate", "models", "derive", "eval"] {
        let (code, out, _) = robot_sim(&[sub, "--help"]);
        assert_eq!(code, 0, "{sub}");
        assert!(out.contains("Example"), "{sub} --help has no example");
    }
}

/// Simulates `arm` with a torque depending on the state, to exercise every term.
fn run<const N: usize, D: Dynamics<N>>(arm: &D, kind: IntegratorKind) -> Trajectory<N> {
    let q0 = SVector::from_fn(|i, _| 0.3 - 0.4 * i as f64);
    let qd0 = SVector::from_fn(|i, _| 0.5 * i as f64 - 0.2);
    let mut config = SimConfig::new(kind, 0.01, 2.0, q0, qd0);
    config.rtol = 1e-9;
    if kind.is_adaptive() {
        // Exact Coulomb friction at a sticking joint collapses any adaptive step.
        config.friction = robot_sim::FrictionModel::Smooth {
            velocity_scale: 0.01,
        };
    }
    let mut tau = vec!["0.5*sin(2*t) - 0.1*qd1".to_owned()];
    tau.extend((1..N).map(|i| format!("0.2*cos(t + q{})", i + 1)));
    let input = ExprTorque::<N>::parse(&tau).expect("torques parse");
    simulate(arm, &input, &config).expect("run")
}

fn same<const N: usize>(a: &Trajectory<N>, b: &Trajectory<N>, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.samples().iter().zip(b.samples()) {
        let close = |u: f64, v: f64| (u - v).abs() <= 1e-12 * (1.0 + v.abs());
        let ok = close(x.t, y.t)
            && x.q.iter().zip(y.q.iter()).all(|(u, v)| close(*u, *v))
            && x.qd.iter().zip(y.qd.iter()).all(|(u, v)| close(*u, *v))
            && x.qdd.iter().zip(y.qdd.iter()).all(|(u, v)| close(*u, *v))
            && close(x.kinetic_energy, y.kinetic_energy)
            && close(x.potential_energy, y.potential_energy);
        assert!(ok, "{what}: compiled {x:?} vs run time {y:?}");
    }
}

fn runtime_of<const N: usize>(source: &str) -> RuntimeModel<N> {
    let model = Model::parse(source, "model.toml")
        .expect("model parses")
        .model;
    RuntimeModel::<N>::new(&model).expect("derives")
}

#[test]
fn run_time_derivation_matches_the_compiled_code() {
    let rt2 = runtime_of::<2>(Planar2R::MODEL_SOURCE);
    let rt3 = runtime_of::<3>(Planar3R::MODEL_SOURCE);
    for kind in IntegratorKind::ALL {
        let what = format!("planar_2r {kind}");
        same(&run(&Planar2R::default(), kind), &run(&rt2, kind), &what);
        let what = format!("planar_3r {kind}");
        same(&run(&Planar3R::default(), kind), &run(&rt3, kind), &what);
    }
    // Every function of the trait, with changed parameters on both sides.
    let mut compiled = Planar2R::default();
    compiled.params.m2 = 1.7;
    compiled.params.c1 = 0.0;
    let mut rt = rt2.clone();
    rt.set_parameter("m2", 1.7).expect("m2");
    rt.set_parameter("c1", 0.0).expect("c1");
    assert!(rt.set_parameter("m9", 1.0).is_err());
    let (q, qd) = (SVector::from([0.7, -1.1]), SVector::from([-0.4, 2.3]));
    assert_eq!(compiled.mass_matrix(&q), rt.mass_matrix(&q));
    assert_eq!(compiled.other_effects(&q, &qd), rt.other_effects(&q, &qd));
    assert_eq!(
        compiled.coriolis_matrix(&q, &qd),
        rt.coriolis_matrix(&q, &qd)
    );
    assert_eq!(compiled.gravity(&q), rt.gravity(&q));
    assert_eq!(compiled.friction(&qd), rt.friction(&qd));
    assert_eq!(compiled.friction_coefficients(), rt.friction_coefficients());
    assert_eq!(compiled.kinetic_energy(&q, &qd), rt.kinetic_energy(&q, &qd));
    assert_eq!(compiled.potential_energy(&q), rt.potential_energy(&q));
    assert_eq!(compiled.joint_positions(&q), rt.joint_positions(&q));
    assert_eq!(compiled.terms(&q, &qd), rt.terms(&q, &qd));
    assert_eq!(rt.model_name(), "planar_2r");
    assert_eq!(rt.joint_names(), ["q1", "q2"]);
    assert!(
        RuntimeModel::<3>::new(
            &Model::parse(Planar2R::MODEL_SOURCE, "m.toml")
                .expect("parses")
                .model
        )
        .is_err()
    );
}

#[test]
fn cli_compiled_and_run_time_paths_agree() {
    let dir = TempDir::new("paths");
    fs::create_dir_all(dir.path()).expect("mkdir");
    for (file, n) in [("planar_2r", 2), ("planar_3r", 3)] {
        let src = fs::read_to_string(root().join(format!("models/{file}.toml"))).expect("model");
        let copy = dir.join(&format!("{file}-edited.toml"));
        fs::write(
            &copy,
            src + "\n# an edited copy: not the compiled-in text\n",
        )
        .expect("copy");
        let copy = copy.to_str().expect("path").to_owned();
        let args = [
            "--integrator",
            "rk4",
            "--q0",
            if n == 2 { "0.3,-0.2" } else { "0.3,-0.2,0.1" },
        ];
        let a = TempDir::new(&format!("paths-{file}-compiled"));
        let b = TempDir::new(&format!("paths-{file}-runtime"));
        let c = TempDir::new(&format!("paths-{file}-forced"));
        let out_a = run_ok(
            "simulate",
            &a,
            &[&[file][..], &args, &["--no-plots"]].concat(),
        );
        let out_b = run_ok(
            "simulate",
            &b,
            &[&[copy.as_str()][..], &args, &["--no-plots"]].concat(),
        );
        let out_c = run_ok(
            "simulate",
            &c,
            &[&[file][..], &args, &["--no-plots", "--derive-at-runtime"]].concat(),
        );
        assert!(out_a.contains("(compiled in)"), "{out_a}");
        assert!(out_b.contains("(derived at run time)"), "{out_b}");
        assert!(out_c.contains("(derived at run time)"), "{out_c}");
        assert_eq!(summary(&b)["dynamics"], "derived at run time");
        let (_, ra) = read_csv(&a.join("trajectory.csv"));
        for other in [&b, &c] {
            let (_, rb) = read_csv(&other.join("trajectory.csv"));
            assert_eq!(ra.len(), rb.len());
            for (x, y) in ra.iter().zip(&rb) {
                for (u, v) in x.iter().zip(y) {
                    assert!(
                        (u - v).abs() <= 1e-12 * (1.0 + v.abs()),
                        "{file}: {u} vs {v}"
                    );
                }
            }
        }
    }
    // The compiled-in text given as a path is recognised as built in.
    let d = TempDir::new("paths-by-file");
    let out = run_ok(
        "simulate",
        &d,
        &["models/planar_3r.toml", "--duration", "0.1", "--no-plots"],
    );
    assert!(out.contains("model: planar_3r (compiled in)"), "{out}");
}
