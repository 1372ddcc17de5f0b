//! Scripts in, recordings out.
//!
//! A script (`--script inputs.ron`) is timed key presses in simulated time, read as the keys
//! held from each entry's time on: `[(t: 0.0, keys: "W"), (t: 2.0, keys: "D+Shift"),
//! (t: 4.0, keys: "")]`. Script keys name world directions as the top view shows them: W is
//! +y (north), D is +x (east). The keyboard, when any direction key is held, wins over it.
//!
//! A recording (`--record session.ron`) is the scene played, its person's motion replaced by
//! `Replay` of the velocities driven, each stamped with the simulated time before the step it
//! moved in, and its duration the session's: `followbot run session.ron` replays the session.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::input::Keys;
use crate::scene::{MotionDef, SceneDef};
use crate::{Error, Result};

/// Most entries in a script.
pub const MAX_SCRIPT_ENTRIES: usize = 100_000;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    t: f64,
    keys: String,
}

/// Timed key presses.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Script {
    entries: Vec<(f64, Keys)>,
}

impl Script {
    /// Parses a script's text; `path` names it in errors (with the line and column of a
    /// syntax error, the entry of a bad value).
    pub fn parse(text: &str, path: &Path) -> Result<Script> {
        let raw: Vec<Entry> = ron::from_str(text).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            loc: crate::error::Location {
                line: e.span.start.line,
                col: e.span.start.col,
            },
            message: e.code.to_string(),
        })?;
        if raw.len() > MAX_SCRIPT_ENTRIES {
            return Err(bad(
                path,
                "",
                format!("{} entries, at most {MAX_SCRIPT_ENTRIES}", raw.len()),
            ));
        }
        let mut entries = Vec::with_capacity(raw.len());
        let mut last = 0.0;
        for (i, e) in raw.iter().enumerate() {
            if !e.t.is_finite() || e.t < 0.0 || e.t < last {
                return Err(bad(
                    path,
                    &format!("[{i}].t"),
                    format!(
                        "must be finite, >= 0 and not less than the entry before, got {}",
                        e.t
                    ),
                ));
            }
            last = e.t;
            let keys = Keys::parse(&e.keys).map_err(|m| bad(path, &format!("[{i}].keys"), m))?;
            entries.push((e.t, keys));
        }
        Ok(Script { entries })
    }

    /// Reads and parses a script file.
    pub fn load(path: &Path) -> Result<Script> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io("reading", path, e))?;
        Self::parse(&text, path)
    }

    /// The keys held at simulated time `t`, s (none before the first entry).
    pub fn keys_at(&self, t: f64) -> Keys {
        let n = self.entries.partition_point(|(te, _)| *te <= t + 1e-9);
        n.checked_sub(1)
            .map(|i| self.entries[i].1)
            .unwrap_or_default()
    }
}

fn bad(path: &Path, field: &str, message: String) -> Error {
    Error::Arg {
        arg: "--script",
        message: format!("{}{field}: {message}", path.display()),
    }
}

/// The velocities driven in a session, for `--record`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    /// `(t, vx, vy)`: from simulated time t, s, the velocity, m/s (only its changes).
    pub samples: Vec<(f64, f64, f64)>,
}

impl Recording {
    /// The person is driven at `(vx, vy)` in the step that starts at simulated time `t`.
    pub fn drive(&mut self, t: f64, vx: f64, vy: f64) {
        let last = self
            .samples
            .last()
            .map(|s| (s.1, s.2))
            .unwrap_or((0.0, 0.0));
        if last != (vx, vy) {
            self.samples.push((t, vx, vy));
        }
    }

    /// The scene to write: `scene` with the person replaying this recording for `steps`
    /// physics steps.
    pub fn scene(&self, scene: &SceneDef, steps: u64) -> SceneDef {
        let mut s = scene.clone();
        if let Some(h) = s.human.as_mut() {
            h.motion = MotionDef::Replay(self.samples.clone());
        }
        s.sim.duration = steps as f64 * s.sim.dt;
        s
    }

