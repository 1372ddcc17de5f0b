//! What keeps `followbot suite` going (issue 14): a folder of its own for every run, clear of
//! the summary's files, and a run that panics caught as an error row.

use std::collections::HashSet;

use crate::error::{Error, Result};

/// Names in the suite's folder that belong to the summary.
pub const RESERVED: [&str; 2] = ["summary.json", "summary.md"];

/// Hands out run folder names: the scene's name, or `<name>-2`, `<name>-3` ... when an
/// earlier scene of the suite took it (two files naming one scene) or it is a summary file's.
#[derive(Debug, Default)]
pub struct FolderNames {
    taken: HashSet<String>,
}

impl FolderNames {
    /// The folder for the next scene named `name`.
    pub fn next(&mut self, name: &str) -> String {
        let free = |n: &str, taken: &HashSet<String>| {
            !taken.contains(n) && !RESERVED.contains(&n) && !n.starts_with('.')
        };
        let mut pick = name.to_string();
        let mut k = 2;
        while !free(&pick, &self.taken) {
            pick = format!("{name}-{k}");
            k += 1;
        }
        self.taken.insert(pick.clone());
        pick
    }
}

/// Runs `f`, turning a panic inside it into an [`Error::Internal`] with the panic's message,
/// so that one scene that trips a bug does not end the suite.
pub fn catch<T>(what: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "no message".into());
            Err(Error::Internal(format!("{what} panicked: {msg}")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue14_suite_folders_are_unique_and_clear_of_the_summary() {
        let mut n = FolderNames::default();
        assert_eq!(n.next("maze"), "maze");
        assert_eq!(n.next("maze"), "maze-2");
        assert_eq!(n.next("maze"), "maze-3");
        assert_eq!(n.next("summary.json"), "summary.json-2");
        assert_eq!(n.next("summary.md"), "summary.md-2");
        assert_eq!(n.next("maze-2"), "maze-2-2");
    }

    #[test]
    fn issue14_a_panic_is_an_error() {
        let e = catch("the run", || -> Result<()> { panic!("boom {}", 7) }).expect_err("panic");
        assert!(e.to_string().contains("the run panicked: boom 7"), "{e}");
        assert_eq!(catch("x", || Ok(3)).expect("no panic"), 3);
    }
}
