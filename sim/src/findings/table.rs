//! The judged table: every row of the configuration judged for every array ([`judge`],
//! [`table`]), and the array under which the most rows hold. The table is what `findings.md`
//! and `findings.json` are written from.

use super::arrays::ArrayCase;
use super::config::Config;
use super::judging::{Samples, Verdict};
use super::measure::Measurement;
use super::measured::Measured;
use super::rows::Finding;
use serde::Serialize;
use std::collections::BTreeMap;

/// Judges one row for one array from what was measured.
pub fn judge(finding: Finding, m: &Measured, config: &Config) -> Verdict {
    let values = |study| config.values_of(study);
    let samples = Samples {
        m,
        seeds: config.layouts_of(finding),
        values: &values,
    };
    (finding.row().judge)(&samples)
}

/// One row of the table.
#[derive(Debug, Clone, Serialize)]
pub struct TableRow {
    /// Identifier ([`Finding::id`]).
    pub id: &'static str,
    /// The paper's statement.
    pub statement: &'static str,
    /// The paper's numbers.
    pub paper: &'static str,
    /// What "holds" means.
    pub rule: String,
    /// Layouts the row is measured on.
    pub layouts: usize,
    /// Per array name, the verdict.
    pub arrays: BTreeMap<&'static str, Verdict>,
}

/// The findings table.
#[derive(Debug, Clone, Serialize)]
pub struct Table {
    /// The configuration's name.
    pub config: &'static str,
    /// Base scenario.
    pub scenario: String,
    /// The arrays, in column order.
    pub arrays: Vec<ArrayCase>,
    /// Layout seeds of the comparison and single-change rows.
    pub layouts: Vec<u64>,
    /// Layout seeds of the line studies.
    pub line_layouts: Vec<u64>,
    /// Plans made.
    pub plans: usize,
    /// The rows.
    pub rows: Vec<TableRow>,
    /// The array under which the most rows hold (the first of a tie).
    pub best_array: &'static str,
}

/// Judges every row for every array.
pub fn table(m: &Measurement, scenario: &str) -> Table {
    let c = &m.config;
    let rows: Vec<TableRow> = c
        .findings
        .iter()
        .map(|&finding| TableRow {
            id: finding.id(),
            statement: finding.statement(),
            paper: finding.paper(),
            rule: finding.rule(),
            layouts: c.layouts_of(finding).len(),
            arrays: c
                .arrays
                .iter()
                .zip(&m.arrays)
                .map(|(a, measured)| (a.name, judge(finding, measured, c)))
                .collect(),
        })
        .collect();
    let holding = |name: &str| rows.iter().filter(|r| r.arrays[name].holds).count();
    let best_array = c
        .arrays
        .iter()
        .map(|a| a.name)
        .fold(None, |best: Option<&'static str>, a| match best {
            Some(b) if holding(b) >= holding(a) => Some(b),
            _ => Some(a),
        })
        .unwrap_or("vertical");
    Table {
        config: c.name,
        scenario: scenario.to_string(),
        arrays: c.arrays.clone(),
        layouts: c.layouts.clone(),
        line_layouts: c.line_layouts.clone(),
        plans: m.plans,
        rows,
        best_array,
    }
}

impl Table {
    /// Rows that hold under an array.
    pub fn holding(&self, array: &str) -> usize {
        self.rows
            .iter()
            .filter(|r| r.arrays.get(array).is_some_and(|v| v.holds))
            .count()
    }
}
