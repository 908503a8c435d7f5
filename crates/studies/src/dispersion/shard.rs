//! Which runs a shard flies.
//!
//! Shard `k` of `n` (k from 0) flies the contiguous runs
//! `⌊k R / n⌋ .. ⌊(k + 1) R / n⌋` of a campaign of `R` runs. The shard comes
//! from `--shard K/N`, else from the job array's environment:
//!
//! * Slurm job arrays: `SLURM_ARRAY_TASK_ID`, and the task count from
//!   `SLURM_ARRAY_TASK_COUNT` or `SLURM_ARRAY_TASK_MAX −
//!   SLURM_ARRAY_TASK_MIN + 1`; the index is `ID − MIN` (an array
//!   `--array=1-4` gives shards 0..3). Arrays with a step other than 1
//!   (`SLURM_ARRAY_TASK_STEP`) are refused: their task ids are not a
//!   contiguous range.
//! * Kubernetes indexed Jobs: `JOB_COMPLETION_INDEX`, with the shard count
//!   stated by `--shards N` (the Job's `completions`; Kubernetes does not
//!   export it).
//!
//! With neither, the whole campaign is one shard.

use serde::{Deserialize, Serialize};

/// Shard `index` of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// From 0.
    pub index: u64,
    /// At least 1.
    pub count: u64,
}

impl Shard {
    /// The whole campaign.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Its runs of a campaign of `runs`: `first..end`.
    pub fn range(&self, runs: u64) -> (u64, u64) {
        let at = |k: u64| ((k as u128 * runs as u128) / self.count as u128) as u64;
        (at(self.index), at(self.index + 1))
    }

    /// Parses `K/N` (0 ≤ K < N).
    pub fn parse(s: &str) -> Result<Shard, String> {
        let expected = || format!("K/N with 0 ≤ K < N (shard K of N, from 0), found `{s}`");
        let (k, n) = s.split_once('/').ok_or_else(expected)?;
        let (index, count) =
            (k.trim().parse::<u64>().map_err(|_| expected())?, n.trim().parse::<u64>().map_err(|_| expected())?);
        if count == 0 || index >= count {
            return Err(expected());
        }
        Ok(Shard { index, count })
    }

    /// The shard of a job array, from the environment `var` (see the module
    /// documentation); `shards`: the count stated by `--shards`. `Ok(None)`:
    /// not in a job array.
    pub fn from_env(var: &dyn Fn(&str) -> Option<String>, shards: Option<u64>) -> Result<Option<Shard>, String> {
        let num = |name: &str| -> Result<Option<u64>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) => {
                    v.trim().parse::<u64>().map(Some).map_err(|_| format!("{name}: a whole number ≥ 0, found `{v}`"))
                }
            }
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            if let Some(step) = num("SLURM_ARRAY_TASK_STEP")?
                && step != 1
            {
                return Err(format!(
                    "SLURM_ARRAY_TASK_STEP = {step}: submit the array with consecutive task ids (--array=0-N), or give --shard"
                ));
            }
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let count = match (num("SLURM_ARRAY_TASK_COUNT")?, num("SLURM_ARRAY_TASK_MAX")?) {
                (Some(c), _) => c,
                (None, Some(max)) if max >= min => max - min + 1,
                _ => return Err("SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT nor SLURM_ARRAY_TASK_MAX: give --shard".into()),
            };
            let count = shards.unwrap_or(count);
            if id < min || id - min >= count || count == 0 {
                return Err(format!(
                    "SLURM_ARRAY_TASK_ID = {id} is not in the array's {count} tasks from SLURM_ARRAY_TASK_MIN = {min}"
                ));
            }
            return Ok(Some(Shard { index: id - min, count }));
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let Some(count) = shards else {
                return Err("JOB_COMPLETION_INDEX is set (a Kubernetes indexed Job): give the shard count with --shards N (the Job's completions)".into());
            };
            if index >= count {
                return Err(format!("JOB_COMPLETION_INDEX = {index} is not below --shards {count}"));
            }
            return Ok(Some(Shard { index, count }));
        }
        if let Some(n) = shards {
            return Err(format!(
                "--shards {n} is the shard count of a Kubernetes indexed Job, but JOB_COMPLETION_INDEX is not set: \
                 outside such a Job give --shard K/{n}"
            ));
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| pairs.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
    }

    #[test]
    fn shards_split_the_runs_without_gap_or_overlap() {
        for (runs, n) in [(10u64, 3u64), (1000, 7), (3, 4), (1, 1)] {
            let mut next = 0;
            for k in 0..n {
                let (a, b) = Shard { index: k, count: n }.range(runs);
                assert_eq!(a, next);
                assert!(b >= a);
                next = b;
            }
            assert_eq!(next, runs);
        }
    }

    #[test]
    fn parse_and_environment() {
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
        for bad in ["4/4", "1", "a/2", "0/0", "-1/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let slurm = [("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_MAX", "4")];
        assert_eq!(Shard::from_env(&env(&slurm), None), Ok(Some(Shard { index: 2, count: 4 })));
        let counted = [("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert_eq!(Shard::from_env(&env(&counted), None), Ok(Some(Shard { index: 0, count: 4 })));
        let stepped = [("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_COUNT", "4"), ("SLURM_ARRAY_TASK_STEP", "2")];
        assert!(Shard::from_env(&env(&stepped), None).unwrap_err().contains("SLURM_ARRAY_TASK_STEP"));
        let k8s = [("JOB_COMPLETION_INDEX", "1")];
        assert_eq!(Shard::from_env(&env(&k8s), Some(3)), Ok(Some(Shard { index: 1, count: 3 })));
        assert!(Shard::from_env(&env(&k8s), None).unwrap_err().contains("--shards"));
        assert_eq!(Shard::from_env(&env(&[]), None), Ok(None));
        // --shards outside an indexed Job was ignored without a word
        let e = Shard::from_env(&env(&[]), Some(4)).unwrap_err();
        assert!(e.contains("JOB_COMPLETION_INDEX is not set") && e.contains("--shard K/4"), "{e}");
    }
}
