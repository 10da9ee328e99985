//! Operation counts and generation times of the programs, closed form against recursion.
//!
//! `cargo run --release -p robot-symbolic --example op_counts -- [MODEL ...]` (TOML or
//! URDF files); with no argument, the repository's arms; `--prefixes MODEL`: a table over
//! the first n joints of a model. `--help` says so.

use robot_symbolic::ParamMode;
use robot_symbolic::codegen::budget::{Budget, Product, closed_form_within, duration};
use robot_symbolic::codegen::{Strategy, choose};
use robot_symbolic::derive::{Arm, Method};
use robot_symbolic::model::Model;
use std::time::Instant;

const HELP: &str = "\
Operation counts of the generated programs, closed form against recursion.

usage: op_counts [MODEL ...]        each model (TOML or URDF): the automatic strategy's
                                    choice (the closed form's cost, or why it was not
                                    derived) and both programs' operations per function
       op_counts --prefixes MODEL   a markdown table over the first n joints of MODEL
                                    (the closed form while it takes under 5 s)
       op_counts                    the repository's arms";

fn report(label: &str, model: &Model) {
    for (mode_name, mode) in [
        ("params", ParamMode::Symbolic),
        ("folded", ParamMode::Folded(Default::default())),
    ] {
        let t0 = Instant::now();
        let rec = choose(model, &mode, Strategy::Recursive).unwrap();
        let t_rec = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let auto = choose(model, &mode, Strategy::Auto).unwrap();
        let t_auto = t0.elapsed().as_secs_f64();
        let cf = auto.equations.is_some().then(|| {
            let t0 = Instant::now();
            let c = choose(model, &mode, Strategy::ClosedForm).unwrap();
            (c, t0.elapsed().as_secs_f64())
        });
        println!(
            "{label} ({} joints, {mode_name}): recursive programs in {:.3} s{}",
            model.joints.len(),
            t_rec,
            cf.as_ref()
                .map(|(_, t)| format!(", closed form in {t:.3} s"))
                .unwrap_or_default()
        );
        match &auto.declined {
            Some(why) => println!("  auto ({t_auto:.3} s): recursive: {why}"),
            None => println!(
                "  auto ({t_auto:.3} s): closed form in {} units (~{}; budget {}), chosen for: {}",
                auto.closed_form_units,
                duration(auto.closed_form_units),
                Budget::AUTO.units,
                auto.closed_form.join(", ")
            ),
        }
        for (name, p) in rec.programs.named() {
            let c = cf.as_ref().map(|(c, _)| {
                c.programs
                    .named()
                    .into_iter()
                    .find(|(n, _)| *n == name)
                    .unwrap()
                    .1
                    .op_counts()
            });
            println!(
                "  {name:22} recursive {:>6} ({}){}",
                p.op_counts().total(),
                p.op_counts(),
                c.map(|c| format!("   closed form {:>6} ({c})", c.total()))
                    .unwrap_or_default()
            );
        }
    }
}

/// A markdown table of the programs of the first n joints of a model, n = 2..=N: the
/// closed form (derived while it takes under `budget_s` seconds per size) against the
/// recursion, in operations per function.
fn prefix_table(model: &Model, budget_s: f64) {
    let funcs = [
        "mass_matrix",
        "coriolis_matrix",
        "inverse_dynamics",
        "forward_dynamics",
    ];
    println!("| n | M closed / rec | C closed / rec | id closed / rec | fd closed / rec |");
    println!("|---|---|---|---|---|");
    let mut closed_ok = true;
    for n in 2..=model.joints.len() {
        let mut m = model.clone();
        m.joints.truncate(n);
        let mode = ParamMode::Symbolic;
        let rec = choose(&m, &mode, Strategy::Recursive).unwrap().programs;
        let cf = closed_ok.then(|| {
            let t0 = Instant::now();
            let arm = Arm::new(&m, &mode).unwrap();
            let c = closed_form_within(&arm, Method::NewtonEuler, Product::Programs, None);
            closed_ok = t0.elapsed().as_secs_f64() < budget_s;
            c.expect("no limit").programs.expect("programs")
        });
        let cells: Vec<String> = funcs
            .iter()
            .map(|f| {
                let get = |ps: &robot_symbolic::codegen::Programs| {
                    ps.named()
                        .into_iter()
                        .find(|(name, _)| name == f)
                        .unwrap()
                        .1
                        .op_counts()
                        .total()
                };
                match &cf {
                    Some(c) => format!("{} / {}", get(c), get(&rec)),
                    None => format!("- / {}", get(&rec)),
                }
            })
            .collect();
        println!("| {n} | {} |", cells.join(" | "));
    }
}

fn main() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!("{HELP}");
        return;
    }
    if let [flag, file] = args.as_slice() {
        if flag == "--prefixes" {
            let model = Model::load_with(std::path::Path::new(file), None)
                .unwrap()
                .model;
            prefix_table(&model, 5.0);
            return;
        }
    }
    let files: Vec<String> = if args.is_empty() {
        [
            "models/planar_2r.toml",
            "models/planar_3r.toml",
            "examples/models/puma560.toml",
            "examples/models/panda.toml",
            "examples/models/chain12.toml",
            "examples/models/chain20.toml",
        ]
        .iter()
        .map(|f| format!("{root}/{f}"))
        .collect()
    } else {
        args
    };
    for f in &files {
        let model = Model::load_with(std::path::Path::new(f), None)
            .unwrap_or_else(|e| panic!("{e}"))
            .model;
        report(f.rsplit('/').next().unwrap_or(f), &model);
    }
}
