//! Merging a study's shards: the folders of `--shard I/N` runs combined into the files one
//! process running the whole study writes.

use super::files::{self, PART_FILE, RUNS_FILE, TIMINGS_FILE, TimingLine};
use super::identity::{STUDY_FILE, StudyMeta, read_meta};
use super::summary::StudySummary;
use crate::output::write_json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Why a shard keeps a study from being merged.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ShardProblem {
    /// A folder given that holds no study (no `study.json`): the shard never started, or the
    /// folder is not a study's.
    NotStarted {
        /// The folder.
        dir: PathBuf,
    },
    /// A shard that started and did not finish (`runs.csv.part` is there, or `runs.csv` is not):
    /// killed, timed out, or still running. `--resume` finishes it.
    Unfinished {
        /// The folder.
        dir: PathBuf,
        /// `(I, N)`.
        shard: (usize, usize),
        /// Its runs that finished.
        done: usize,
        /// Its runs.
        expected: usize,
    },
    /// A shard of the study that none of the folders given holds.
    NotGiven {
        /// `(I, N)`.
        shard: (usize, usize),
    },
}

impl std::fmt::Display for ShardProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShardProblem::NotStarted { dir } => {
                write!(f, "{}: not started (no {STUDY_FILE})", dir.display())?;
                if !dir.exists() {
                    write!(f, ", no such folder")?;
                }
                Ok(())
            }
            ShardProblem::Unfinished {
                dir,
                shard: (i, n),
                done,
                expected,
            } => write!(
                f,
                "{} (shard {i}/{n}): {done} of {expected} runs, interrupted or still running \
                 (finish it with --resume)",
                dir.display()
            ),
            ShardProblem::NotGiven { shard: (i, n) } => {
                write!(f, "shard {i}/{n}: in none of the folders given")
            }
        }
    }
}

/// Why shard folders were not merged. Nothing is written in either case.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MergeError {
    /// The study is not complete: these shards are missing or unfinished.
    #[error("not merged, the study is incomplete: {}", list(.0))]
    Incomplete(Vec<ShardProblem>),
    /// The folders cannot make one study: unreadable, of different studies, or overlapping.
    #[error("{0}")]
    Invalid(String),
}

fn list(problems: &[ShardProblem]) -> String {
    problems
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// Merges shard folders into one study: `runs.csv`, `summary.json`, `overrun.svg` and
/// `study.json` in `out`, the files one process running the whole study writes, and
/// `timings.csv` and `timings.json` of the shards' timings together.
///
/// Every shard `0..N` of the study must be given and finished; otherwise nothing is written and
/// the error lists each missing or unfinished shard ([`MergeError::Incomplete`]). Folders of
/// different studies (scenario, runs, seed, shard count), two folders of one shard, and a row
/// that does not belong to its shard are [`MergeError::Invalid`].
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<StudySummary, MergeError> {
    let mut problems = Vec::new();
    let mut study: Option<(StudyMeta, &Path)> = None;
    let mut given: BTreeMap<usize, &Path> = BTreeMap::new();
    let mut rows_of_all = BTreeMap::new();
    let mut timings: BTreeMap<usize, TimingLine> = BTreeMap::new();
    for d in dirs {
        let Some(meta) = read_meta(d).map_err(MergeError::Invalid)? else {
            if d.join("runs.csv").exists() {
                return Err(MergeError::Invalid(format!(
                    "{}: runs.csv without {STUDY_FILE} (written by an older sim?): rerun the shard",
                    d.display()
                )));
            }
            problems.push(ShardProblem::NotStarted { dir: d.clone() });
            continue;
        };
        match &study {
            Some((first, first_dir)) => {
                if let Some((field, a, b)) = first.difference(&meta, false) {
                    return Err(MergeError::Invalid(format!(
                        "{} and {} are not shards of one study: {field} {a} and {b}",
                        first_dir.display(),
                        d.display()
                    )));
                }
            }
            None => study = Some((meta.clone(), d)),
        }
        let shard = meta.shard_or_whole();
        if let Some(other) = given.insert(shard.0, d) {
            return Err(MergeError::Invalid(format!(
                "shard {}/{} is in two folders: {} and {}",
                shard.0,
                shard.1,
                other.display(),
                d.display()
            )));
        }
        let read = |name: &str, part: bool| -> Result<_, MergeError> {
            let path = d.join(name);
            match files::read_if_there(&path).map_err(MergeError::Invalid)? {
                Some(text) => files::read_runs(&text, part, &path)
                    .map(Some)
                    .map_err(MergeError::Invalid),
                None => Ok(None),
            }
        };
        // A study rewrites `runs.csv.part` with every row it keeps before its first run and
        // removes it after writing `runs.csv`: while it is there, it holds the finished rows.
        let (csv, part) = (read(RUNS_FILE, false)?, read(PART_FILE, true)?);
        let expected: Vec<usize> = meta.expected_runs().collect();
        let unfinished = csv.is_none() || part.is_some();
        let rows = part.or(csv).unwrap_or_default();
        if let Some(run) = rows.keys().find(|r| expected.binary_search(r).is_err()) {
            return Err(MergeError::Invalid(format!(
                "{}: run {run} is not one of shard {}/{} of a {}-run study",
                d.display(),
                shard.0,
                shard.1,
                meta.runs
            )));
        }
        if unfinished || rows.len() < expected.len() {
            problems.push(ShardProblem::Unfinished {
                dir: d.clone(),
                shard,
                done: rows.len(),
                expected: expected.len(),
            });
            continue;
        }
        let timings_path = d.join(TIMINGS_FILE);
        if let Some(text) = files::read_if_there(&timings_path).map_err(MergeError::Invalid)? {
            timings.extend(files::read_timings(&text, &timings_path).map_err(MergeError::Invalid)?);
        }
        rows_of_all.extend(rows);
    }
    if let Some((meta, _)) = &study {
        let n = meta.shard_or_whole().1;
        problems.extend(
            (0..n)
                .filter(|k| !given.contains_key(k))
                .map(|k| ShardProblem::NotGiven { shard: (k, n) }),
        );
    }
    let Some((meta, _)) = study else {
        return Err(if problems.is_empty() {
            MergeError::Invalid("no shard folder given".to_string())
        } else {
            MergeError::Incomplete(problems)
        });
    };
    if !problems.is_empty() {
        return Err(MergeError::Incomplete(problems));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| MergeError::Invalid(format!("{}: {e}", out.display())))?;
    let merged = StudyMeta {
        shard: None,
        ..meta
    };
    write_json(&out.join(STUDY_FILE), &merged).map_err(|e| MergeError::Invalid(e.to_string()))?;
    files::finish(out, &merged.scenario, &rows_of_all, &timings).map_err(MergeError::Invalid)
}
