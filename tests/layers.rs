//! The layers hold: every `src/**/*.rs` file (but `main.rs`) imports only from its own layer
//! or below, and no two files of one module import each other.
//!
//! The layers, bottom up (ARCHITECTURE.md draws them):
//!
//! | layer | modules | |
//! |---|---|---|
//! | 0 | `geom`, `types`, `error` | plain data and geometry |
//! | 1 | `scene` | the scene model |
//! | 2 | `world` | the physics world |
//! | 3 | `sensors`, `vision`, `control` | apart: none of the three imports another |
//! | 4 | `render` | |
//! | 5 | `output` | |
//! | 6 | `sim` | |
//! | 7 | `app`, `bench`, `suite`, `cli` | the application |
//!
//! An import is any path that starts `crate::` (grouped ones, `use crate::{a, b::c}`, count
//! each member) or climbs with `super::`, in code (comments and string literals are blanked
//! first), test modules included. `crate::Error` and the like are resolved through the
//! re-exports of `lib.rs`. A module missing from the table fails the test: place it first.
//!
//! A file loop is two files of one top module each importing the other; a file and the module
//! file that holds it (`world/mod.rs` and `world/build.rs`, `output/plot.rs` and
//! `output/plot/layout.rs`) are one module and not a loop.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Layer of each top module, and whether the modules of that layer must not import one
/// another.
const LAYERS: &[(&str, u32)] = &[
    ("geom", 0),
    ("types", 0),
    ("error", 0),
    ("scene", 1),
    ("world", 2),
    ("sensors", 3),
    ("vision", 3),
    ("control", 3),
    ("render", 4),
    ("output", 5),
    ("sim", 6),
    ("app", 7),
    ("bench", 7),
    ("suite", 7),
    ("cli", 7),
];

/// Layers whose modules stand apart: sensors, vision and control each see only the layers
/// below them.
const APART: &[u32] = &[3];

/// Known violations that are not fixed yet, each (file, imported top module). Every entry is
/// the second half of issue 13 (the lead's): `render/at_pose.rs` (one frame at a pose, a
/// command) writes its PNG and JSON with output's atomic files and moves to the application
/// layer, `src/app/`. Empty this list as they go; an entry that no longer matches fails the
/// test, so the list cannot go stale.
const ALLOWED: &[(&str, &str)] = &[("src/render/at_pose.rs", "output")];

/// One import found in a file.
#[derive(Debug, Clone, PartialEq)]
struct Import {
    /// 1-based line.
    line: usize,
    /// The absolute module path it names, from the crate root (`["output", "verdict"]`).
    path: Vec<String>,
}

/// A source file: its path (as written in reports), its module path and its text.
struct Source {
    file: String,
    module: Vec<String>,
    text: String,
}

fn layer_of(module: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, l)| *l)
}

