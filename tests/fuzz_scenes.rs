//! Fuzzing of the scene loader: the shipped scenes (`scenes/*.ron`) and the seeds in
//! `tests/fuzz_corpus/` (the DESIGN.md example among them), read at run time, are mutated by
//! byte flips, insertions, deletions, truncation, splices of other scenes, extreme numbers,
//! swapped identifiers and deep nesting, then loaded with [`followbot::scene::load_bytes`].
//!
//! What is asserted, for every input:
//! - loading does not panic (checked with `catch_unwind`);
//! - an `Err` is a scene error (`Parse`, `Invalid` or `Limit`), never anything else;
//! - its message is non-empty and starts with the file's name and a colon;
//! - a `Parse` error carries a `line:col` inside the text (line at most the text's line
//!   count + 1, both from 1), and the message starts with `fuzz.ron:LINE:COL: `;
//! - an `Invalid` or `Limit` error names a field path (`robot.start`, `obstacles[3].size[1]`:
//!   identifiers, `.`, and `[index]`) and a non-empty message, and the rendered message holds
//!   the field; when it carries a `line:col`, that lies inside the text too.
//!
//! Cases per property: `PROPTEST_CASES` (default 256). `FUZZ_STATS=1` prints how many inputs
//! ended in each outcome.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use followbot::Error;
use followbot::error::Location;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, TestRunner};

/// The name every fuzzed input is loaded under.
const NAME: &str = "fuzz.ron";

/// Reads the seeds: every shipped scene and every file in `tests/fuzz_corpus/`.
fn corpus() -> Vec<(PathBuf, Vec<u8>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut v = Vec::new();
    for dir in ["scenes", "tests/fuzz_corpus"] {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap_or_else(|e| panic!("{dir}: {e}"))
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "ron"))
            .collect();
        paths.sort();
        for p in paths {
            let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            v.push((p, bytes));
        }
    }
    v
}

/// Numbers that probe the validator's ranges and the parser's number handling.
const EXTREME_NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e309",
    "-0",
    "-0.0",
    "0",
    "0.0",
    "NaN",
    "-NaN",
    "inf",
    "-inf",
    "+inf",
    "1e-320",
    "5e-324",
    "-1",
    "1",
    "4096",
    "4097",
    "10001",
    "100001",
    "4294967295",
    "4294967296",
    "18446744073709551615",
    "18446744073709551616",
    "-9223372036854775809",
    "340282366920938463463374607431768211456",
    "99999999999999999999999999999999999999999999999999",
    "0x7fffffff",
    "0b101",
    "0o777",
    "1_000",
    "1.",
    ".5",
    "--1",
    "1e",
    "1e+",
    "0.016666667",
    "604801",
];

/// Tokens inserted or swapped in: the schema's own words, RON syntax, and odd text.
const TOKENS: &[&str] = &[
    "name",
    "sim",
    "dt",
    "duration",
    "seed",
    "control_hz",
    "world",
    "floor",
    "size",
    "color",
    "obstacles",
    "Box",
    "Cylinder",
    "Wall",
    "center",
    "yaw_deg",
    "radius",
    "height",
    "from",
    "to",
    "thickness",
    "robot",
    "start",
    "x",
    "y",
    "wheel_radius",
    "track",
    "body_size",
    "mass",
    "max_wheel_speed",
    "motor_gain",
    "human",
    "speed",
    "motion",
    "Path",
    "Stand",
    "RandomWalk",
    "pause",
    "turn_every",
    "max_turn_deg",
    "avoid_distance",
    "controller",
    "Follower",
    "Script",
    "v",
    "w",
    "laser",
    "mount",
    "z",
    "pitch_deg",
    "fov_deg",
    "steps",
    "range_min",
    "range_max",
    "rate_hz",
    "noise_std",
    "dropout",
    "camera",
    "width",
    "hfov_deg",
    "near",
    "far",
    "overview",
    "mode",
    "Top",
    "Fixed",
    "Chase",
    "eye",
    "target",
    "distance",
    "draw_paths",
    "vision",
    "r_min",
    "g_max",
    "b_max",
    "min_blob_pixels",
    "source",
    "Camera",
    "Oracle",
    "follower",
    "follow_distance",
    "obstacle_range",
    "expect",
    "must_enter",
    "final_distance",
    "Some",
    "None",
    "true",
    "false",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ":",
    "\"",
    "'",
    "//",
    "/*",
    "*/",
    "#![enable(implicit_some)]",
    "r#\"",
    "\"#",
    "\\",
    "\\u{1F600}",
    "\u{feff}",
    "\0",
    "é",
    "\u{10FFFF}",
    "\r\n",
    "\t",
    "b\"x\"",
    "'c'",
    "()",
    "[]",
    "{}",
    "Some(",
    "..",
];

