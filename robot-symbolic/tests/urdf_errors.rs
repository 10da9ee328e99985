//! Issue 9: bad URDF files are errors at their line and column, never panics, hangs or
//! aborts (huge, deeply nested, binary or wrongly encoded input too).

use proptest::prelude::*;
use robot_symbolic::model::{MAX_MODEL_FILE_BYTES, Model, ModelErrors};
use std::time::{Duration, Instant};

const LIMIT: &str = r#"<limit lower="-1" upper="1" velocity="1" effort="1"/>"#;

fn errors(src: &str, tip: Option<&str>) -> ModelErrors {
    match Model::parse_urdf(src, "t.urdf", tip) {
        Ok(l) => panic!("accepted:\n{src}\nwarnings: {:?}", l.warnings),
        Err(e) => e,
    }
}

/// The errors as (line, column, message).
fn located(src: &str, tip: Option<&str>) -> Vec<(usize, usize, String)> {
    errors(src, tip)
        .0
        .into_iter()
        .map(|d| (d.line, d.column, d.message))
        .collect()
}

/// Exactly one error, at (line, column), its message containing every piece.
#[track_caller]
fn one_error(src: &str, tip: Option<&str>, line: usize, column: usize, pieces: &[&str]) {
    let errs = located(src, tip);
    assert_eq!(errs.len(), 1, "{errs:#?}");
    let (l, c, msg) = &errs[0];
    assert_eq!((*l, *c), (line, column), "{msg}");
    for p in pieces {
        assert!(msg.contains(p), "`{p}` not in: {msg}");
    }
}

/// A robot of two links `a` -> `b` joined by `joint` (the text of the joint's children).
fn two_links(joint_type: &str, inner: &str) -> String {
    format!(
        "<robot name=\"x\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"{joint_type}\">\n  <parent link=\"a\"/><child link=\"b\"/>\n  {inner}\n</joint>\n</robot>\n"
    )
}

#[test]
fn malformed_xml_at_its_position() {
    let src = "<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n";
    one_error(src, None, 3, 1, &["XML syntax error", "link"]);
    one_error("", None, 1, 1, &["XML syntax error"]);
    one_error("<robot name='x'", None, 1, 1, &["XML syntax error"]);
    one_error(
        "<!DOCTYPE robot>\n<robot name=\"x\"/>",
        None,
        1,
        1,
        &["DTD"],
    );
}

#[test]
fn the_root_must_be_robot() {
    let src = "<?xml version=\"1.0\"?>\n<model name=\"x\"/>\n";
    one_error(src, None, 2, 1, &["`<model>`", "`<robot>`"]);
    one_error(
        "<robot><link name=\"a\"/></robot>",
        None,
        1,
        1,
        &["no `name`"],
    );
}

#[test]
fn links_a_joint_names_must_exist() {
    let src = format!(
        "<robot name=\"x\">\n<link name=\"a\"/>\n<joint name=\"j\" type=\"revolute\">\n  <parent link=\"a\"/>\n  <child link=\"b\"/>{LIMIT}\n</joint>\n</robot>"
    );
    one_error(&src, None, 5, 16, &["joint `j`", "child link `b`"]);
    let src = "<robot name=\"x\">\n<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\">\n  <child link=\"a\"/>\n</joint>\n</robot>";
    one_error(src, None, 3, 1, &["joint `j` has no `<parent>`"]);
}

#[test]
fn cycles_are_errors() {
    // Every link a child: no root.
    let src = format!(
        "<robot name=\"x\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>{LIMIT}</joint>\n<joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"a\"/>{LIMIT}</joint>\n</robot>"
    );
    one_error(&src, None, 1, 1, &["no root link", "cycle"]);
    // A root, and a cycle beside it.
    let src = format!(
        "<robot name=\"x\">\n<link name=\"r\"/>\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n<joint name=\"j0\" type=\"revolute\"><parent link=\"r\"/><child link=\"a\"/>{LIMIT}</joint>\n<joint name=\"j1\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>{LIMIT}</joint>\n<joint name=\"j2\" type=\"revolute\"><parent link=\"c\"/><child link=\"b\"/>{LIMIT}</joint>\n</robot>"
    );
    one_error(&src, None, 7, 1, &["`j1`, `j2`", "cycle", "root `r`"]);
    // A joint from a link to itself.
    let src = "<robot name=\"x\">\n<link name=\"r\"/>\n<link name=\"a\"/>\n<joint name=\"self\" type=\"fixed\"><parent link=\"a\"/><child link=\"a\"/></joint>\n</robot>";
    one_error(src, None, 4, 1, &["`self`", "cycle"]);
}

