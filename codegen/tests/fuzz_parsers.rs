//! Fuzzing of the three parsers (robot TOML, URDF, states JSON): mutations of valid inputs
//! must give `Ok` or an error naming a field, never a panic, a hang or a non-finite value.
//!
//! The suite runs a short seeded run of each target. The long run, by hand:
//! `DYNSIMP_FUZZ_CASES=20000 cargo test --release -p dynsimp-codegen --test fuzz_parsers -- --ignored --nocapture`
//! (`DYNSIMP_FUZZ_SEED` picks another seed).

mod common;

use common::*;
use dynsimp_codegen::robot::{parse_str, Robot};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// Tokens of the three formats, spliced into valid inputs.
const TOKENS: &[&str] = &[
    "<",
    ">",
    "/>",
    "</joint>",
    "<joint name=\"x\" type=\"revolute\">",
    "<link name=\"l\"/>",
    "<mimic joint=\"j1\"/>",
    "<origin xyz=\"1e308 0 0\"/>",
    "<axis xyz=\"0 0 0\"/>",
    "<limit lower=\"0\" upper=\"0\" velocity=\"0\"/>",
    "rpy=\"nan 0 0\"",
    "\"",
    "=",
    "-",
    "1e400",
    "1.5708",
    "[",
    "]",
    "{",
    "}",
    ",",
    "\n",
    "nan",
    "inf",
    "-0",
    "1e-320",
    "freeze = [\"j1\"]",
    "lock = { j2 = 1e300 }",
    "snap_quarter_turns = false",
    "[urdf]",
    "\"q\": [",
    "null",
    "\u{0}",
];

#[derive(Debug, Clone)]
enum Mutation {
    /// Copy `len` characters from `from` to `to` (duplicating a piece of structure).
    Splice { from: usize, to: usize, len: usize },
    /// Insert a token.
    Token { at: usize, token: usize },
    /// Remove `len` characters.
    Cut { at: usize, len: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<usize>(), 1usize..60).prop_map(|(from, to, len)| Mutation::Splice {
            from,
            to,
            len
        }),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(at, token)| Mutation::Token { at, token }),
        (any::<usize>(), 1usize..30).prop_map(|(at, len)| Mutation::Cut { at, len }),
    ]
}

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut c: Vec<char> = text.chars().collect();
    for m in mutations {
        let n = c.len() + 1;
        match *m {
            Mutation::Splice { from, to, len } => {
                let from = from % n;
                let piece: Vec<char> = c[from.min(c.len())..(from + len).min(c.len())].to_vec();
                let to = to % (c.len() + 1);
                c.splice(to..to, piece);
            }
            Mutation::Token { at, token } => {
                let at = at % n;
                c.splice(at..at, TOKENS[token].chars());
            }
            Mutation::Cut { at, len } => {
                let at = at % n;
                c.drain(at.min(c.len())..(at + len).min(c.len()));
            }
        }
    }
    c.into_iter().collect()
}

/// A loaded robot holds only finite values; an error names a field and a reason.
fn check(result: Result<Robot, dynsimp_codegen::robot::RobotError>) -> Result<(), TestCaseError> {
    match result {
        Ok(r) => {
            let finite = r.gravity.iter().all(|x| x.is_finite())
                && r.workspace
                    .position
                    .iter()
                    .all(|x| x.lo.is_finite() && x.hi.is_finite())
                && r.workspace
                    .velocity
                    .iter()
                    .all(|x| x.lo.is_finite() && x.hi.is_finite());
            prop_assert!(finite, "non-finite values in {r:?}");
        }
        Err(e) => prop_assert!(!e.field.is_empty() && !e.reason.is_empty(), "{e:?}"),
    }
    Ok(())
}

fn urdf_fixture() -> (String, String) {
    let dir = robot_file("");
    let urdf = std::fs::read_to_string(dir.join("ur5.urdf")).unwrap();
    let toml = std::fs::read_to_string(dir.join("ur5.toml")).unwrap();
    (urdf, toml)
}

fn runner(cases: u32, seed: u64) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
}