/// One edit of a scene's bytes. Positions are fractions of the current length.
#[derive(Debug, Clone)]
enum Mutation {
    /// Flip one bit.
    Flip(Index, u8),
    /// Insert raw bytes.
    InsertBytes(Index, Vec<u8>),
    /// Insert one of [`TOKENS`].
    InsertToken(Index, Index),
    /// Delete a run of bytes.
    Delete(Index, usize),
    /// Cut the text here.
    Truncate(Index),
    /// Copy a piece of another seed in here.
    Splice(Index, Index, Index, usize),
    /// Replace the n-th number of the text with one of [`EXTREME_NUMBERS`].
    Number(Index, Index),
    /// Replace the n-th identifier of the text with one of [`TOKENS`].
    Ident(Index, Index),
    /// Insert `depth` opening brackets of one kind, closed again or not.
    Nest(Index, usize, u8, bool),
    /// Repeat a run of bytes a number of times.
    Repeat(Index, usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<Index>(), 0u8..8).prop_map(|(i, b)| Mutation::Flip(i, b)),
        2 => (any::<Index>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(i, b)| Mutation::InsertBytes(i, b)),
        3 => (any::<Index>(), any::<Index>()).prop_map(|(i, t)| Mutation::InsertToken(i, t)),
        2 => (any::<Index>(), 1usize..64).prop_map(|(i, n)| Mutation::Delete(i, n)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
        2 => (any::<Index>(), any::<Index>(), any::<Index>(), 1usize..400)
            .prop_map(|(i, s, f, n)| Mutation::Splice(i, s, f, n)),
        6 => (any::<Index>(), any::<Index>()).prop_map(|(n, v)| Mutation::Number(n, v)),
        3 => (any::<Index>(), any::<Index>()).prop_map(|(n, t)| Mutation::Ident(n, t)),
        1 => (any::<Index>(), prop_oneof![1usize..80, 60usize..70, 100usize..3000], 0u8..4, any::<bool>())
            .prop_map(|(i, d, k, c)| Mutation::Nest(i, d, k, c)),
        1 => (any::<Index>(), 1usize..40, 2usize..200)
            .prop_map(|(i, n, t)| Mutation::Repeat(i, n, t)),
    ]
}

/// Byte ranges of the maximal runs of bytes for which `class` holds.
fn runs(text: &[u8], class: impl Fn(u8) -> bool) -> Vec<(usize, usize)> {
    let mut v = Vec::new();
    let mut i = 0;
    while i < text.len() {
        if class(text[i]) {
            let s = i;
            while i < text.len() && class(text[i]) {
                i += 1;
            }
            v.push((s, i));
        } else {
            i += 1;
        }
    }
    v
}

/// Numbers: runs of digits with sign, point and exponent; identifiers: runs of word bytes
/// that start with a letter.
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    runs(text, |b| b.is_ascii_digit() || b"+-.eE_".contains(&b))
        .into_iter()
        .filter(|&(s, e)| text[s..e].iter().any(u8::is_ascii_digit))
        .collect()
}

fn idents(text: &[u8]) -> Vec<(usize, usize)> {
    runs(text, |b| b.is_ascii_alphanumeric() || b == b'_')
        .into_iter()
        .filter(|&(s, _)| text[s].is_ascii_alphabetic())
        .collect()
}

fn replace(text: &mut Vec<u8>, (s, e): (usize, usize), with: &[u8]) {
    text.splice(s..e, with.iter().copied());
}

