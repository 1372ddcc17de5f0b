//! Loading a scene: RON text to a validated [`SceneDef`], with errors located in the file.

use std::path::{Path, PathBuf};

use ron::extensions::Extensions;

use super::SceneDef;
use crate::error::{Error, Location, Result};

/// The scene `followbot run` uses when no scene file is given.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/default.ron");

/// The name `followbot` reports for the embedded default scene.
pub const DEFAULT_SCENE_NAME: &str = "<default scene>";

/// Largest scene file read, bytes: anything larger is surely not a hand-written scene.
pub const MAX_SCENE_BYTES: u64 = 4 * 1024 * 1024;

fn options() -> ron::Options {
    // Implicit Some lets users write `human: (...)` rather than `human: Some((...))`;
    // unwrapped variant newtypes let them write `Box(center: ...)` for `Box(BoxDef)`.
    ron::Options::default()
        .with_default_extension(Extensions::IMPLICIT_SOME | Extensions::UNWRAP_VARIANT_NEWTYPES)
        .with_recursion_limit(64)
}

/// Parses and validates a scene from text; `path` names it in errors. A leading byte order
/// mark is skipped.
pub fn load_str(text: &str, path: &Path) -> Result<SceneDef> {
    // Editors on Windows may start a UTF-8 file with a byte order mark; RON does not skip it.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let scene: SceneDef = options().from_str(text).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        loc: Location {
            line: e.span.start.line,
            col: e.span.start.col,
        },
        message: e.code.to_string(),
    })?;
    super::validate::validate(&scene).map_err(|v| v.locate(text, path))?;
    Ok(scene)
}

/// Reads, parses and validates a scene file. The read itself is capped at
/// [`MAX_SCENE_BYTES`] (a file's reported length is not trusted), and only regular files are
/// read: a FIFO, a device or a folder is refused without blocking (issue 14).
pub fn load_file(path: &Path) -> Result<SceneDef> {
    let bytes = super::read::read_capped(path, MAX_SCENE_BYTES)?;
    load_bytes(&bytes, path)
}

/// Parses and validates a scene from the bytes of a file; `path` names it in errors. Bytes
/// that are not UTF-8 are an [`Error::Parse`] placed at the first bad byte.
pub fn load_bytes(bytes: &[u8], path: &Path) -> Result<SceneDef> {
    let text = std::str::from_utf8(bytes).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        loc: byte_location(bytes, e.valid_up_to()),
        message: "the file is not UTF-8 text".into(),
    })?;
    load_str(text, path)
}

/// Loads `path`, or the embedded default scene when `path` is `None`.
pub fn load_or_default(path: Option<&Path>) -> Result<(SceneDef, PathBuf)> {
    match path {
        Some(p) => Ok((load_file(p)?, p.to_path_buf())),
        None => {
            let p = PathBuf::from(DEFAULT_SCENE_NAME);
            Ok((load_str(DEFAULT_SCENE, &p)?, p))
        }
    }
}

fn byte_location(bytes: &[u8], offset: usize) -> Location {
    let before = &bytes[..offset.min(bytes.len())];
    let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
    let col = 1 + before.iter().rev().take_while(|&&b| b != b'\n').count();
    Location { line, col }
}

/// Finds where a dotted field path (`robot.start.x`, `obstacles[2].size`) is written in the
/// text, by looking for each key in turn inside the value of the one before. Best effort:
/// `None` when a key is not written (the value is a default) or the path cannot be followed.
pub fn find_field(text: &str, field: &str) -> Option<Location> {
    // The window [lo, hi) holds the value the next key is looked for in.
    let (mut lo, mut hi) = (0usize, text.len());
    let mut found = None;
    for part in field.split('.') {
        let (key, index) = match part.find('[') {
            Some(i) => (
                &part[..i],
                part[i + 1..].trim_end_matches(']').parse::<usize>().ok(),
            ),
            None => (part, None),
        };
        let at = find_key(&text[lo..hi], key)? + lo;
        found = Some(at);
        let colon = text[at + key.len()..hi].find(':')? + at + key.len();
        (lo, hi) = (colon + 1, value_end(text, colon + 1, hi));
        if let Some(n) = index {
            // Skip to the n-th element: of the list, or of the tuple when there is no list.
            let window = &text[lo..hi];
            let open = window.find('[').or_else(|| window.find('('))? + lo;
            let start = nth_element(&text[..hi], open + 1, n)?;
            found = Some(start);
            (lo, hi) = (start, value_end(text, start, hi));
        }
    }
    found.map(|off| byte_location(text.as_bytes(), off))
}

