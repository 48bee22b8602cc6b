//! How a row is judged, whatever its statement: the trend tests ([`rises`], [`falls`],
//! [`flat`], [`exceeds`]) with their tolerances, and the [`verdict`] over the layouts (the
//! statement true of the mean and of more than half the layouts). [`Samples`] draws a row's
//! per-layout numbers from what was measured; each row (`rows`) says what it samples and
//! states.

use super::measured::{Measured, PlanStats};
use crate::sweep::{Study, Values};
use serde::Serialize;

/// The least relative change (of the mean) called a rise or a fall: 1%.
pub const TREND_TOLERANCE: f64 = 0.01;

/// The largest relative range (max − min over the mean) called flat: 3%.
pub const FLAT_TOLERANCE: f64 = 0.03;

/// One row's result for one array.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// The statement is true of the mean over the layouts and of more than half of them.
    pub holds: bool,
    /// Our numbers (means over the layouts).
    pub ours: String,
    /// Layouts with every plan the row needs.
    pub layouts: usize,
    /// Of those, the layouts on which the statement is true.
    pub agree: usize,
    /// Layouts left out because a plan failed or did not verify.
    pub failed: usize,
}

/// Whether `a` exceeds `b` by more than [`TREND_TOLERANCE`] of their mean: "more", "longer",
/// "costs more" in every two-value row (smaller differences are ties of the planner).
pub fn exceeds(a: f64, b: f64) -> bool {
    a - b > TREND_TOLERANCE * ((a + b) / 2.0).abs()
}

/// Whether `points` (x, y), by increasing x, rise: the last y exceeds the first by more than
/// [`TREND_TOLERANCE`] of the mean and the least-squares slope is positive.
pub fn rises(points: &[(f64, f64)]) -> bool {
    trend(points).is_some_and(|(change, slope)| change > TREND_TOLERANCE && slope > 0.0)
}

/// Whether `points` fall: [`rises`] mirrored.
pub fn falls(points: &[(f64, f64)]) -> bool {
    trend(points).is_some_and(|(change, slope)| change < -TREND_TOLERANCE && slope < 0.0)
}

/// Whether the y values of `points` vary by at most [`FLAT_TOLERANCE`] of their mean.
pub fn flat(points: &[(f64, f64)]) -> bool {
    if points.is_empty() {
        return false;
    }
    let ys = points.iter().map(|p| p.1);
    let (lo, hi) = ys
        .clone()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    let mean = ys.sum::<f64>() / points.len() as f64;
    (hi - lo) <= FLAT_TOLERANCE * mean.abs()
}

/// (last − first) / |mean| and the least-squares slope, for two points or more.
fn trend(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len();
    if n < 2 || points.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
        return None;
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n as f64;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx == 0.0 || my == 0.0 {
        return None;
    }
    Some(((points[n - 1].1 - points[0].1) / my.abs(), sxy / sxx))
}

/// The verdict of a row from its per-layout samples (`None`: a plan missing on that layout):
/// `statement` is tried on each layout and on the element-wise mean, `describe` writes the
/// mean. The row holds when the statement is true of the mean and of more than half the layouts.
pub fn verdict(
    samples: &[Option<Vec<f64>>],
    statement: impl Fn(&[f64]) -> bool,
    describe: impl Fn(&[f64]) -> String,
) -> Verdict {
    let ok: Vec<&Vec<f64>> = samples.iter().flatten().collect();
    let failed = samples.len() - ok.len();
    let Some(first) = ok.first() else {
        return Verdict {
            holds: false,
            ours: "no verified plans".into(),
            layouts: 0,
            agree: 0,
            failed,
        };
    };
    let mean: Vec<f64> = (0..first.len())
        .map(|i| ok.iter().map(|s| s[i]).sum::<f64>() / ok.len() as f64)
        .collect();
    let agree = ok.iter().filter(|s| statement(s)).count();
    Verdict {
        holds: statement(&mean) && 2 * agree > ok.len(),
        ours: describe(&mean),
        layouts: ok.len(),
        agree,
        failed,
    }
}

/// A row's numbers on each of its layouts (`None`: a plan missing on that layout).
pub(super) type PerLayout = Vec<Option<Vec<f64>>>;

/// What a row is judged on: the measurement of one array, the row's layouts and the swept
/// values of each study.
pub(super) struct Samples<'a> {
    /// What was measured for the array.
    pub m: &'a Measured,
    /// The layout seeds of the row.
    pub seeds: &'a [u64],
    /// The swept values of a study.
    pub values: &'a dyn Fn(Study) -> Values,
}

impl Samples<'_> {
    fn per_layout(&self, sample: impl Fn(u64) -> Option<Vec<f64>>) -> PerLayout {
        self.seeds.iter().map(|&s| sample(s)).collect()
    }

    /// The x values of a study.
    pub fn xs(&self, study: Study) -> Vec<f64> {
        (self.values)(study).x
    }

    /// `what` of the three methods (proposed, sequential access, leader-follower).
    pub fn compared(&self, what: fn(&PlanStats) -> f64) -> PerLayout {
        self.per_layout(|seed| {
            self.m
                .compared(seed)
                .map(|c| c.iter().map(|s| what(s)).collect())
        })
    }

    /// `what` at two points of a study, (line, x) each.
    pub fn pair(
        &self,
        study: Study,
        line: [f64; 2],
        x: [f64; 2],
        what: fn(&PlanStats) -> f64,
    ) -> PerLayout {
        self.per_layout(|seed| {
            Some(vec![
                what(self.m.at(study, line[0], x[0], seed)?),
                what(self.m.at(study, line[1], x[1], seed)?),
            ])
        })
    }

    /// `what` along one line of a study, by its x values.
    pub fn series(&self, study: Study, line: f64, what: fn(&PlanStats) -> f64) -> PerLayout {
        let xs = self.xs(study);
        self.per_layout(|seed| {
            xs.iter()
                .map(|&x| self.m.at(study, line, x, seed).map(what))
                .collect()
        })
    }

    /// `what` on every line and x of a study, line after line.
    pub fn grid(&self, study: Study, what: fn(&PlanStats) -> f64) -> PerLayout {
        let v = (self.values)(study);
        let (xs, lines) = (v.x, v.lines);
        self.per_layout(|seed| {
            lines
                .iter()
                .flat_map(|&l| xs.iter().map(move |&x| (l, x)))
                .map(|(l, x)| self.m.at(study, l, x, seed).map(what))
                .collect()
        })
    }
}