    /// Writes the recorded scene to `path` (atomically: a temporary file, then renamed).
    pub fn write(&self, scene: &SceneDef, steps: u64, path: &Path) -> Result<()> {
        let s = self.scene(scene, steps);
        let cfg = ron::ser::PrettyConfig::new().depth_limit(4);
        // The loader's extensions, so that the file reads as scenes are written by hand.
        let ron_opts = ron::Options::default().with_default_extension(
            ron::extensions::Extensions::IMPLICIT_SOME
                | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
        );
        let text = ron_opts
            .to_string_pretty(&s, cfg)
            .map_err(|e| Error::io("writing", path, std::io::Error::other(e.to_string())))?;
        let header = format!(
            "// Recorded by `followbot play`: the person replays the session driven live.\n// `followbot run {}` reproduces it.\n",
            path.display()
        );
        let tmp = PathBuf::from(format!("{}.tmp", path.display()));
        std::fs::write(&tmp, header + &text + "\n").map_err(|e| Error::io("writing", &tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io("renaming", path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_keys_hold_until_the_next_entry() {
        let s = Script::parse(
            r#"[(t: 0.5, keys: "W"), (t: 2.0, keys: "D+Shift"), (t: 3.0, keys: "")]"#,
            Path::new("s.ron"),
        );
        let Ok(s) = s else {
            panic!("{s:?}");
        };
        assert_eq!(s.keys_at(0.0), Keys::default());
        assert!(s.keys_at(0.5).forward && s.keys_at(1.9).forward);
        assert!(s.keys_at(2.0).right && s.keys_at(2.0).run && !s.keys_at(2.0).forward);
        assert_eq!(s.keys_at(10.0), Keys::default());
    }

    #[test]
    fn bad_scripts_say_where() {
        let e = Script::parse(
            r#"[(t: 1.0, keys: "W"), (t: 0.5, keys: "")]"#,
            Path::new("s.ron"),
        )
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
        assert!(e.contains("s.ron[1].t"), "{e}");
        let e = Script::parse("[(t: 1.0, keys: \"X\")]", Path::new("s.ron"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("s.ron[0].keys") && e.contains("`x`"), "{e}");
        let e = Script::parse("[(t: 1.0,\n keyz: \"W\")]", Path::new("s.ron"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("s.ron:2:"), "{e}");
    }

    #[test]
    fn a_replay_out_of_order_is_a_located_error() {
        let text = "(name: \"r\", human: (motion: Replay([(1.0, 1.0, 0.0), (0.5, 0.0, 0.0)])))";
        let e = crate::scene::load::load_str(text, Path::new("r.ron"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            e.contains("human.motion[1].t") && e.contains("must not decrease"),
            "{e}"
        );
        let fast = "(name: \"r\", human: (motion: Replay([(0.0, 30.0, 0.0)])))";
        assert!(crate::scene::load::load_str(fast, Path::new("r.ron")).is_err());
    }

    #[test]
    fn recording_keeps_changes_and_round_trips() {
        let mut r = Recording::default();
        r.drive(0.0, 0.0, 0.0);
        r.drive(0.1, 1.2, 0.0);
        r.drive(0.2, 1.2, 0.0);
        r.drive(1.0 / 3.0, 0.0, -2.0);
        assert_eq!(r.samples, vec![(0.1, 1.2, 0.0), (1.0 / 3.0, 0.0, -2.0)]);
        let (scene, _) =
            crate::scene::load::load_or_default(None).unwrap_or_else(|e| panic!("{e}"));
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
        let p = dir.path().join("rec.ron");
        r.write(&scene, 120, &p).unwrap_or_else(|e| panic!("{e}"));
        let back = crate::scene::load::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.total_steps(), 120);
        let motion = back.human.map(|h| h.motion);
        assert_eq!(motion, Some(MotionDef::Replay(r.samples.clone())));
    }
}