/// Blanks comments, string literals and character literals (keeping every newline and the
/// length of the text), so that only code is searched.
fn code_only(text: &str) -> Vec<u8> {
    let b = text.as_bytes();
    let mut out = b.to_vec();
    let blank = |out: &mut Vec<u8>, from: usize, to: usize| {
        for c in &mut out[from..to.min(b.len())] {
            if *c != b'\n' {
                *c = b' ';
            }
        }
    };
    let mut i = 0;
    while i < b.len() {
        let ident_before = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if b[i..].starts_with(b"//") {
            let end = b[i..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(b.len(), |n| i + n);
            blank(&mut out, i, end);
            i = end;
        } else if b[i..].starts_with(b"/*") {
            // Block comments nest in Rust.
            let (mut depth, mut j) = (0usize, i);
            while j < b.len() {
                if b[j..].starts_with(b"/*") {
                    depth += 1;
                    j += 2;
                } else if b[j..].starts_with(b"*/") {
                    depth -= 1;
                    j += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            blank(&mut out, i, j);
            i = j;
        } else if !ident_before && (b[i] == b'r' || b[i] == b'b') && raw_string_at(b, i).is_some() {
            let end = raw_string_at(b, i).unwrap_or(b.len());
            blank(&mut out, i, end);
            i = end;
        } else if b[i] == b'"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'"' {
                j += if b[j] == b'\\' { 2 } else { 1 };
            }
            blank(&mut out, i, j + 1);
            i = j + 1;
        } else if b[i] == b'\'' {
            // A character literal ('x', '\n', '\u{..}') or a lifetime ('a): only the first is
            // blanked.
            if b.get(i + 1) == Some(&b'\\') {
                let end = b[i + 2..]
                    .iter()
                    .position(|&c| c == b'\'')
                    .map_or(b.len(), |n| i + 2 + n + 1);
                blank(&mut out, i, end);
                i = end;
            } else if b.get(i + 2) == Some(&b'\'') {
                blank(&mut out, i, i + 3);
                i += 3;
            } else {
                i += 1;
            }
        } else {
            i += 1;
        }
    }
    out
}

/// The end (exclusive) of a raw string literal (`r"…"`, `r#"…"#`, `br"…"`) starting at `i`.
fn raw_string_at(b: &[u8], i: usize) -> Option<usize> {
    let mut j = i;
    if b[j] == b'b' {
        j += 1;
    }
    if b.get(j) != Some(&b'r') {
        return None;
    }
    j += 1;
    let hashes = b[j..].iter().take_while(|&&c| c == b'#').count();
    j += hashes;
    if b.get(j) != Some(&b'"') {
        return None;
    }
    let mut close = vec![b'"'];
    close.extend(std::iter::repeat_n(b'#', hashes));
    let rest = &b[j + 1..];
    let n = rest
        .windows(close.len())
        .position(|w| w == close.as_slice())?;
    Some(j + 1 + n + close.len())
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// Skips whitespace from `i`.
fn skip_ws(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// The identifier at `i` (after whitespace) and the index after it.
fn ident_at(b: &[u8], i: usize) -> Option<(String, usize)> {
    let i = skip_ws(b, i);
    let n = b[i..].iter().take_while(|&&c| is_ident(c)).count();
    (n > 0).then(|| (String::from_utf8_lossy(&b[i..i + n]).into_owned(), i + n))
}

/// `::` at `i` (after whitespace): the index after it.
fn colons_at(b: &[u8], i: usize) -> Option<usize> {
    let i = skip_ws(b, i);
    b[i..].starts_with(b"::").then_some(i + 2)
}

/// Reads a path's segments after a `crate::` or `super::` at `i`: one path, or each member of a
/// brace group (nested groups give each of their members). `*` ends a path. Each path comes
/// with the index where its last group member starts (for the line it is reported at).
fn paths_at(b: &[u8], i: usize) -> Vec<(Vec<String>, usize)> {
    let i = skip_ws(b, i);
    if b.get(i) == Some(&b'{') {
        let mut out = Vec::new();
        let mut j = i + 1;
        loop {
            let k = skip_ws(b, j);
            match b.get(k) {
                None | Some(b'}') => break,
                Some(b',') => j = k + 1,
                _ => {
                    // One member: a path, possibly ending in its own group; take it whole.
                    let (member, end) = member_at(b, k);
                    out.extend(member);
                    if end <= k {
                        break;
                    }
                    j = end;
                }
            }
        }
        out
    } else {
        member_at(b, i).0
    }
}

/// One path (`a::b::C`, `a::{b, c}`, `self`, `*`) at `i`: its paths and the index after it.
fn member_at(b: &[u8], i: usize) -> (Vec<(Vec<String>, usize)>, usize) {
    let mut segs = Vec::new();
    let mut j = skip_ws(b, i);
    let start = j;
    loop {
        if b.get(j) == Some(&b'*') {
            return (vec![(segs, start)], j + 1);
        }
        if b.get(j) == Some(&b'{') {
            let group_end = matching_brace(b, j);
            let inner = paths_at(b, j);
            let out = inner
                .into_iter()
                .map(|(p, at)| (segs.iter().cloned().chain(p).collect(), at))
                .collect();
            return (out, group_end);
        }
        let Some((seg, after)) = ident_at(b, j) else {
            return (vec![(segs, start)], j);
        };
        if seg != "self" {
            segs.push(seg);
        }
        match colons_at(b, after) {
            Some(k) => j = skip_ws(b, k),
            None => return (vec![(segs, start)], after),
        }
    }
}

/// The index after the `}` closing the `{` at `i`.
fn matching_brace(b: &[u8], i: usize) -> usize {
    let mut depth = 0usize;
    for (k, &c) in b.iter().enumerate().skip(i) {
        match c {
            b'{' => depth += 1,
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    return k + 1;
                }
            }
            _ => {}
        }
    }
    b.len()
}

/// Every inline module (`mod name { … }`): where its braces open and close, and its name.
fn inline_modules(b: &[u8]) -> Vec<(usize, usize, String)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i + 3 < b.len() {
        let boundary = i == 0 || !is_ident(b[i - 1]);
        if boundary
            && b[i..].starts_with(b"mod")
            && !is_ident(b[i + 3])
            && let Some((name, after)) = ident_at(b, i + 3)
        {
            let k = skip_ws(b, after);
            if b.get(k) == Some(&b'{') {
                out.push((k, matching_brace(b, k), name));
            }
        }
        i += 1;
    }
    out
}

