//! Hot reload: the window watches its scene file and reloads it when its bytes change; a bad
//! edit is reported with its place and the last good scene stays.

use std::path::{Path, PathBuf};

use crate::Result;
use crate::scene::SceneDef;

/// Window frames between two looks at the file.
pub const POLL_EVERY_FRAMES: u64 = 15;

/// Watches one scene file by its contents (no reliance on modification times, which may not
/// change within a second on some file systems).
#[derive(Debug, Clone)]
pub struct Reloader {
    path: PathBuf,
    last: Option<Vec<u8>>,
}

impl Reloader {
    /// Watches `path`, taking its present contents as already loaded.
    pub fn new(path: &Path) -> Reloader {
        Reloader {
            path: path.to_path_buf(),
            last: std::fs::read(path).ok(),
        }
    }

    /// The file watched.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `None` while the file is unchanged (or cannot be read: an editor may be halfway
    /// through saving it); else the new scene, or its located error.
    pub fn poll(&mut self) -> Option<Result<SceneDef>> {
        let bytes = std::fs::read(&self.path).ok()?;
        if self.last.as_ref() == Some(&bytes) {
            return None;
        }
        let loaded = crate::scene::load::load_bytes(&bytes, &self.path);
        self.last = Some(bytes);
        Some(loaded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ObstacleDef;

    const SCENE: &str = r#"(
        name: "reload",
        obstacles: [Box(center: (3.0, 1.0), size: (0.6, 0.6, 1.0))],
    )"#;

    #[test]
    fn picks_up_a_moved_obstacle_and_keeps_a_broken_edit_out() {
        let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
        let p = dir.path().join("scene.ron");
        std::fs::write(&p, SCENE).unwrap_or_else(|e| panic!("{e}"));
        let mut r = Reloader::new(&p);
        assert!(r.poll().is_none(), "unchanged at first");
        std::fs::write(&p, SCENE.replace("(3.0, 1.0)", "(4.5, -1.0)"))
            .unwrap_or_else(|e| panic!("{e}"));
        let s = match r.poll() {
            Some(Ok(s)) => s,
            other => panic!("expected the moved scene, got {other:?}"),
        };
        let ObstacleDef::Box(b) = &s.obstacles[0] else {
            panic!("a box");
        };
        assert_eq!(b.center, [4.5, -1.0]);
        assert!(r.poll().is_none(), "seen once");
        // A broken edit: the error names the file, line and field.
        std::fs::write(
            &p,
            SCENE.replace("size: (0.6, 0.6, 1.0)", "size: (0.6, -0.6, 1.0)"),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let e = match r.poll() {
            Some(Err(e)) => e.to_string(),
            other => panic!("expected an error, got {other:?}"),
        };
        assert!(e.contains("scene.ron:3:") && e.contains("size"), "{e}");
        assert!(
            r.poll().is_none(),
            "the same broken bytes are not reported twice"
        );
    }
}
