//! Shards: which runs of a sweep this process takes. A run goes to shard `id % N` (its id's
//! 64 bits as a number), so shards stay balanced, every run is in exactly one shard, and a
//! run lands in the same shard however often the sweep is started.
//!
//! The index counts from 0. Without `--shard I/N` it comes from the cluster's variables, in
//! this order: Slurm (`SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`, less
//! `SLURM_ARRAY_TASK_MIN` and divided by `SLURM_ARRAY_TASK_STEP`, so `--array=1-8` and
//! `--array=0-14:2` work), Kubernetes Indexed Jobs (`JOB_COMPLETION_INDEX`, with
//! `--shard-count` as Kubernetes gives no count), AWS Batch (`AWS_BATCH_JOB_ARRAY_INDEX`,
//! `AWS_BATCH_JOB_ARRAY_SIZE`), Google Cloud Batch (`BATCH_TASK_INDEX`, `BATCH_TASK_COUNT`).
//! None of them: one shard, every run.

use crate::error::{Error, Result};

/// This process's share of a sweep: shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0 ..= count - 1.
    pub index: u64,
    /// At least 1.
    pub count: u64,
}

impl Shard {
    /// Every run.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// True when the run with this id is this shard's.
    pub fn owns(&self, id: &str) -> bool {
        match u64::from_str_radix(id, 16) {
            Ok(v) => v % self.count == self.index,
            // Not an id of ours: fall back to its hash, so that it still lands in one shard.
            Err(_) => super::fnv1a64(id.as_bytes()) % self.count == self.index,
        }
    }