fn apply(text: &mut Vec<u8>, m: &Mutation, seeds: &[(PathBuf, Vec<u8>)]) {
    let at = |i: &Index, len: usize| i.index(len + 1);
    match m {
        Mutation::Flip(i, bit) => {
            if !text.is_empty() {
                let p = i.index(text.len());
                text[p] ^= 1 << bit;
            }
        }
        Mutation::InsertBytes(i, b) => {
            let p = at(i, text.len());
            text.splice(p..p, b.iter().copied());
        }
        Mutation::InsertToken(i, t) => {
            let p = at(i, text.len());
            text.splice(p..p, t.get(TOKENS).bytes());
        }
        Mutation::Delete(i, n) => {
            let p = at(i, text.len());
            let e = (p + n).min(text.len());
            text.drain(p..e);
        }
        Mutation::Truncate(i) => {
            let p = at(i, text.len());
            text.truncate(p);
        }
        Mutation::Splice(i, s, f, n) => {
            let src = &s.get(seeds).1;
            let from = f.index(src.len().max(1)).min(src.len());
            let piece = &src[from..(from + n).min(src.len())];
            let p = at(i, text.len());
            text.splice(p..p, piece.iter().copied());
        }
        Mutation::Number(n, v) => {
            let nums = numbers(text);
            if !nums.is_empty() {
                replace(text, *n.get(&nums), v.get(EXTREME_NUMBERS).as_bytes());
            }
        }
        Mutation::Ident(n, t) => {
            let ids = idents(text);
            if !ids.is_empty() {
                replace(text, *n.get(&ids), t.get(TOKENS).as_bytes());
            }
        }
        Mutation::Nest(i, depth, kind, close) => {
            let (open, shut): (&[u8], &[u8]) = match kind {
                0 => (b"(", b")"),
                1 => (b"[", b"]"),
                2 => (b"Some(", b")"),
                _ => (b"(a:", b")"),
            };
            let mut piece = open.repeat(*depth);
            if *close {
                piece.extend(shut.repeat(*depth));
            }
            let p = at(i, text.len());
            text.splice(p..p, piece);
        }
        Mutation::Repeat(i, n, times) => {
            if !text.is_empty() {
                let s = i.index(text.len());
                let e = (s + n).min(text.len());
                let piece = text[s..e].repeat(*times);
                text.splice(e..e, piece);
            }
        }
    }
}

fn check_loc(loc: Location, bytes: &[u8], what: &str) -> Result<(), String> {
    let lines = 1 + bytes.iter().filter(|&&b| b == b'\n').count();
    if loc.line == 0 || loc.col == 0 || loc.line > lines + 1 {
        return Err(format!(
            "{what}: location {loc} outside the text ({lines} lines)"
        ));
    }
    Ok(())
}

/// True for `ident`, `ident[3]`, `a.b[2].c[0]`, and the loader's `file size`.
fn is_field_path(f: &str) -> bool {
    if f == "file size" {
        return true;
    }
    !f.is_empty()
        && f.split('.').all(|part| {
            let (name, rest) = part.split_at(part.find('[').unwrap_or(part.len()));
            let name_ok = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            let mut rest = rest;
            while let Some(r) = rest.strip_prefix('[') {
                let Some(close) = r.find(']') else {
                    return false;
                };
                if close == 0 || !r[..close].chars().all(|c| c.is_ascii_digit()) {
                    return false;
                }
                rest = &r[close + 1..];
            }
            name_ok && rest.is_empty()
        })
}

/// Outcome counters, for `FUZZ_STATS` and for checking that the fuzzer reaches every stage.
#[derive(Default)]
struct Stats {
    ok: AtomicUsize,
    parse: AtomicUsize,
    invalid: AtomicUsize,
    limit: AtomicUsize,
}

/// Loads `bytes` as [`NAME`], asserting the contract in the module docs. `Err` describes
/// the breach.
fn check(bytes: &[u8], stats: &Stats) -> Result<(), String> {
    check_with(bytes, NAME, stats, || {
        followbot::scene::load_bytes(bytes, Path::new(NAME))
    })
}