/// Every import of a file whose module path is `module`, from its text. `lib_names` maps the
/// crate root's re-exported names (`Error`, `Result`) to the module they come from.
fn imports(module: &[String], text: &str, lib_names: &BTreeMap<String, String>) -> Vec<Import> {
    let b = code_only(text);
    let inline = inline_modules(&b);
    let line_of = |i: usize| 1 + b[..i].iter().filter(|&&c| c == b'\n').count();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        // A word that starts here (not `$crate`, not the middle of a path or a name).
        let boundary = i == 0 || !(is_ident(b[i - 1]) || b[i - 1] == b'$' || b[i - 1] == b':');
        let n = b[i..].iter().take_while(|&&c| is_ident(c)).count();
        if !boundary || n == 0 {
            i += 1;
            continue;
        }
        let (w, after) = (&b[i..i + n], i + n);
        if w != b"crate" && w != b"super" {
            i = after;
            continue;
        }
        let Some(mut j) = colons_at(&b, after) else {
            i = after;
            continue;
        };
        let mut base: Vec<String> = Vec::new();
        if w == b"super" {
            // This position's module: the file's, then any inline modules around it.
            base = module.to_vec();
            base.extend(
                inline
                    .iter()
                    .filter(|(open, close, _)| *open < i && i < *close)
                    .map(|(_, _, n)| n.clone()),
            );
            let mut ups = 1;
            while let Some((_, e)) = ident_at(&b, j).filter(|(s, _)| s == "super") {
                match colons_at(&b, e) {
                    Some(k) => {
                        ups += 1;
                        j = k;
                    }
                    None => break,
                }
            }
            base.truncate(base.len().saturating_sub(ups));
        }
        for (p, at) in paths_at(&b, j) {
            let mut path: Vec<String> = base.iter().cloned().chain(p).collect();
            if let Some(m) = path.first().and_then(|f| lib_names.get(f)) {
                path = vec![m.clone()];
            }
            out.push(Import {
                line: line_of(at),
                path,
            });
        }
        i = j;
    }
    out
}

/// The crate root's `pub use m::{A, B}` / `pub use m::A`: each name with its module.
fn lib_reexports(lib: &str) -> BTreeMap<String, String> {
    let b = code_only(lib);
    let text = String::from_utf8_lossy(&b);
    let mut out = BTreeMap::new();
    for stmt in text.split(';') {
        let s = stmt.trim();
        let Some(rest) = s.strip_prefix("pub use ") else {
            continue;
        };
        let Some((m, names)) = rest.split_once("::") else {
            continue;
        };
        let names = names.trim().trim_start_matches('{').trim_end_matches('}');
        for n in names.split(',') {
            let n = n.split(" as ").last().unwrap_or("").trim();
            if !n.is_empty() {
                out.insert(n.to_string(), m.trim().to_string());
            }
        }
    }
    out
}