    /// Parses `I/N` (I from 0).
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = |m: String| Error::Arg {
            arg: "--shard",
            message: m,
        };
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| bad(format!("expected I/N (I from 0 to N-1), got `{s}`")))?;
        let num = |v: &str, what: &str| {
            v.trim()
                .parse::<u64>()
                .map_err(|_| bad(format!("{what} must be a whole number, got `{v}`")))
        };
        Shard::new(num(i, "I")?, num(n, "N")?).map_err(bad)
    }

    fn new(index: u64, count: u64) -> std::result::Result<Shard, String> {
        if count == 0 {
            return Err("the shard count must be at least 1".into());
        }
        if index >= count {
            return Err(format!(
                "the shard index counts from 0 and must be below the count {count}, got {index}"
            ));
        }
        Ok(Shard { index, count })
    }

    /// The shard from `--shard`, else from the environment (`env` looks a variable up), else
    /// [`Shard::ALL`]. `shard_count` is `--shard-count`, for Kubernetes.
    pub fn resolve(
        flag: Option<&str>,
        shard_count: Option<u64>,
        env: impl Fn(&str) -> Option<String>,
    ) -> Result<Shard> {
        if let Some(f) = flag {
            if shard_count.is_some() {
                return Err(Error::Arg {
                    arg: "--shard-count",
                    message: "is for JOB_COMPLETION_INDEX; --shard I/N already gives the count"
                        .into(),
                });
            }
            return Shard::parse(f);
        }
        let var = |name: &'static str| -> Result<Option<u64>> {
            match env(name) {
                None => Ok(None),
                Some(v) if v.trim().is_empty() => Ok(None),
                Some(v) => v.trim().parse::<u64>().map(Some).map_err(|_| Error::Arg {
                    arg: name,
                    message: format!("must be a whole number, got `{v}`"),
                }),
            }
        };
        let need = |name: &'static str, with: &str| -> Result<u64> {
            var(name)?.ok_or_else(|| Error::Arg {
                arg: name,
                message: format!("is not set, but {with} is: the shard count is unknown"),
            })
        };
        let checked = |arg: &'static str, i: u64, n: u64| {
            Shard::new(i, n).map_err(|m| Error::Arg { arg, message: m })
        };
        if let Some(id) = var("SLURM_ARRAY_TASK_ID")? {
            let count = need("SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID")?;
            let min = var("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = var("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            let off = id.checked_sub(min).ok_or_else(|| Error::Arg {
                arg: "SLURM_ARRAY_TASK_ID",
                message: format!("{id} is below SLURM_ARRAY_TASK_MIN {min}"),
            })?;
            if off % step != 0 {
                return Err(Error::Arg {
                    arg: "SLURM_ARRAY_TASK_ID",
                    message: format!("{id} is not on the array's grid (min {min}, step {step})"),
                });
            }
            return checked("SLURM_ARRAY_TASK_ID", off / step, count);
        }
        if let Some(i) = var("JOB_COMPLETION_INDEX")? {
            let n = shard_count.ok_or_else(|| Error::Arg {
                arg: "--shard-count",
                message: "is needed with JOB_COMPLETION_INDEX (Kubernetes gives no count): \
                          pass the Job's completions"
                    .into(),
            })?;
            return checked("JOB_COMPLETION_INDEX", i, n);
        }
        if let Some(i) = var("AWS_BATCH_JOB_ARRAY_INDEX")? {
            let n = need("AWS_BATCH_JOB_ARRAY_SIZE", "AWS_BATCH_JOB_ARRAY_INDEX")?;
            return checked("AWS_BATCH_JOB_ARRAY_INDEX", i, n);
        }
        if let Some(i) = var("BATCH_TASK_INDEX")? {
            let n = need("BATCH_TASK_COUNT", "BATCH_TASK_INDEX")?;
            return checked("BATCH_TASK_INDEX", i, n);
        }
        if shard_count.is_some() {
            return Err(Error::Arg {
                arg: "--shard-count",
                message: "is for JOB_COMPLETION_INDEX, which is not set".into(),
            });
        }
        Ok(Shard::ALL)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn every_run_is_in_exactly_one_shard_and_shards_balance() {
        let ids: Vec<String> = (0..3000u64)
            .map(|s| super::super::run_id(&[("human.speed", "1.0")], s))
            .collect();
        for n in 1..=37u64 {
            let mut sizes = vec![0usize; n as usize];
            for id in &ids {
                let owners: Vec<u64> = (0..n)
                    .filter(|&i| Shard { index: i, count: n }.owns(id))
                    .collect();
                assert_eq!(owners.len(), 1, "{id} in {owners:?} of {n}");
                sizes[owners[0] as usize] += 1;
            }
            let mean = ids.len() as f64 / n as f64;
            for (i, &s) in sizes.iter().enumerate() {
                // Binomial spread: within 5 standard deviations of the mean.
                let sd = (mean * (1.0 - 1.0 / n as f64)).sqrt();
                assert!(
                    (s as f64 - mean).abs() <= 5.0 * sd + 1.0,
                    "shard {i}/{n} has {s}, mean {mean}"
                );
            }
        }
    }

    #[test]
    fn shard_flag_is_zero_based_and_checked() {
        assert_eq!(Shard::parse("0/4").unwrap(), Shard { index: 0, count: 4 });
        assert_eq!(Shard::parse("3/4").unwrap(), Shard { index: 3, count: 4 });
        for bad in ["4/4", "1/0", "a/2", "2", "-1/3"] {
            let e = Shard::parse(bad).expect_err(bad);
            assert!(e.to_string().starts_with("argument --shard: "), "{e}");
        }
    }

    #[test]
    fn environment_fallbacks() {
        let r = |pairs: &[(&str, &str)], count| Shard::resolve(None, count, env(pairs));
        assert_eq!(r(&[], None).unwrap(), Shard::ALL);
        let s = |i, n| Shard { index: i, count: n };
        // Slurm, from 0, from an offset, with a step.
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(r(&slurm, None).unwrap(), s(2, 4));
        let offset = [
            ("SLURM_ARRAY_TASK_ID", "8"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "5"),
        ];
        assert_eq!(r(&offset, None).unwrap(), s(3, 4));
        let step = [
            ("SLURM_ARRAY_TASK_ID", "14"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ];
        assert_eq!(r(&step, None).unwrap(), s(7, 8));
        assert!(r(&[("SLURM_ARRAY_TASK_ID", "1")], None).is_err());
        let e = r(
            &[
                ("SLURM_ARRAY_TASK_ID", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_MIN", "2"),
            ],
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("below SLURM_ARRAY_TASK_MIN"), "{e}");
        // Kubernetes: the count from --shard-count.
        let k8s = [("JOB_COMPLETION_INDEX", "5")];
        assert_eq!(r(&k8s, Some(6)).unwrap(), s(5, 6));
        let e = r(&k8s, None).unwrap_err();
        assert!(e.to_string().contains("--shard-count"), "{e}");
        assert!(r(&k8s, Some(5)).is_err());
        // AWS Batch, Google Batch.
        let aws = [
            ("AWS_BATCH_JOB_ARRAY_INDEX", "0"),
            ("AWS_BATCH_JOB_ARRAY_SIZE", "3"),
        ];
        assert_eq!(r(&aws, None).unwrap(), s(0, 3));
        let gcp = [("BATCH_TASK_INDEX", "9"), ("BATCH_TASK_COUNT", "10")];
        assert_eq!(r(&gcp, None).unwrap(), s(9, 10));
        let e = r(
            &[("BATCH_TASK_INDEX", "x"), ("BATCH_TASK_COUNT", "2")],
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("BATCH_TASK_INDEX"), "{e}");
        // The flag wins over the environment.
        let f = Shard::resolve(Some("1/2"), None, env(&slurm)).unwrap();
        assert_eq!(f, s(1, 2));
        assert!(Shard::resolve(Some("1/2"), Some(2), env(&[])).is_err());
        assert!(r(&[], Some(3)).is_err());
    }
}
