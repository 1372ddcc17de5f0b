//! `followbot sweep`: one base scene, axes over any of its fields by path, and seeds; every
//! combination is a run with a stable id and a folder of its own, so that a sweep resumes,
//! shards over a cluster's array job, and merges into tables and plots.
//!
//! A sweep file (RON):
//!
//! ```ron
//! (
//!     name: "lost_corner_speed",
//!     scene: "../scenes/lost_corner.ron",   // relative to this file
//!     axes: {
//!         "human.speed": Range(1.0, 2.2, 0.2),
//!         "vision.source": [Oracle],
//!     },
//!     seeds: (0, 20),                        // seeds 0 to 19
//! )
//! ```
//!
//! Each axis value is put into the base scene's serialized text at the field's path, the
//! text is parsed back and validated as a scene is, and an error names the sweep file, the
//! place of the value and the axis. The **run id** is 16 hex digits: FNV-1a (64-bit) over
//! the canonical text `followbot-sweep-v1\n` + one `PATH=VALUE\n` line per axis, sorted by
//! path, + `seed=N\n`, passed through the splitmix64 finalizer so that its low bits mix
//! (shards are `id % N`). It depends on the parameters and the seed only, not on the base
//! scene's contents or the sweep's name: after editing the base scene, sweep into a fresh
//! output folder.
//!
//! Modules: [`text`] (a RON scanner), [`axes`] (values, ranges, setting a path), [`shard`]
//! (`--shard I/N` and the cluster variables), [`run`] (local workers, resume), [`merge`]
//! (tables), [`plots`] (PNG plots).

pub mod axes;
pub mod merge;
pub mod plots;
pub mod report;
pub mod run;
pub mod shard;
pub mod text;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
// Sweep files and the scenes they make are read as scene files are.
use crate::scene::SceneDef;
use crate::scene::load::options as scene_options;
use axes::AxisValue;

/// Most runs in one sweep.
pub const MAX_RUNS: usize = 1_000_000;
/// Largest sweep file read, bytes.
pub const MAX_SWEEP_BYTES: u64 = 1024 * 1024;

/// The fields of a sweep file, as serde reads them (the axes are read by [`text`], as
/// written, and blanked out for serde).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: String,
    scene: String,
    /// Read by [`text`]; serde sees it blanked.
    #[serde(default, rename = "axes")]
    _axes: serde::de::IgnoredAny,
    #[serde(default)]
    seeds: Option<(u64, u64)>,
}

/// One axis: a scene field's path and its values.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Axis {
    /// The field's path in the scene, e.g. `human.speed`.
    pub path: String,
    /// Canonical values, in the order written.
    pub values: Vec<String>,
}

/// What `sweep.json` holds: enough to list every run and its id without the scene.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Plan {
    /// The sweep's name (its output folder's).
    pub name: String,
    /// The base scene, as the sweep file names it.
    pub scene: String,
    /// The axes in the order written.
    pub axes: Vec<Axis>,
    /// The seeds, in order.
    pub seeds: Vec<u64>,
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunKey {
    /// The stable id, 16 hex digits.
    pub id: String,
    /// Index of each axis's value, in the order of [`Plan::axes`].
    pub index: Vec<usize>,
    /// The seed.
    pub seed: u64,
}

