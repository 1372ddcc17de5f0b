//! The layer checker of tests/layers.rs (included there with `#[path]`): finds the imports of
//! each source file and judges them against the layer table that file holds.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::{APART, LAYERS};

/// One import found in a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Import {
    /// 1-based line.
    pub line: usize,
    /// The absolute module path it names, from the crate root (`["output", "verdict"]`).
    pub path: Vec<String>,
}

/// A source file: its path (as written in reports), its module path and its text.
pub struct Source {
    /// Path as reports name it (`src/world/truth.rs`).
    pub file: String,
    /// Module path (`["world", "truth"]`).
    pub module: Vec<String>,
    /// The file's text.
    pub text: String,
}

pub fn layer_of(module: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, l)| *l)
}

/// Blanks comments, string literals and character literals (keeping every newline and the
/// length of the text), so that only code is searched.
pub fn code_only(text: &str) -> Vec<u8> {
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
pub fn raw_string_at(b: &[u8], i: usize) -> Option<usize> {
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

pub fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// Skips whitespace from `i`.
pub fn skip_ws(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// The identifier at `i` (after whitespace) and the index after it.
pub fn ident_at(b: &[u8], i: usize) -> Option<(String, usize)> {
    let i = skip_ws(b, i);
    let n = b[i..].iter().take_while(|&&c| is_ident(c)).count();
    (n > 0).then(|| (String::from_utf8_lossy(&b[i..i + n]).into_owned(), i + n))
}

/// `::` at `i` (after whitespace): the index after it.
pub fn colons_at(b: &[u8], i: usize) -> Option<usize> {
    let i = skip_ws(b, i);
    b[i..].starts_with(b"::").then_some(i + 2)
}

/// Reads a path's segments after a `crate::` or `super::` at `i`: one path, or each member of a
/// brace group (nested groups give each of their members). `*` ends a path. Each path comes
/// with the index where its last group member starts (for the line it is reported at).
pub fn paths_at(b: &[u8], i: usize) -> Vec<(Vec<String>, usize)> {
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
pub fn member_at(b: &[u8], i: usize) -> (Vec<(Vec<String>, usize)>, usize) {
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
pub fn matching_brace(b: &[u8], i: usize) -> usize {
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
pub fn inline_modules(b: &[u8]) -> Vec<(usize, usize, String)> {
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
pub fn imports(module: &[String], text: &str, lib_names: &BTreeMap<String, String>) -> Vec<Import> {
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
pub fn lib_reexports(lib: &str) -> BTreeMap<String, String> {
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
pub fn check(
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
pub fn module_of(rel: &Path) -> Vec<String> {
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

pub fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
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
pub fn read_sources(src: &Path) -> Vec<Source> {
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