fn fuzz_urdf(cases: u32, seed: u64) {
    let (urdf, toml) = urdf_fixture();
    let dir = scratch(&format!("fuzz-urdf-{seed}"));
    let toml_path = dir.join("ur5.toml");
    let urdf_path = dir.join("ur5.urdf");
    let strategy = proptest::collection::vec(mutation(), 1..8);
    runner(cases, seed)
        .run(&strategy, |m| {
            std::fs::write(&urdf_path, mutate(&urdf, &m)).unwrap();
            check(parse_str(&toml, &toml_path))
        })
        .unwrap();
}

fn fuzz_robot_toml(cases: u32, seed: u64) {
    let (_, toml) = urdf_fixture();
    let dh = std::fs::read_to_string(robot_file("puma560.toml")).unwrap();
    let dir = scratch(&format!("fuzz-toml-{seed}"));
    let (urdf, _) = urdf_fixture();
    std::fs::write(dir.join("ur5.urdf"), urdf).unwrap();
    let path = dir.join("robot.toml");
    let strategy = (any::<bool>(), proptest::collection::vec(mutation(), 1..8));
    runner(cases, seed)
        .run(&strategy, |(urdf_robot, m)| {
            let text = mutate(if urdf_robot { &toml } else { &dh }, &m);
            check(parse_str(&text, &path))
        })
        .unwrap();
}

fn fuzz_states(cases: u32, seed: u64) {
    let dir = scratch(&format!("fuzz-states-{seed}"));
    let states = dir.join("states.json");
    let robot = write(
        &dir,
        "one.toml",
        "name = \"one\"\nangle_unit = \"rad\"\nlength_unit = \"m\"\ngravity = [0, 0, -9.81]\n\
         [[frames]]\nname = \"1\"\ntype = \"revolute\"\n\
         [workspace]\nposition = [[-1, 1]]\nvelocity = [1]\nacceleration = [1]\n\
         [[links]]\nmass = 1.0\ncom = [0.1, 0, 0]\ninertia_com = { xx = 0.01, yy = 0.01, zz = 0.01 }\n",
    );
    let valid = r#"[{"q": [0.5], "qd": [1.0], "qdd": [-2.0]}, {"q": [1e300]}]"#;
    let strategy = proptest::collection::vec(mutation(), 1..6);
    runner(cases, seed)
        .run(&strategy, |m| {
            std::fs::write(&states, mutate(valid, &m)).unwrap();
            let o = dynsimp(&["eval", s(&robot), "--states", s(&states)]);
            let err = stderr(&o);
            prop_assert!(!err.contains("panicked"), "{err}");
            match o.status.code() {
                Some(0) => {
                    let out = stdout(&o);
                    prop_assert!(!out.contains("null") && !out.contains("NaN"), "{out}");
                }
                Some(1) => prop_assert!(err.starts_with("error: "), "{err}"),
                other => prop_assert!(false, "exit {other:?}: {err}"),
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn urdf_mutations_never_panic() {
    fuzz_urdf(200, 18);
}

#[test]
fn robot_toml_mutations_never_panic() {
    fuzz_robot_toml(300, 18);
}

#[test]
fn states_json_mutations_never_panic() {
    fuzz_states(24, 18);
}

/// The long run (see the module documentation).
#[test]
#[ignore]
fn long_fuzz_run() {
    let cases: u32 = std::env::var("DYNSIMP_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let seed: u64 = std::env::var("DYNSIMP_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2026);
    let time = |name: &str, f: &dyn Fn()| {
        let start = std::time::Instant::now();
        f();
        println!(
            "{name}: {cases} cases in {:.1} s",
            start.elapsed().as_secs_f64()
        );
    };
    time("urdf", &|| fuzz_urdf(cases, seed));
    time("robot toml", &|| fuzz_robot_toml(cases, seed));
    // through the binary, so 1/20 of the cases
    let start = std::time::Instant::now();
    fuzz_states(cases / 20, seed);
    println!(
        "states json: {} cases in {:.1} s",
        cases / 20,
        start.elapsed().as_secs_f64()
    );
}