/// Checks the sources: every violation, as a line of text naming file, line and both layers.
fn check(
    sources: &[Source],
    lib_names: &BTreeMap<String, String>,
    allowed: &[(&str, &str)],
) -> Vec<String> {
    let mut bad = Vec::new();
    let mut used_allowances = BTreeSet::new();
    let by_module: BTreeMap<&[String], &str> = sources
        .iter()
        .map(|s| (s.module.as_slice(), s.file.as_str()))
        .collect();
    // (from file, to file) -> line of the first import.
    let mut edges: BTreeMap<(String, String), usize> = BTreeMap::new();
    for s in sources {
        let Some(top) = s.module.first() else {
            continue;
        };
        let Some(own) = layer_of(top) else {
            bad.push(format!(
                "{}: module `{top}` is not in the layer table of tests/layers.rs",
                s.file
            ));
            continue;
        };
        for imp in imports(&s.module, &s.text, lib_names) {
            let Some(target) = imp.path.first() else {
                continue; // the crate root itself (`super::*` from a top file)
            };
            if target != top {
                let Some(theirs) = layer_of(target) else {
                    bad.push(format!(
                        "{}:{}: imports `{target}`, which is not in the layer table",
                        s.file, imp.line
                    ));
                    continue;
                };
                let upward = theirs > own;
                let sideways = theirs == own && APART.contains(&own);
                if upward || sideways {
                    if let Some(a) = allowed
                        .iter()
                        .find(|(f, m)| *f == s.file && *m == target.as_str())
                    {
                        used_allowances.insert(*a);
                        continue;
                    }
                    let how = if upward {
                        "a higher layer"
                    } else {
                        "its own layer, whose modules stand apart"
                    };
                    let line = format!(
                        "{}:{}: {top} (layer {own}) imports {target} (layer {theirs}), {how}",
                        s.file, imp.line
                    );
                    // One line per import, however many names it brings.
                    if !bad.contains(&line) {
                        bad.push(line);
                    }
                }
                continue;
            }
            // Within the top module: which file the path lands in (its longest prefix that is
            // a file's module), for the loop check.
            let landed = (1..=imp.path.len())
                .rev()
                .find_map(|n| by_module.get(&imp.path[..n]).map(|f| (n, *f)));
            let Some((n, file)) = landed else { continue };
            let theirs = &imp.path[..n];
            let nested = s.module.starts_with(theirs) || theirs.starts_with(&s.module[..]);
            if !nested {
                edges
                    .entry((s.file.clone(), file.to_string()))
                    .or_insert(imp.line);
            }
        }
    }
    for ((a, b), line) in &edges {
        if a < b
            && let Some(back) = edges.get(&(b.clone(), a.clone()))
        {
            bad.push(format!(
                "file loop: {a}:{line} imports {b}, and {b}:{back} imports {a}"
            ));
        }
    }
    for a in allowed {
        if !used_allowances.contains(a) {
            bad.push(format!(
                "allow-list entry {a:?} matches no import any more: remove it from tests/layers.rs"
            ));
        }
    }
    bad
}

/// The module path of a file under `src/`: `world/truth.rs` is `world::truth`, `world/mod.rs`
/// is `world`.
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    if let Some(last) = parts.pop() {
        let stem = last.trim_end_matches(".rs");
        if stem != "mod" && stem != "lib" {
            parts.push(stem.to_string());
        }
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Reads `src/`: every file but `main.rs` and `lib.rs`, with its module path. A file that a
/// `#[path = "x.rs"] mod name;` includes takes the module path of that declaration.
fn read_sources(src: &Path) -> Vec<Source> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut sources: Vec<Source> = files
        .iter()
        .filter_map(|p| {
            let rel = p.strip_prefix(src).expect("under src");
            let name = rel.to_string_lossy();
            if name == "main.rs" || name == "lib.rs" {
                return None;
            }
            Some(Source {
                file: format!("src/{}", name),
                module: module_of(rel),
                text: std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())),
            })
        })
        .collect();
    // `#[path]` modules: `red.rs` holding `#[path = "red_tests.rs"] mod tests;` makes
    // `red_tests.rs` the module `vision::red::tests`.
    let mut renames = Vec::new();
    for s in &sources {
        let mut rest = s.text.as_str();
        while let Some(at) = rest.find("#[path = \"") {
            let after = &rest[at + 10..];
            let Some(end) = after.find('"') else { break };
            let target = &after[..end];
            let decl = after[end..].split(';').next().unwrap_or("");
            if let Some(name) = decl.split("mod ").nth(1) {
                let dir = Path::new(&s.file).parent().expect("file in a folder");
                let mut module = s.module.clone();
                module.push(name.trim().to_string());
                renames.push((dir.join(target).to_string_lossy().into_owned(), module));
            }
            rest = after;
        }
    }
    for (file, module) in renames {
        if let Some(s) = sources.iter_mut().find(|s| s.file == file) {
            s.module = module;
        }
    }
    sources
}