impl Plan {
    /// Every run in order: the axes vary like digits (the last fastest), then the seed.
    pub fn runs(&self) -> Vec<RunKey> {
        let mut out = Vec::new();
        let mut index = vec![0usize; self.axes.len()];
        'outer: loop {
            for &seed in &self.seeds {
                out.push(RunKey {
                    id: self.id(&index, seed),
                    index: index.clone(),
                    seed,
                });
            }
            for k in (0..index.len()).rev() {
                index[k] += 1;
                if index[k] < self.axes[k].values.len() {
                    continue 'outer;
                }
                index[k] = 0;
            }
            break;
        }
        out
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.axes
            .iter()
            .map(|a| a.values.len())
            .fold(self.seeds.len(), |n, v| n.saturating_mul(v))
    }

    /// True when the sweep has no run.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `(path, value)` of each axis for the run with these value indices.
    pub fn params<'a>(&'a self, index: &[usize]) -> Vec<(&'a str, &'a str)> {
        self.axes
            .iter()
            .zip(index)
            .map(|(a, &i)| (a.path.as_str(), a.values[i].as_str()))
            .collect()
    }

    /// The run id of these parameters and seed (see the module's documentation).
    pub fn id(&self, index: &[usize], seed: u64) -> String {
        let params = self.params(index);
        run_id(&params, seed)
    }
}

/// The canonical string hashed into a run id.
pub fn canonical_string(params: &[(&str, &str)], seed: u64) -> String {
    let mut sorted = params.to_vec();
    sorted.sort();
    let mut s = String::from("followbot-sweep-v1\n");
    for (p, v) in sorted {
        s.push_str(p);
        s.push('=');
        s.push_str(v);
        s.push('\n');
    }
    s.push_str(&format!("seed={seed}\n"));
    s
}

/// FNV-1a, 64 bits.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The splitmix64 finalizer: every input bit reaches every output bit.
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The run id of parameters and a seed: 16 hex digits.
pub fn run_id(params: &[(&str, &str)], seed: u64) -> String {
    format!(
        "{:016x}",
        mix64(fnv1a64(canonical_string(params, seed).as_bytes()))
    )
}

/// A loaded sweep: its plan, its base scene's text, and where each value is written.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep file.
    pub path: PathBuf,
    /// The plan (name, axes, seeds).
    pub plan: Plan,
    /// The base scene file, resolved against the sweep file's folder.
    pub scene_path: PathBuf,
    /// The base scene serialized (every field written), where the axes' values are set.
    base: String,
    /// The sweep file's text and where each axis's values are written.
    source: String,
    value_at: Vec<Vec<usize>>,
}

/// The scene as RON text with every field written (defaults too), so that a path can be set
/// whether or not the scene file wrote it.
pub fn scene_text(scene: &SceneDef) -> Result<String> {
    use ron::extensions::Extensions;
    let cfg = ron::ser::PrettyConfig::new()
        .compact_arrays(true)
        .extensions(Extensions::IMPLICIT_SOME | Extensions::UNWRAP_VARIANT_NEWTYPES);
    ron::ser::to_string_pretty(scene, cfg).map_err(|e| Error::Invalid {
        path: PathBuf::from(&scene.name),
        loc: None,
        field: "scene".into(),
        message: format!("cannot be written as RON: {e}"),
    })
}

impl Sweep {
    /// Reads a sweep file and its base scene, and checks every run's scene.
    pub fn load(path: &Path) -> Result<Sweep> {
        let meta = std::fs::metadata(path).map_err(|e| Error::io("reading", path, e))?;
        if meta.len() > MAX_SWEEP_BYTES {
            return Err(Error::Limit {
                path: path.to_path_buf(),
                loc: None,
                field: "file size".into(),
                message: format!("{} bytes, at most {MAX_SWEEP_BYTES}", meta.len()),
            });
        }
        let source = std::fs::read_to_string(path).map_err(|e| Error::io("reading", path, e))?;
        Sweep::from_str(&source, path)
    }