/// Runs `load` on `bytes` (the file named `name`), asserting the contract in the module docs.
fn check_with(
    bytes: &[u8],
    name: &str,
    stats: &Stats,
    load: impl FnOnce() -> followbot::Result<followbot::scene::SceneDef>,
) -> Result<(), String> {
    let result = catch_unwind(AssertUnwindSafe(load)).map_err(|p| {
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        format!("panicked: {msg}")
    })?;
    let err = match result {
        Ok(scene) => {
            stats.ok.fetch_add(1, Ordering::Relaxed);
            // What the simulator derives from a valid scene must not panic either.
            let _ = scene.total_steps();
            for hz in [
                scene.sim.control_hz,
                scene.laser.rate_hz,
                scene.camera.rate_hz,
            ] {
                let _ = scene.steps_per(hz);
            }
            return Ok(());
        }
        Err(e) => e,
    };
    let msg = err.to_string();
    if !msg.starts_with(&format!("{name}:")) || msg.len() <= name.len() + 2 {
        return Err(format!(
            "message does not start with the file name: {msg:?}"
        ));
    }
    match &err {
        Error::Parse { loc, message, .. } => {
            stats.parse.fetch_add(1, Ordering::Relaxed);
            check_loc(*loc, bytes, &msg)?;
            if message.trim().is_empty() {
                return Err(format!("empty parse message: {msg:?}"));
            }
            if !msg.starts_with(&format!("{name}:{loc}: ")) {
                return Err(format!("message lacks its line:col: {msg:?}"));
            }
        }
        Error::Invalid {
            loc,
            field,
            message,
            ..
        }
        | Error::Limit {
            loc,
            field,
            message,
            ..
        } => {
            if matches!(err, Error::Limit { .. }) {
                stats.limit.fetch_add(1, Ordering::Relaxed);
            } else {
                stats.invalid.fetch_add(1, Ordering::Relaxed);
            }
            if !is_field_path(field) {
                return Err(format!("not a field path {field:?}: {msg:?}"));
            }
            if message.trim().is_empty() || !msg.contains(field.as_str()) {
                return Err(format!("message lacks the field or a text: {msg:?}"));
            }
            if let Some(l) = loc {
                check_loc(*l, bytes, &msg)?;
                if !msg.starts_with(&format!("{name}:{l}: {field}")) {
                    return Err(format!("message lacks its line:col: {msg:?}"));
                }
            }
        }
        other => return Err(format!("not a scene error: {other:?}")),
    }
    Ok(())
}

/// The configuration: proptest's default, which reads `PROPTEST_CASES` (256 when unset).
fn config() -> Config {
    Config {
        failure_persistence: None,
        ..Config::default()
    }
}

fn report(name: &str, stats: &Stats, cases: u32) {
    if std::env::var_os("FUZZ_STATS").is_some() {
        eprintln!(
            "{name}: {cases} cases: ok {}, parse {}, invalid {}, limit {}",
            stats.ok.load(Ordering::Relaxed),
            stats.parse.load(Ordering::Relaxed),
            stats.invalid.load(Ordering::Relaxed),
            stats.limit.load(Ordering::Relaxed),
        );
    }
}

/// Runs `strategy` for the configured number of cases, checking each input.
fn fuzz(name: &str, strategy: impl Strategy<Value = Vec<u8>>) -> Stats {
    let stats = Stats::default();
    let cfg = config();
    let cases = cfg.cases;
    let mut runner = TestRunner::new(cfg);
    let result = runner.run(&strategy, |bytes| {
        check(&bytes, &stats).map_err(|e| {
            TestCaseError::fail(format!(
                "{e}\ninput ({} bytes): {:?}",
                bytes.len(),
                String::from_utf8_lossy(&bytes)
            ))
        })
    });
    report(name, &stats, cases);
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    stats
}

/// A seed with 1 to 8 mutations applied.
fn mutated(seeds: Vec<(PathBuf, Vec<u8>)>) -> impl Strategy<Value = Vec<u8>> {
    let n = seeds.len();
    (0..n, prop::collection::vec(mutation(), 1..8)).prop_map(move |(s, ms)| {
        let mut text = seeds[s].1.clone();
        for m in &ms {
            apply(&mut text, m, &seeds);
        }
        text
    })
}