/// The end of the value that starts at `start`: the first `,` or closing bracket outside
/// brackets, strings and comments, or `hi`.
fn value_end(text: &str, start: usize, hi: usize) -> usize {
    let bytes = &text.as_bytes()[..hi];
    let mut depth = 0usize;
    let mut i = start;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' | b',' if depth == 0 => return i,
            b')' | b']' | b'}' => depth -= 1,
            _ => {}
        }
        i += 1;
    }
    hi
}

fn find_key(text: &str, key: &str) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut from = 0;
    while let Some(i) = text[from..].find(key) {
        let at = from + i;
        let before_ok =
            at == 0 || !(bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_');
        let rest = text[at + key.len()..].trim_start();
        if before_ok && rest.starts_with(':') {
            return Some(at);
        }
        from = at + key.len();
    }
    None
}

fn nth_element(text: &str, start: usize, n: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut depth = 0i32;
    let mut count = 0usize;
    let mut i = start;
    let mut elem_start = None;
    while i < bytes.len() {
        let c = bytes[i];
        match c {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'(' | b'[' | b'{' => {
                if depth == 0 && elem_start.is_none() {
                    elem_start = Some(i);
                }
                depth += 1;
            }
            b'"' => {
                if depth == 0 && elem_start.is_none() {
                    elem_start = Some(i);
                }
                // Skip the string: brackets and commas in it are text.
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
            }
            b')' | b']' | b'}' => {
                if depth == 0 {
                    // The end of the list: its last element, if that is the one asked for.
                    return if count == n { elem_start } else { None };
                }
                depth -= 1;
            }
            b',' if depth == 0 => {
                if count == n {
                    return elem_start;
                }
                count += 1;
                elem_start = None;
            }
            c if !c.is_ascii_whitespace() && depth == 0 && elem_start.is_none() => {
                elem_start = Some(i)
            }
            _ => {}
        }
        if count == n && elem_start.is_some() && depth > 0 {
            return elem_start;
        }
        i += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_and_indexed_fields() {
        let text = "(\n  name: \"a\",\n  robot: (\n    wheel_radius: -0.1,\n  ),\n  obstacles: [\n    Box(center: (1.0, 2.0)),\n    Box(center: (3.0, 4.0), size: (1.0, -1.0, 1.0)),\n  ],\n)";
        assert_eq!(
            find_field(text, "robot.wheel_radius"),
            Some(Location { line: 4, col: 5 })
        );
        assert_eq!(
            find_field(text, "obstacles[1].size"),
            Some(Location { line: 8, col: 29 })
        );
        assert_eq!(find_field(text, "robot.track"), None);
    }

    #[test]
    fn fields_are_looked_for_inside_their_parent() {
        // `robot` has no `start`: the person's must not be taken for it.
        let text = "(\n  robot: (mass: 9.0),\n  human: (\n    start: (x: 1.0),\n  ),\n  world: (floor: (size: (1.0, \"),\", 3.0))),\n)";
        assert_eq!(find_field(text, "robot.start"), None);
        assert_eq!(
            find_field(text, "human.start"),
            Some(Location { line: 4, col: 5 })
        );
        // Tuples are indexed too, past strings holding brackets and commas.
        assert_eq!(
            find_field(text, "world.floor.size[2]"),
            Some(Location { line: 6, col: 37 })
        );
    }

    #[test]
    fn recursion_limit_stops_deep_nesting() {
        // The scene's types nest a few levels deep, so the parser rejects deep nesting by
        // type first; the limit is the backstop for a schema that nests without end.
        // (ron 0.12 does not count `Some(` against the limit when parsing untyped values;
        // the scene's types take no nested options, see tests/fuzz_regressions.)
        for open in ["[", "("] {
            let err = options()
                .from_str::<ron::Value>(&open.repeat(10_000))
                .expect_err(open);
            assert_eq!(
                err.code,
                ron::error::Error::ExceededRecursionLimit,
                "{open}"
            );
        }
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let s = load_bytes(b"\xef\xbb\xbf(name: \"bom\")", Path::new("b.ron")).expect("BOM");
        assert_eq!(s.name, "bom");
        let err = load_bytes(b"\xef\xbb\xbf", Path::new("b.ron")).expect_err("only a BOM");
        assert!(err.to_string().starts_with("b.ron:1:1: "), "{err}");
    }

    #[test]
    fn design_example_loads() {
        let text = r#"(
    name: "two_boxes",
    sim: (dt: 0.016666667, duration: 40.0, seed: 7),
    world: (floor: (size: (20.0, 20.0), color: (0.6, 0.6, 0.6))),
    obstacles: [
        Box(center: (3.0, 1.0), size: (0.6, 0.6, 1.0), yaw_deg: 0.0, color: (0.0, 0.8, 0.0)),
        Cylinder(center: (5.0, -1.0), radius: 0.3, height: 1.0, color: (0.0, 0.8, 0.0)),
        Wall(from: (0.0, 4.0), to: (8.0, 4.0), height: 2.0, thickness: 0.1, color: (0.0, 0.8, 0.0)),
    ],
    robot: (start: (x: 0.0, y: 0.0, yaw_deg: 0.0)),
    human: (
        start: (x: 2.0, y: 0.0, yaw_deg: 0.0),
        speed: 1.0,
        motion: Path([(x: 6.0, y: 0.0), (x: 6.0, y: 3.0, pause: 2.0)]),
    ),
    laser: (),      // URG-04LX defaults
    camera: (),     // 320x240, 130 deg horizontal field of view, 15 Hz
    follower: (),   // the paper's values
)"#;
        let s = load_str(text, Path::new("two_boxes.ron")).expect("design example loads");
        assert_eq!(s.name, "two_boxes");
        assert_eq!(s.obstacles.len(), 3);
        assert_eq!(s.sim.seed, 7);
        let h = s.human.expect("human present");
        assert!(
            matches!(h.motion, super::super::MotionDef::Path(ref p) if p.len() == 2 && p[1].pause == 2.0)
        );
        assert_eq!(s.laser, super::super::LaserDef::default());
    }

    #[test]
    fn unknown_field_is_named_with_expected() {
        let err = load_str(
            "(name: \"x\", robot: (wheel_radiuss: 0.1))",
            Path::new("s.ron"),
        )
        .expect_err("unknown field");
        let msg = err.to_string();
        assert!(msg.starts_with("s.ron:1:"), "{msg}");
        assert!(
            msg.contains("wheel_radiuss") && msg.contains("wheel_radius"),
            "{msg}"
        );
    }

    #[test]
    fn out_of_range_names_field_value_bound_and_place() {
        let err = load_str(
            "(\n name: \"x\",\n robot: (\n  wheel_radius: -0.1,\n ),\n)",
            Path::new("s.ron"),
        )
        .expect_err("bad radius");
        assert_eq!(
            err.to_string(),
            "s.ron:4:3: robot.wheel_radius must be > 0, got -0.1"
        );
    }

    #[test]
    fn empty_and_truncated_files_are_errors() {
        for text in [
            "",
            "(",
            "(name: \"x\", robot: (start: (x: 1.0",
            "\u{0}\u{1}",
            "[]",
            "42",
        ] {
            let err = load_str(text, Path::new("b.ron")).expect_err(text);
            assert!(err.is_input_error(), "{text:?}: {err}");
            assert!(err.to_string().starts_with("b.ron:"), "{err}");
        }
    }
}