    /// A sweep from its text; `path` names it and anchors the base scene's relative path.
    pub fn from_str(source: &str, path: &Path) -> Result<Sweep> {
        let source = source
            .strip_prefix('\u{feff}')
            .unwrap_or(source)
            .to_string();
        let bad = |at: usize, field: &str, message: String| Error::Invalid {
            path: path.to_path_buf(),
            loc: Some(text::location(&source, at)),
            field: field.to_string(),
            message,
        };
        // The axes, as written; then serde reads the rest with the axes blanked out (spaces,
        // newlines kept, so that its error places stay true).
        let root = text::root(&source).and_then(|r| text::fields(&source, r).map(|f| (r, f)));
        let mut axes_src: Vec<(String, usize, Vec<AxisValue>)> = Vec::new();
        let mut blanked = source.clone();
        if let Some((_, fields)) = &root
            && let Some(f) = fields.iter().find(|f| f.key == "axes")
        {
            let open = text::bracket_of(&source, f.value)
                .filter(|&o| source.as_bytes()[o] == b'{')
                .ok_or_else(|| {
                    bad(
                        f.value.start,
                        "axes",
                        "must be a map { \"field.path\": [values], ... }".into(),
                    )
                })?;
            let entries = text::fields(&source, open)
                .ok_or_else(|| bad(open, "axes", "is not a well-formed map".into()))?;
            for e in entries {
                if axes_src.iter().any(|(p, _, _)| *p == e.key) {
                    return Err(bad(e.key_at, "axes", format!("`{}` is given twice", e.key)));
                }
                let field = format!("axes[\"{}\"]", e.key);
                let values =
                    axes::parse_axis(&source, e.value).map_err(|(at, m)| bad(at, &field, m))?;
                axes_src.push((e.key.clone(), e.key_at, values));
            }
            // Blank the map's inside, keeping newlines, so that serde's places stay true.
            let inner: String = source[open + 1..f.value.end - 1]
                .chars()
                .map(|c| if c == '\n' { '\n' } else { ' ' })
                .collect();
            blanked.replace_range(open + 1..f.value.end - 1, &inner);
        }
        // `sim.seed` as an axis is the seeds, listed.
        let mut axis_seeds = None;
        if let Some(k) = axes_src.iter().position(|(p, _, _)| p == "sim.seed") {
            let (_, at, values) = axes_src.remove(k);
            let mut seeds = Vec::with_capacity(values.len());
            for v in values {
                seeds.push(v.text.parse::<u64>().map_err(|_| {
                    bad(
                        v.at,
                        "axes[\"sim.seed\"]",
                        format!("a seed must be a whole number >= 0, got {}", v.text),
                    )
                })?);
            }
            axis_seeds = Some((at, seeds));
        }
        let file: SweepFile = scene_options()
            .from_str(&blanked)
            .map_err(|e| crate::scene::load::parse_error(path, e))?;
        let name_at = root
            .as_ref()
            .and_then(|(_, f)| f.iter().find(|f| f.key == "name").map(|f| f.value.start))
            .unwrap_or(0);
        if file.name.is_empty()
            || file.name.len() > 255
            || file.name.contains(['/', '\\'])
            || file.name.chars().any(char::is_control)
            || file.name == "."
            || file.name == ".."
        {
            return Err(bad(
                name_at,
                "name",
                "must be 1 to 255 bytes with no `/`, `\\` or control characters (it names the output folder)".into(),
            ));
        }
        let seeds: Vec<u64> = match file.seeds {
            Some((a, b)) if b > a => (a..b).collect(),
            Some((a, b)) => {
                let at = root
                    .as_ref()
                    .and_then(|(_, f)| f.iter().find(|f| f.key == "seeds").map(|f| f.value.start))
                    .unwrap_or(0);
                return Err(bad(
                    at,
                    "seeds",
                    format!("(start, end) must have end > start, got ({a}, {b})"),
                ));
            }
            None => Vec::new(),
        };
        let scene_path = path.parent().unwrap_or(Path::new("")).join(&file.scene);
        let scene = crate::scene::load_file(&scene_path)?;
        let seeds = if seeds.is_empty() {
            vec![scene.sim.seed]
        } else {
            seeds
        };
        let seeds = match axis_seeds {
            Some((at, _)) if file.seeds.is_some() => {
                return Err(bad(
                    at,
                    "axes[\"sim.seed\"]",
                    "conflicts with `seeds`: give the seeds in one of them".into(),
                ));
            }
            Some((_, s)) => s,
            None => seeds,
        };
        let plan = Plan {
            name: file.name,
            scene: file.scene,
            axes: axes_src
                .iter()
                .map(|(p, _, v)| Axis {
                    path: p.clone(),
                    values: v.iter().map(|v| v.text.clone()).collect(),
                })
                .collect(),
            seeds,
        };
        if plan.len() > MAX_RUNS {
            return Err(Error::Limit {
                path: path.to_path_buf(),
                loc: None,
                field: "axes".into(),
                message: format!("{} runs, at most {MAX_RUNS}", plan.len()),
            });
        }
        let sweep = Sweep {
            path: path.to_path_buf(),
            plan,
            scene_path,
            base: scene_text(&scene)?,
            value_at: axes_src
                .iter()
                .map(|(_, _, v)| v.iter().map(|v| v.at).collect())
                .collect(),
            source,
        };
        // Every value on its own first, so that a bad one is named alone; then every
        // combination (fields may be valid alone and not together).
        for (k, axis) in sweep.plan.axes.iter().enumerate() {
            for (i, v) in axis.values.iter().enumerate() {
                let text = axes::set_path(&sweep.base, &axis.path, v)
                    .map_err(|m| sweep.value_error(k, i, m))?;
                sweep.parse(&text, Some((k, i)))?;
            }
        }
        let mut index = vec![0usize; sweep.plan.axes.len()];
        if !index.is_empty() {
            'combos: loop {
                sweep.scene_for(&index, sweep.plan.seeds[0])?;
                for k in (0..index.len()).rev() {
                    index[k] += 1;
                    if index[k] < sweep.plan.axes[k].values.len() {
                        continue 'combos;
                    }
                    index[k] = 0;
                }
                break;
            }
        }
        Ok(sweep)
    }

    fn value_error(&self, axis: usize, value: usize, message: String) -> Error {
        let a = &self.plan.axes[axis];
        Error::Invalid {
            path: self.path.clone(),
            loc: Some(text::location(&self.source, self.value_at[axis][value])),
            field: format!("axes[\"{}\"] = {}:", a.path, a.values[value]),
            message,
        }
    }

    /// Parses and validates a scene text made from the base; `one` names the single value
    /// being checked (errors then point at it), else the combination is named.
    fn parse(&self, text: &str, one: Option<(usize, usize)>) -> Result<SceneDef> {
        let place = |message: String| match one {
            Some((k, i)) => self.value_error(k, i, message),
            None => Error::Invalid {
                path: self.path.clone(),
                loc: None,
                field: "axes".into(),
                message,
            },
        };
        let scene: SceneDef = scene_options()
            .from_str(text)
            .map_err(|e| place(format!("does not fit the field: {}", e.code)))?;
        crate::scene::validate::validate(&scene)
            .map_err(|v| place(format!("{} {}", v.field, v.message)))?;
        Ok(scene)
    }

    /// The scene of one run: the base with each axis's value set, and the seed.
    pub fn scene_for(&self, index: &[usize], seed: u64) -> Result<SceneDef> {
        let mut text = self.base.clone();
        for (k, (axis, &i)) in self.plan.axes.iter().zip(index).enumerate() {
            text = axes::set_path(&text, &axis.path, &axis.values[i])
                .map_err(|m| self.value_error(k, i, m))?;
        }
        let mut scene = self.parse(&text, None).map_err(|e| match e {
            Error::Invalid { path, message, .. } => {
                let combo: Vec<String> = self
                    .plan
                    .params(index)
                    .iter()
                    .map(|(p, v)| format!("{p} = {v}"))
                    .collect();
                Error::Invalid {
                    path,
                    loc: None,
                    field: format!("the combination {}:", combo.join(", ")),
                    message,
                }
            }
            e => e,
        })?;
        scene.sim.seed = seed;
        Ok(scene)
    }
}

#[cfg(test)]
mod tests;