#[test]
fn imports_run_down_the_layers_and_files_do_not_loop() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = root.join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).expect("src/lib.rs");
    let sources = read_sources(&src);
    assert!(sources.len() > 40, "only {} files read", sources.len());
    let bad = check(&sources, &lib_reexports(&lib), ALLOWED);
    assert!(bad.is_empty(), "layer violations:\n{}", bad.join("\n"));
}

fn synthetic(files: &[(&str, &str)]) -> Vec<Source> {
    files
        .iter()
        .map(|(f, text)| Source {
            file: f.to_string(),
            module: module_of(Path::new(f.trim_start_matches("src/"))),
            text: text.to_string(),
        })
        .collect()
}

fn lib_names() -> BTreeMap<String, String> {
    lib_reexports("pub mod error;\npub use error::{Error, Result};\n")
}

#[test]
fn checker_finds_an_upward_import_with_file_line_and_layers() {
    let s = synthetic(&[(
        "src/world/x.rs",
        "//! doc\nuse crate::geom::Pose2;\nuse crate::render::Camera;\n",
    )]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(
        bad,
        ["src/world/x.rs:3: world (layer 2) imports render (layer 4), a higher layer"]
    );
}

#[test]
fn checker_reads_groups_paths_in_code_and_climbing_supers() {
    let text = r#####"
use crate::{geom::Pose2, types::{Frame, Intrinsics}, Result};
// crate::sim in a comment is not an import
/* nor crate::sim here */
const S: &str = "crate::sim::Sim";
const R: &str = r#"crate::app"#;
fn f(x: &crate::sim::Sim) -> char { let _ = '"'; 'x' }
use crate::{
    scene::SceneDef,
    output::{log, plot},
};
mod tests {
    use super::super::super::bench::Bench;
}
"#####;
    let s = synthetic(&[("src/control/x.rs", text)]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(
        bad,
        [
            "src/control/x.rs:7: control (layer 3) imports sim (layer 6), a higher layer",
            "src/control/x.rs:10: control (layer 3) imports output (layer 5), a higher layer",
            "src/control/x.rs:13: control (layer 3) imports bench (layer 7), a higher layer",
        ]
    );
}

#[test]
fn checker_keeps_sensors_vision_and_control_apart() {
    let s = synthetic(&[("src/control/x.rs", "use crate::vision::Detection;\n")]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("control (layer 3) imports vision (layer 3)"),
        "{bad:?}"
    );
}

#[test]
fn checker_finds_a_file_loop_but_not_a_module_and_its_files() {
    let s = synthetic(&[
        ("src/output/mod.rs", "pub mod a;\npub mod b;\nuse a::X;\n"),
        ("src/output/a.rs", "use super::b::Y;\npub struct X;\n"),
        (
            "src/output/b.rs",
            "pub struct Y;\nuse crate::output::a::X;\nuse super::Z;\n",
        ),
    ]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(
        bad,
        [
            "file loop: src/output/a.rs:1 imports src/output/b.rs, and src/output/b.rs:2 imports src/output/a.rs"
        ]
    );
}

#[test]
fn checker_allow_list_passes_its_entry_and_fails_when_stale() {
    let s = synthetic(&[(
        "src/render/at_pose.rs",
        "use crate::output::write_atomic;\n",
    )]);
    let allowed = [
        ("src/render/at_pose.rs", "output"),
        ("src/render/gone.rs", "sim"),
    ];
    let bad = check(&s, &lib_names(), &allowed);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].contains("\"src/render/gone.rs\""), "{bad:?}");
}

#[test]
fn checker_names_a_module_missing_from_the_table() {
    let s = synthetic(&[("src/window/mod.rs", "use crate::sim::Sim;\n")]);
    let bad = check(&s, &lib_names(), &[]);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("`window` is not in the layer table"),
        "{bad:?}"
    );
}
