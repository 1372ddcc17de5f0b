//! The binary's standard streams and environment (issue 14): printing that survives a
//! closed pipe, and a private `XDG_RUNTIME_DIR` for Mesa when the session has none.

use std::io::Write;

/// Writes `text` to stdout and flushes. A closed pipe (`followbot validate s.ron | true`)
/// ends the program cleanly with exit code 0, as a reader that stopped reading wants; any
/// other write error ends it with 1 and a line on stderr.
pub fn write_stdout(text: &str) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        let _ = writeln!(std::io::stderr(), "error: writing to stdout: {e}");
        std::process::exit(1);
    }
}

/// `println!` through [`write_stdout`].
macro_rules! say {
    ($($t:tt)*) => {
        $crate::stdio::write_stdout(&format!("{}\n", format_args!($($t)*)))
    };
}

/// `eprintln!` that never panics: a closed or failing stderr loses the line, nothing more
/// (issue 14: `eprintln!` panics when stderr is gone).
macro_rules! warn {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

/// `print!` through [`write_stdout`].
macro_rules! say_raw {
    ($($t:tt)*) => {
        $crate::stdio::write_stdout(&format!($($t)*))
    };
}

/// True when `dir` is a folder (not a symlink) owned by this user with mode 0700: what the
/// XDG base directory spec asks of `XDG_RUNTIME_DIR`, and what Mesa checks.
fn usable(dir: &std::path::Path) -> bool {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    // SAFETY: getuid has no preconditions and cannot fail.
    let uid = unsafe { libc::getuid() };
    std::fs::symlink_metadata(dir)
        .is_ok_and(|m| m.is_dir() && m.uid() == uid && m.permissions().mode() & 0o777 == 0o700)
}

/// When `XDG_RUNTIME_DIR` is unset or not a private folder of this user, points it at
/// `<temp>/followbot-runtime-<uid>` (created 0700 if need be): Mesa's Vulkan driver prints
/// "XDG_RUNTIME_DIR is invalid or not set" otherwise, which users read as an error. Leaves
/// the variable as it was when that folder cannot be had. Call before any thread starts.
pub fn private_runtime_dir() {
    use std::os::unix::fs::DirBuilderExt;
    if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| usable(std::path::Path::new(&d))) {
        return;
    }
    // SAFETY: getuid has no preconditions and cannot fail.
    let uid = unsafe { libc::getuid() };
    let dir = std::env::temp_dir().join(format!("followbot-runtime-{uid}"));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    if usable(&dir) {
        // SAFETY: called first thing in main, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
}

/// Mesa's software rasterizer (llvmpipe, under lavapipe too) starts a thread per core for
/// every device; `jobs` runs at once on `cores` cores would keep `jobs * cores` of them. When
/// the user has not set `LP_NUM_THREADS`, gives each run `cores / jobs - 1` helper threads
/// (0: the run's own queue thread rasterises), so that the runs share the cores without
/// contending for them (issue 18: a 2-job sweep on 2 cores, 10 % more simulated seconds per
/// wall second than with Mesa's default). Returns the value set, if any. A GPU ignores it.
/// Call before any thread starts.
pub fn rasterizer_threads_for(jobs: usize) -> Option<usize> {
    if jobs < 2 || std::env::var_os("LP_NUM_THREADS").is_some() {
        return None;
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = (cores / jobs).saturating_sub(1);
    // SAFETY: called from the sweep command before its stop flag's thread or any worker
    // starts: no other thread reads the environment.
    unsafe { std::env::set_var("LP_NUM_THREADS", threads.to_string()) };
    Some(threads)
}