#[test]
fn a_link_has_one_parent_and_the_robot_one_root() {
    let src = format!(
        "<robot name=\"x\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"c\"/>{LIMIT}</joint>\n<joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>{LIMIT}</joint>\n</robot>"
    );
    one_error(
        &src,
        None,
        6,
        1,
        &["link `c`", "`j1`", "`j2`", "one parent"],
    );
    let src = "<robot name=\"x\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n</robot>";
    one_error(src, None, 1, 1, &["2 root links", "`a`, `b`"]);
}

#[test]
fn duplicate_names() {
    let src = "<robot name=\"x\">\n<link name=\"a\"/>\n<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>";
    let errs = located(src, None);
    assert_eq!(errs.len(), 2, "{errs:#?}");
    assert_eq!((errs[0].0, errs[0].1), (3, 13));
    assert!(errs[0].2.contains("duplicate link name `a`; line 2"));
    assert_eq!((errs[1].0, errs[1].1), (6, 14));
    assert!(errs[1].2.contains("duplicate joint name `j`; line 5"));
}

#[test]
fn numbers_must_be_numbers_and_counted_right() {
    let src = two_links(
        "revolute",
        &format!("<origin xyz=\"0 zero 0\" rpy=\"0 0\"/>{LIMIT}"),
    );
    let errs = located(&src, None);
    assert_eq!(errs.len(), 2, "{errs:#?}");
    assert_eq!((errs[0].0, errs[0].1), (6, 18));
    assert!(
        errs[0]
            .2
            .contains("`xyz` of joint `j`: `zero` is not a number")
    );
    assert_eq!((errs[1].0, errs[1].1), (6, 31));
    assert!(errs[1].2.contains("must be three numbers, found 2"));
    let src = two_links(
        "revolute",
        r#"<limit lower="-1" upper="inf" velocity="1" effort="1"/>"#,
    );
    one_error(&src, None, 6, 28, &["`upper`", "not a finite number"]);
    let src = two_links("revolute", r#"<axis xyz="${pi} 0 0"/>"#);
    one_error(&src, None, 6, 14, &["xacro"]);
    let src = two_links("revolute", r#"<dynamics damping="1 2"/>"#);
    one_error(&src, None, 6, 22, &["must be one number, found 2"]);
}

#[test]
fn a_number_of_thousands_of_digits_is_an_error_at_its_position() {
    // Kept exact (a URDF's decimals are), it would make every derivation with it crawl.
    let long = format!("0.{}", "3".repeat(10_000));
    let src = two_links(
        "revolute",
        &format!("<origin xyz=\"0 {long} 0\" rpy=\"0 0 0\"/>{LIMIT}"),
    );
    one_error(
        &src,
        None,
        6,
        18,
        &[
            "`xyz` of joint `j`",
            "has over 1000 digits: write it with fewer",
        ],
    );
    let fine = format!("0.{}", "3".repeat(900));
    let src = two_links(
        "revolute",
        &format!("<origin xyz=\"0 {fine} 0\" rpy=\"0 0 0\"/>{LIMIT}"),
    );
    assert!(Model::parse_urdf(&src, "t.urdf", None).is_ok());
}

#[test]
fn inertial_needs_mass_and_inertia() {
    let src = "<robot name=\"x\">\n<link name=\"a\">\n  <inertial>\n    <mass/>\n    <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\"/>\n  </inertial>\n</link>\n</robot>";
    let errs = located(src, None);
    assert_eq!(errs.len(), 2, "{errs:#?}");
    assert_eq!((errs[0].0, errs[0].1), (4, 5));
    assert!(errs[0].2.contains("`<mass>` has no `value`"));
    assert_eq!((errs[1].0, errs[1].1), (5, 5));
    assert!(errs[1].2.contains("no `izz`"));
    let src = "<robot name=\"x\">\n<link name=\"a\">\n  <inertial/>\n</link>\n</robot>";
    let errs = located(src, None);
    assert_eq!(errs.len(), 2, "{errs:#?}");
    assert!(errs.iter().all(|e| (e.0, e.1) == (3, 3)));
    let src = "<robot name=\"x\">\n<link name=\"a\">\n  <inertial><mass value=\"-1\"/>\n<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\n</link>\n</robot>";
    one_error(src, None, 3, 26, &["negative mass"]);
}

#[test]
fn joints_the_chain_cannot_have() {
    let src = two_links("floating", "");
    one_error(&src, None, 4, 1, &["joint `j`", "floating"]);
    let src = two_links("planar", "");
    one_error(&src, None, 4, 1, &["joint `j`", "planar"]);
    let src = format!(
        "<robot name=\"x\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>{LIMIT}</joint>\n<joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>{LIMIT}\n  <mimic joint=\"j1\"/></joint>\n</robot>"
    );
    one_error(&src, None, 6, 1, &["joint `j2`", "`<mimic>`", "`j1`"]);
    let src = two_links("ball", "");
    one_error(&src, None, 4, 23, &["unknown joint type `ball`"]);
    let src = two_links("revolute", &format!("<axis xyz=\"0 0 0\"/>{LIMIT}"));
    one_error(&src, None, 6, 14, &["zero vector"]);
    let src = two_links(
        "revolute",
        r#"<limit lower="1" upper="-1" velocity="1" effort="1"/>"#,
    );
    one_error(&src, None, 6, 3, &["lower = 1 is above upper = -1"]);
    let src = two_links(
        "revolute",
        r#"<limit lower="-1" upper="1" velocity="-1" effort="1"/>"#,
    );
    one_error(&src, None, 6, 3, &["velocity = -1 is negative"]);
    let src = two_links("revolute", r#"<dynamics damping="-0.5"/>"#);
    one_error(&src, None, 6, 22, &["negative damping"]);
    let src = "<robot name=\"x\">\n<link name=\"a\">\n  <inertial><mass value=\"1\"/>\n    <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"-3\" iyz=\"0\" izz=\"1\"/>\n  </inertial>\n</link>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"b\"/><child link=\"a\"/></joint>\n</robot>";
    one_error(src, None, 3, 3, &["link `a`", "negative principal moment"]);
}

#[test]
fn the_tip_must_be_a_link_with_a_movable_joint_above() {
    let src = two_links("revolute", LIMIT);
    one_error(&src, Some("c"), 1, 1, &["unknown tip link `c`", "`a`, `b`"]);
    one_error(&src, Some("a"), 1, 1, &["no movable joint"]);
    let src = two_links("fixed", "");
    one_error(&src, None, 1, 1, &["no movable joint"]);
}

#[test]
fn elements_elsewhere_do_not_count() {
    // A <joint> inside <transmission> (as the xArm7's) or in another namespace is ignored.
    let src = format!(
        "<robot name=\"x\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>{LIMIT}</joint>\n<transmission name=\"t\"><joint name=\"j\"><hardwareInterface>x</hardwareInterface></joint></transmission>\n<xacro:joint name=\"j\" type=\"nonsense\"/>\n</robot>"
    );
    let m = Model::parse_urdf(&src, "t.urdf", None).unwrap().model;
    assert_eq!(m.joints.len(), 1);
}

#[test]
fn huge_deep_and_binary_input_are_errors() {
    // Too large: refused before parsing.
    let big = format!(
        "<robot name=\"x\">{}</robot>",
        " ".repeat(MAX_MODEL_FILE_BYTES)
    );
    let start = Instant::now();
    let e = errors(&big, None);
    assert!(e.0[0].message.contains("limited to"), "{e}");
    // Deeply nested: roxmltree does not recurse; the tree has no links.
    let depth = 200_000;
    let deep = format!(
        "<robot name=\"x\">{}{}</robot>",
        "<a>".repeat(depth),
        "</a>".repeat(depth)
    );
    let e = errors(&deep, None);
    assert!(e.0[0].message.contains("no `<link>`"), "{e}");
    // Too many nodes.
    let many = format!("<robot name=\"x\">{}</robot>", "<b/>".repeat(1_100_000));
    let e = errors(&many, None);
    assert!(e.0[0].message.contains("XML nodes"), "{e}");
    // Binary.
    let e = errors("<robot name=\"x\">\u{0}\u{1}</robot>", None);
    assert_eq!((e.0[0].line, e.0[0].column), (1, 17));
    assert!(start.elapsed() < Duration::from_secs(30));
}

#[test]
fn files_too_large_binary_or_utf16_are_errors() {
    let dir = std::env::temp_dir().join(format!("robot-sim-urdf-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 100 MB (sparse): refused without reading it.
    let huge = dir.join("huge.urdf");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len(100 << 20)
        .unwrap();
    let start = Instant::now();
    let e = Model::load_with(&huge, None).unwrap_err();
    assert!(e.0[0].message.contains("limited to"), "{e}");
    assert!(start.elapsed() < Duration::from_secs(5));
    let binary = dir.join("binary.urdf");
    std::fs::write(&binary, b"<robot name=\"x\">\n  \xff\xfe\x00</robot>").unwrap();
    let e = Model::load_with(&binary, None).unwrap_err();
    assert_eq!((e.0[0].line, e.0[0].column), (2, 3), "{e}");
    assert!(e.0[0].message.contains("not UTF-8"), "{e}");
    let utf16 = dir.join("utf16.urdf");
    let mut bytes = vec![0xff, 0xfe];
    for u in "<robot name=\"x\"/>".encode_utf16() {
        bytes.extend_from_slice(&u.to_le_bytes());
    }
    std::fs::write(&utf16, bytes).unwrap();
    let e = Model::load_with(&utf16, None).unwrap_err();
    assert!(e.0[0].message.contains("UTF-16"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn long_chains_and_wide_trees_take_linear_time() {
    let n = 20_000;
    let mut chain = String::from("<robot name=\"long\">\n<link name=\"l0\"/>\n");
    let mut star = chain.clone();
    for i in 1..=n {
        chain += &format!(
            "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0.1 0 0\" rpy=\"0 0 0.1\"/>{LIMIT}</joint>\n<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n",
            i - 1
        );
        star += &format!(
            "<joint name=\"j{i}\" type=\"continuous\"><parent link=\"l0\"/><child link=\"l{i}\"/></joint><link name=\"l{i}\"/>\n"
        );
    }
    chain += "</robot>";
    star += "</robot>";
    let start = Instant::now();
    let m = Model::parse_urdf(&chain, "t.urdf", None).unwrap().model;
    assert_eq!(m.joints.len(), n);
    assert!(m.to_toml().len() > chain.len() / 2);
    // Every leaf is a candidate tip; the message names the first 30.
    let e = errors(&star, None);
    assert!(
        e.0[0].message.contains("and 19970 more"),
        "{}",
        e.0[0].message
    );
    let e = errors(&star, Some("nowhere"));
    assert!(e.0[0].message.len() < 1000);
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
}

fn lumping() -> String {
    std::fs::read_to_string(format!(
        "{}/../tests/fixtures/urdf/lumping.urdf",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// Whatever comes back, every error has a position inside the text and a path.
fn well_formed(src: &str, result: &Result<robot_symbolic::model::Loaded, ModelErrors>) {
    let lines = src.split('\n').count();
    if let Err(e) = result {
        assert!(!e.0.is_empty());
        for d in &e.0 {
            assert_eq!(d.path, "t.urdf");
            assert!(d.line >= 1 && d.line <= lines, "{}", d.report());
        }
    }
    if let Ok(l) = result {
        let back = Model::parse(&l.model.to_toml(), "back.toml");
        assert_eq!(back.map(|b| b.model).as_ref(), Ok(&l.model));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let r = Model::parse_urdf(&text, "t.urdf", None);
        well_formed(&text, &r);
    }

    #[test]
    fn mutated_urdf_never_panics(
        edits in prop::collection::vec((0usize..3000, 0usize..6, prop::sample::select(vec![
            "", "<", ">", "\"", "0", "-1", "nan", " ", "<link name=\"z\"/>", "fixed", "1e400",
            "<joint name=\"q\" type=\"revolute\"><parent link=\"link2\"/><child link=\"world\"/></joint>",
        ])), 1..6),
        tip in prop::sample::select(vec![None, Some("link1"), Some("tool"), Some("world"), Some("zz")]),
    ) {
        let mut text = lumping();
        for (at, len, with) in edits {
            let mut start = at.min(text.len());
            while !text.is_char_boundary(start) { start -= 1; }
            let mut end = (start + len).min(text.len());
            while !text.is_char_boundary(end) { end -= 1; }
            text.replace_range(start..end.max(start), with);
        }
        let r = Model::parse_urdf(&text, "t.urdf", tip);
        well_formed(&text, &r);
    }
}
