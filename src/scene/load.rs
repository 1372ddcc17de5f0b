//! Loading a scene: RON text to a validated [`SceneDef`], with errors located in the file.

use std::path::{Path, PathBuf};

use ron::extensions::Extensions;

use super::SceneDef;
use super::locate::byte_location;
pub use super::locate::find_field;
use crate::error::{Error, Location, Result};

/// The scene `followbot run` uses when no scene file is given.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/default.ron");

/// The name `followbot` reports for the embedded default scene.
pub const DEFAULT_SCENE_NAME: &str = "<default scene>";

/// Largest scene file read, bytes: anything larger is surely not a hand-written scene.
pub const MAX_SCENE_BYTES: u64 = 4 * 1024 * 1024;

/// The RON options scenes are read with (the sweep reads its files with them too).
pub fn options() -> ron::Options {
    // Implicit Some lets users write `human: (...)` rather than `human: Some((...))`;
    // unwrapped variant newtypes let them write `Box(center: ...)` for `Box(BoxDef)`.
    ron::Options::default()
        .with_default_extension(Extensions::IMPLICIT_SOME | Extensions::UNWRAP_VARIANT_NEWTYPES)
        .with_recursion_limit(64)
}

/// A RON error of the file at `path` as an [`Error::Parse`] with its line and column.
pub fn parse_error(path: &Path, e: ron::error::SpannedError) -> Error {
    Error::Parse {
        path: path.to_path_buf(),
        loc: Location {
            line: e.span.start.line,
            col: e.span.start.col,
        },
        message: e.code.to_string(),
    }
}

/// Parses and validates a scene from text; `path` names it in errors. A leading byte order
/// mark is skipped.
pub fn load_str(text: &str, path: &Path) -> Result<SceneDef> {
    // Editors on Windows may start a UTF-8 file with a byte order mark; RON does not skip it.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut scene: SceneDef = options().from_str(text).map_err(|e| parse_error(path, e))?;
    super::validate::validate(&scene).map_err(|v| v.locate(text, path))?;
    // A target listed in `people` moves to `human`, its one place (issue 16).
    super::people::normalize(&mut scene);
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

#[cfg(test)]
mod tests {
    use super::*;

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
