//! Monte Carlo robustness studies: how often does a plan still work, and what does it cost, when
//! the world is not the model?
//!
//! Run `i` of a study with seed `S` draws everything from its own seed `mix(S ^ mix(i))`
//! ([`models::rng::mix`]), so results depend neither on `--jobs` nor on the order runs finish:
//! a target layout (from the scenario's generator), a true current (amplitude and pattern
//! errors, a gust, a random flow), position-measurement noise, Rician fading on the link (a
//! process correlated slot to slot, with the replanner's channel state and outage target), and
//! a weaker USV drive; the ranges come from the scenario's `[monte_carlo]` table. Each run
//! plans, flies closed loop (and open loop with `--compare-open-loop`), and yields one row of
//! `runs.csv`; a run whose planning fails is a row with its error. Finished rows are appended
//! to `runs.csv.part` at once, so an interrupted study resumes (`--resume`) without redoing or
//! losing them; at the end `runs.csv` is written sorted by run, and `summary.json` and
//! `overrun.svg` beside it. `--shard I/N` runs every N-th run from I, and [`merge`] combines
//! shard folders into the study a single machine would write.
//!
//! Every folder also gets `study.json` ([`StudyMeta`]) before its first run: the study's
//! definition, the run count, the seed and the shard. With it [`merge`] names every shard that
//! is missing, never started or did not finish (and merges nothing then), and `--resume`
//! refuses a folder that holds another study.
//!
//! Wall-clock times go to `timings.csv` (each run's planning, closed-loop and replan times) and
//! `timings.json` (their mean, median, 95th percentile and maximum, [`TimingSummary`]), never
//! into `runs.csv` or `summary.json`: those two are the same for any `--jobs`, shard split,
//! resume or machine, and the tests and the Slurm test compare them byte for byte.
//!
//! The files by role: `draw` (what each run draws: the study's definition), `run` (the
//! execution), `files` (reading and writing the files), `summary` (their
//! statistics), `identity` (`study.json`) and `merge`.
//!
//! ```no_run
//! use sim::monte_carlo::{StudyOptions, study};
//! let def = scenarios::builtin("paper-default")?;
//! let options = StudyOptions {
//!     runs: 20,
//!     seed: 1,
//!     out: "out/paper-default/monte-carlo".into(),
//!     ..StudyOptions::default()
//! };
//! let summary = study(&def, &options)?;
//! println!("success rate {:.1}%", 100.0 * summary.success_rate);
//! if let Some(t) = &summary.timings {
//!     println!("planning: p50 {:.0} ms, max {:.0} ms", t.plan_ms.p50, t.plan_ms.max);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod draw;
mod files;
mod identity;
mod merge;
mod run;
mod summary;

use std::path::PathBuf;

pub use draw::{Draw, draw, faults_of, run_seed, run_setup};
pub use files::{PART_FILE, RUNS_FILE, TIMING_SUMMARY_FILE, TIMINGS_FILE};
pub use identity::{STUDY_FILE, StudyDefinition, StudyMeta, read_meta};
pub use merge::{MergeError, ShardProblem, merge};
pub use run::{Row, run_one, study};
pub use summary::{
    OpenLoopSummary, Stats, StudyLink, StudySummary, StudyTiming, TimeStats, TimingSummary,
    summarize,
};

/// Options of a study.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StudyOptions {
    /// Number of runs of the whole study.
    pub runs: usize,
    /// Worker threads.
    pub jobs: usize,
    /// Study seed: run `i` draws from [`run_seed`]`(seed, i)`.
    pub seed: u64,
    /// Also fly every plan open loop.
    pub compare_open_loop: bool,
    /// `(I, N)`: only runs `i` with `i % N == I`.
    pub shard: Option<(usize, usize)>,
    /// Keep the finished rows of an earlier, interrupted study in the same folder.
    pub resume: bool,
    /// Output folder.
    pub out: PathBuf,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
}

impl Default for StudyOptions {
    /// `sim monte-carlo`'s defaults: 100 runs, seed 1, every core, closed loop only, a whole
    /// study in `out/monte-carlo`, no progress bar.
    fn default() -> Self {
        StudyOptions {
            runs: 100,
            jobs: crate::default_jobs(),
            seed: 1,
            compare_open_loop: false,
            shard: None,
            resume: false,
            out: PathBuf::from("out").join("monte-carlo"),
            progress: false,
        }
    }
}
