//! `sim findings`: the findings of the paper's Section VI, measured side by side for several
//! array geometries, each with the paper's statement and numbers beside ours and whether it
//! holds.
//!
//! The paper's array (a vertical ULA, `docs/model.md` §3) sees only the distance to a point, so
//! targets at one distance cannot be separated and the proposed method's clusters lose their
//! point; with an array that resolves azimuth (horizontal ULA, planar arrays) they come back.
//! This module says, row by row, which of the paper's claims follow from its model and which
//! depend on the array.
//!
//! Every plan goes through the existing machinery: the comparison rows through
//! [`crate::compare::compare`] (all three methods, verified), the trend rows through the
//! sweep's points ([`crate::sweep::points`]) planned and verified by
//! [`crate::sweep::plan_point`]. Each row is measured on several target layouts of the base
//! scenario's generator (`paper-default`: seeds 1, 2, ...), and a row **holds** when its
//! statement is true of the mean over the layouts and of more than half the single layouts
//! ([`verdict`]). What each statement means in numbers is [`Finding::rule`]; the judging
//! ([`judge`]) works on the measured numbers alone, so it is tested without planning.
//!
//! Identical scenarios are planned once (the `p_max = 20 W` point of the power study is the
//! base scenario, and so are `K = 15`, `σ = 50 m` and `Γ_c = 13`, `Γ_s^total = 12 dB`), and a
//! plan that fails or does not verify leaves its layout out of the rows that need it (the
//! `failed` count says how many).
//!
//! The files by role: `rows` (the study's definition: [`ROWS`], one [`FindingRow`] per
//! finding with its statement, its numbers, its rule, what it needs and how it is judged),
//! `arrays` and `config` (the rest of the definition: the arrays and what a run measures),
//! `measure` (the execution), `measured` (what it yields), `judging` (the trend tests and the
//! verdict), `table` (every row judged for every array) and `files` (`findings.md`,
//! `findings.json`, the pictures and reading a table back).

mod arrays;
mod config;
mod files;
mod judging;
mod measure;
mod measured;
mod rows;
mod table;
#[cfg(test)]
mod tests;

pub use arrays::{ARRAYS, ArrayCase};
pub use config::Config;
pub use files::{holding_rows, write, write_pictures};
pub use judging::{FLAT_TOLERANCE, TREND_TOLERANCE, Verdict, exceeds, falls, flat, rises, verdict};
pub use measure::{Measurement, measure};
pub use measured::{Measured, PlanOutcome, PlanStats, PointKey};
pub use rows::{
    Finding, FindingRow, GAMMA_S_LINES_DB, Need, PAPER_ENERGY_KJ, ROWS, SAVING_FRACTION,
};
pub use table::{Table, TableRow, judge, table};