#[test]
fn every_seed_loads_unmutated() {
    let seeds = corpus();
    assert!(seeds.len() >= 3, "seeds: {}", seeds.len());
    for (p, bytes) in &seeds {
        followbot::scene::load_bytes(bytes, p).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn mutated_scenes_never_panic_and_errors_are_located() {
    let stats = fuzz("mutated", mutated(corpus()));
    // The mutations must reach the parser's errors, the validator's and valid scenes, or
    // this fuzzes only one stage.
    let cases = config().cases as usize;
    if cases >= 256 {
        for (what, n) in [
            ("ok", &stats.ok),
            ("parse", &stats.parse),
            ("invalid", &stats.invalid),
        ] {
            assert!(n.load(Ordering::Relaxed) > 0, "no input ended {what}");
        }
    }
}

/// Only numbers change: the text stays valid RON, so this drives the validator.
#[test]
fn extreme_numbers_give_located_range_errors() {
    let seeds = corpus();
    let n = seeds.len();
    let strategy = (
        0..n,
        prop::collection::vec((any::<Index>(), any::<Index>()), 1..4),
    )
        .prop_map(move |(s, edits)| {
            let mut text = seeds[s].1.clone();
            for (k, v) in &edits {
                apply(&mut text, &Mutation::Number(*k, *v), &seeds);
            }
            text
        });
    let stats = fuzz("numbers", strategy);
    if config().cases >= 256 {
        assert!(stats.invalid.load(Ordering::Relaxed) > 0);
    }
}

/// Arbitrary bytes, and arbitrary text made of the schema's tokens.
#[test]
fn random_bytes_and_token_soup_never_panic() {
    fuzz("bytes", prop::collection::vec(any::<u8>(), 0..512));
    let soup = prop::collection::vec(
        prop_oneof![
            any::<Index>().prop_map(|i| i.get(TOKENS).to_string()),
            any::<Index>().prop_map(|i| i.get(EXTREME_NUMBERS).to_string()),
            Just(" ".to_string()),
        ],
        0..200,
    )
    .prop_map(|ts| ts.concat().into_bytes());
    fuzz("soup", soup);
}

/// Loads `bytes` both from memory and from a file, on a thread with a small stack (so that
/// deep nesting that escaped the parser's recursion limit would overflow it and abort the
/// test), and demands a located scene error from each. Returns the error message.
fn expect_located_error(label: &str, bytes: &[u8]) -> String {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("nasty.ron");
    std::fs::write(&file, bytes).expect("write");
    let owned = bytes.to_vec();
    let label = label.to_string();
    let what = label.clone();
    std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(move || {
            let stats = Stats::default();
            check(&owned, &stats).unwrap_or_else(|e| panic!("{label} (memory): {e}"));
            let name = file.display().to_string();
            check_with(&owned, &name, &stats, || followbot::scene::load_file(&file))
                .unwrap_or_else(|e| panic!("{label} (file): {e}"));
            assert_eq!(stats.ok.load(Ordering::Relaxed), 0, "{label} loaded");
            followbot::scene::load_bytes(&owned, Path::new(NAME))
                .expect_err(&label)
                .to_string()
        })
        .expect("spawn")
        .join()
        .unwrap_or_else(|_| panic!("{what}: the check panicked"))
}

/// Every file in `tests/fuzz_regressions/`: inputs that once broke the loader, and a seed
/// corpus of nasty ones (empty, a lone `(`, 10000-deep nesting, BOMs, NUL bytes, bad UTF-8).
#[test]
fn regressions_give_located_errors() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("tests/fuzz_regressions") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "ron") {
            let bytes = std::fs::read(&p).expect("read");
            expect_located_error(&p.display().to_string(), &bytes);
            n += 1;
        }
    }
    assert!(n >= 10, "{n} regression files");
}

/// Nasty inputs too big to keep as files.
#[test]
fn huge_and_deep_inputs_give_located_errors() {
    let mb = "x".repeat(1 << 20);
    let e = expect_located_error("1 MB name", format!("(name: \"{mb}\")").as_bytes());
    assert!(
        e.contains("name exceeds the limit: 1048576 bytes, at most 255"),
        "{}",
        &e[..e.len().min(200)]
    );
    expect_located_error(
        "1 MB unterminated string",
        format!("(name: \"{mb}").as_bytes(),
    );
    expect_located_error("1 MB identifier", format!("({mb}: 1)").as_bytes());
    for (open, close) in [
        ("(", ")"),
        ("[", "]"),
        ("Some(", ")"),
        ("{", "}"),
        ("(a:", ")"),
    ] {
        for depth in [65, 10_000, 100_000] {
            for (before, after) in [
                ("", ""),
                ("(name: \"d\", obstacles: ", ")"),
                ("(name: \"d\", human: (motion: Path(", ")))"),
                ("(name: \"d\", expect: (final_distance: ", "))"),
            ] {
                let text = format!(
                    "{before}{}{}{after}",
                    open.repeat(depth),
                    close.repeat(depth)
                );
                let e = expect_located_error(&format!("{before}{open} x {depth}"), text.as_bytes());
                assert!(e.starts_with("fuzz.ron:1:"), "{e}");
            }
        }
    }
}

#[test]
fn field_path_grammar() {
    for ok in [
        "name",
        "robot.start",
        "obstacles[3]",
        "a.b[2].c[0]",
        "x[0][1]",
    ] {
        assert!(is_field_path(ok), "{ok}");
    }
    for bad in ["", ".", "a.", "3a", "a[]", "a[x]", "a b", "a[1"] {
        assert!(!is_field_path(bad), "{bad}");
    }
}
