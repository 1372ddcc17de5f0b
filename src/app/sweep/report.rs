//! `followbot sweep merge`: the tables ([`super::merge`]) and the plots ([`super::plots`]) of
//! a sweep folder.

use std::path::{Path, PathBuf};

use super::{merge, plots};
use crate::error::Result;

/// What `merge` wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeReport {
    /// Runs in the plan.
    pub runs: usize,
    /// Finished runs.
    pub ok: usize,
    /// Failed runs.
    pub errors: usize,
    /// Runs not (completely) run.
    pub missing: usize,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Merges the sweep in `dir`: tables, and plots of the success rate and of `metric` (a
/// flattened metric name, e.g. `follower.max_lost_seconds`) against each axis.
pub fn merge(dir: &Path, metric: &str) -> Result<MergeReport> {
    let (plan, rows, mut files) = merge::write_tables(dir, metric)?;
    files.extend(plots::write_plots(dir, &plan, &rows, metric)?);
    let count = |s: &str| rows.iter().filter(|r| r.status == s).count();
    Ok(MergeReport {
        runs: rows.len(),
        ok: count("ok"),
        errors: count("error"),
        missing: count("missing"),
        files,
    })
}
