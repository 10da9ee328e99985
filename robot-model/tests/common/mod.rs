//! The repository's model files, loaded for the tests (every tip of a branching URDF).

#![allow(dead_code)] // each test uses its part

use std::path::{Path, PathBuf};

use robot_symbolic::model::Model;

/// The repository's root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every model file in the repository (TOML models and URDFs, the test fixtures included),
/// with each tip of a URDF whose tree branches: (label, model).
pub fn every_model() -> Vec<(String, Model)> {
    let mut files = Vec::new();
    for dir in [
        "models",
        "examples/models",
        "examples/urdf",
        "tests/fixtures/urdf",
    ] {
        let mut here: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                matches!(
                    p.extension().and_then(|e| e.to_str()),
                    Some("toml" | "urdf")
                )
            })
            .collect();
        here.sort();
        files.extend(here);
    }
    let mut out = Vec::new();
    for f in files {
        let label = f.strip_prefix(root()).unwrap_or(&f).display().to_string();
        match Model::load_with(&f, None) {
            Ok(l) => out.push((label, l.model)),
            Err(e) => {
                // A branching tree: its error lists the tips it can end at.
                let text = e.to_string();
                let tips = text
                    .split_once("can end at ")
                    .and_then(|(_, rest)| rest.split_once(';'))
                    .map(|(list, _)| {
                        list.split('`')
                            .skip(1)
                            .step_by(2)
                            .map(str::to_string)
                            .collect::<Vec<_>>()
                    })
                    .unwrap_or_else(|| panic!("{label}: {text}"));
                // Some tips are refused (a finger that mimics another): not a model.
                let before = out.len();
                for tip in tips {
                    if let Ok(l) = Model::load_with(&f, Some(&tip)) {
                        out.push((format!("{label} --tip {tip}"), l.model));
                    }
                }
                assert!(out.len() > before, "{label}: no tip loads: {text}");
            }
        }
    }
    assert!(out.len() >= 15, "the repository's models: {}", out.len());
    out
}

/// A reproducible stream of values in [-3, 3) (xorshift64*).
pub struct Stream(u64);

impl Stream {
    pub fn new(seed: u64) -> Stream {
        Stream(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    pub fn value(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        bits as f64 / (1u64 << 53) as f64 * 6.0 - 3.0
    }

    pub fn vec(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.value()).collect()
    }
}
