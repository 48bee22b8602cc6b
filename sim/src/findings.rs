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

use crate::sweep::{self, Point, Study, Values};
use models::{ArrayGeometry, Scenario};
use planner::{Method, Mission, VerifyReport};
use rayon::prelude::*;
use scenarios::{Definition, TargetLayout};
use serde::Serialize;
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::Path;

/// An array geometry of the study, with its antenna count `M`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ArrayCase {
    /// Name in the tables and on the command line (`vertical`, `horizontal`, `planar-2x2`, ...).
    pub name: &'static str,
    /// The geometry.
    pub geometry: ArrayGeometry,
    /// `M`, the number of elements.
    pub antennas: usize,
}

/// The arrays of the study: the paper's vertical ULA, the horizontal ULA and a planar array of
/// the same four elements, and a bigger planar array of sixteen. The channel gains stay those of
/// the base scenario, so the 4x4 array's sensing reach `D_s ∝ √M` doubles (`docs/model.md` §6).
pub const ARRAYS: [ArrayCase; 4] = [
    ArrayCase {
        name: "vertical",
        geometry: ArrayGeometry::Vertical,
        antennas: 4,
    },
    ArrayCase {
        name: "horizontal",
        geometry: ArrayGeometry::Horizontal,
        antennas: 4,
    },
    ArrayCase {
        name: "planar-2x2",
        geometry: ArrayGeometry::Planar { x: 2, y: 2 },
        antennas: 4,
    },
    ArrayCase {
        name: "planar-4x4",
        geometry: ArrayGeometry::Planar { x: 4, y: 4 },
        antennas: 16,
    },
];

impl ArrayCase {
    /// The array of [`ARRAYS`] with this name.
    pub fn by_name(name: &str) -> Option<ArrayCase> {
        ARRAYS.iter().copied().find(|a| a.name == name)
    }

    /// The scenario with this array.
    pub fn apply(&self, scenario: &mut Scenario) {
        scenario.params.array = self.geometry;
        scenario.params.antennas = self.antennas;
    }

    /// The label in tables: `vertical`, `planar 2x2`, ...
    pub fn label(&self) -> String {
        self.geometry.label()
    }
}

/// One finding of the paper's Section VI: a row of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Finding {
    /// The proposed method costs less than both baselines (Section VI-A).
    ProposedCheapest,
    /// Leader-follower costs less than sequential access (Section VI-A).
    BaselineOrder,
    /// The proposed method saves about as much against sequential access as the paper (30%).
    SavingVsSequential,
    /// The proposed method saves about as much against leader-follower as the paper (20%).
    SavingVsLeaderFollower,
    /// The proposed UAV visits fewer hover points than sequential access (the paper's reason).
    FewerHoverPoints,
    /// p_max = 15 W hovers longer than 20 W (Section VI-B).
    PmaxLongerHovers,
    /// p_max = 15 W has more hover points than 20 W (Section VI-B).
    PmaxMoreHoverPoints,
    /// More targets cost more energy (Section VI-C).
    KEnergy,
    /// More targets take longer (Section VI-C: 106 s at K = 32, 130 s at K = 56).
    KTime,
    /// A larger target spread σ costs more energy (Section VI-C).
    Sigma,
    /// A higher Γ_s needs more hover points (Section VI-D).
    GammaSMoreHoverPoints,
    /// A higher Γ_s puts the hover points closer to their targets (Section VI-D).
    GammaSCloser,
    /// A higher Γ_s gives shorter hovers at each point (Section VI-D).
    GammaSShorterHovers,
    /// At Γ_s = 1 dB energy falls with Z (Section VI-D).
    ZFallsAtLowGammaS,
    /// At Γ_s = 5 dB energy is flat in Z (Section VI-D).
    ZFlatAtHighGammaS,
    /// Energy rises with Γ_c (Section VI-D).
    GammaC,
    /// Energy rises with Γ_s^total (Section VI-D).
    GammaSTotal,
    /// Upstream costs more than downstream (Section VI-E: 87.20 against 62.34 kJ).
    Wave,
}

/// The paper's default-layout energies (kJ): proposed, sequential access, leader-follower.
pub const PAPER_ENERGY_KJ: [f64; 3] = [40.91, 58.06, 50.94];

/// The least relative change (of the mean) called a rise or a fall: 1%.
pub const TREND_TOLERANCE: f64 = 0.01;

/// The largest relative range (max − min over the mean) called flat: 3%.
pub const FLAT_TOLERANCE: f64 = 0.03;

/// A saving "of the paper's size" is at least this fraction of the paper's saving.
pub const SAVING_FRACTION: f64 = 0.5;

/// Γ_s (dB) of the paper's low and high lines in the Z study (and of `gs1`, `gs5`).
pub const GAMMA_S_LINES_DB: [f64; 2] = [1.0, 5.0];

/// What a finding is measured with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Need {
    /// The three methods on each layout.
    Compare,
    /// The proposed method on the points of a sweep study on each layout.
    Study(Study),
}

impl Finding {
    /// Every finding, in the table's order.
    pub const ALL: [Finding; 18] = [
        Finding::ProposedCheapest,
        Finding::BaselineOrder,
        Finding::SavingVsSequential,
        Finding::SavingVsLeaderFollower,
        Finding::FewerHoverPoints,
        Finding::PmaxLongerHovers,
        Finding::PmaxMoreHoverPoints,
        Finding::KEnergy,
        Finding::KTime,
        Finding::Sigma,
        Finding::GammaSMoreHoverPoints,
        Finding::GammaSCloser,
        Finding::GammaSShorterHovers,
        Finding::ZFallsAtLowGammaS,
        Finding::ZFlatAtHighGammaS,
        Finding::GammaC,
        Finding::GammaSTotal,
        Finding::Wave,
    ];

    /// The row's identifier (in `findings.json` and the tests).
    pub fn id(self) -> &'static str {
        match self {
            Finding::ProposedCheapest => "proposed-cheapest",
            Finding::BaselineOrder => "baseline-order",
            Finding::SavingVsSequential => "saving-vs-sequential",
            Finding::SavingVsLeaderFollower => "saving-vs-leader-follower",
            Finding::FewerHoverPoints => "fewer-hover-points",
            Finding::PmaxLongerHovers => "pmax-longer-hovers",
            Finding::PmaxMoreHoverPoints => "pmax-more-hover-points",
            Finding::KEnergy => "k-energy",
            Finding::KTime => "k-time",
            Finding::Sigma => "sigma",
            Finding::GammaSMoreHoverPoints => "gamma-s-more-hover-points",
            Finding::GammaSCloser => "gamma-s-closer",
            Finding::GammaSShorterHovers => "gamma-s-shorter-hovers",
            Finding::ZFallsAtLowGammaS => "z-falls-at-1db",
            Finding::ZFlatAtHighGammaS => "z-flat-at-5db",
            Finding::GammaC => "gamma-c",
            Finding::GammaSTotal => "gamma-s-total",
            Finding::Wave => "wave",
        }
    }

    /// The finding with this identifier.
    pub fn by_id(id: &str) -> Option<Finding> {
        Finding::ALL.into_iter().find(|f| f.id() == id)
    }

    /// The paper's statement.
    pub fn statement(self) -> &'static str {
        match self {
            Finding::ProposedCheapest => "the proposed method costs least (VI-A)",
            Finding::BaselineOrder => "leader-follower costs less than sequential access (VI-A)",
            Finding::SavingVsSequential => "saving against sequential access (VI-A)",
            Finding::SavingVsLeaderFollower => "saving against leader-follower (VI-A)",
            Finding::FewerHoverPoints => {
                "the UAV visits fewer hover points than sequential access (VI-A)"
            }
            Finding::PmaxLongerHovers => "p_max = 15 W: longer hovers (VI-B)",
            Finding::PmaxMoreHoverPoints => "p_max = 15 W: more hover points (VI-B)",
            Finding::KEnergy => "more targets K cost more energy (VI-C)",
            Finding::KTime => "more targets K take longer (VI-C)",
            Finding::Sigma => "a larger spread σ costs more energy (VI-C)",
            Finding::GammaSMoreHoverPoints => "a higher Γ_s needs more hover points (VI-D)",
            Finding::GammaSCloser => "a higher Γ_s puts hover points closer to targets (VI-D)",
            Finding::GammaSShorterHovers => "a higher Γ_s gives shorter hovers per point (VI-D)",
            Finding::ZFallsAtLowGammaS => "energy falls with Z at Γ_s = 1 dB (VI-D)",
            Finding::ZFlatAtHighGammaS => "energy is flat in Z at Γ_s = 5 dB (VI-D)",
            Finding::GammaC => "energy rises with Γ_c (VI-D)",
            Finding::GammaSTotal => "energy rises with Γ_s^total (VI-D)",
            Finding::Wave => "upstream costs more than downstream (VI-E)",
        }
    }

    /// The paper's numbers (or its figure, where it gives none).
    pub fn paper(self) -> &'static str {
        match self {
            Finding::ProposedCheapest => "40.91 kJ against 58.06 (SA), 50.94 (LF)",
            Finding::BaselineOrder => "50.94 < 58.06 kJ",
            Finding::SavingVsSequential => "29.5% (40.91 against 58.06 kJ)",
            Finding::SavingVsLeaderFollower => "19.7% (40.91 against 50.94 kJ)",
            Finding::FewerHoverPoints => "Fig. We (no count given)",
            Finding::PmaxLongerHovers | Finding::PmaxMoreHoverPoints => "Fig. SCa, SCc",
            Finding::KEnergy => "Fig. WeK_sum (no energy given)",
            Finding::KTime => "106 s (K = 32), 130 s (K = 56)",
            Finding::Sigma => "Fig. WeKfangcha",
            Finding::GammaSMoreHoverPoints
            | Finding::GammaSCloser
            | Finding::GammaSShorterHovers => "Fig. WeS (1 against 5 dB)",
            Finding::ZFallsAtLowGammaS | Finding::ZFlatAtHighGammaS => "Fig. WeKfangcha1",
            Finding::GammaC | Finding::GammaSTotal => "Fig. tongxinbianhua",
            Finding::Wave => "87.20 (−3 m/s) against 62.34 kJ (+3 m/s)",
        }
    }

    /// What "holds" means for this row, on one layout's numbers or on their means.
    pub fn rule(self) -> String {
        let pct = TREND_TOLERANCE * 100.0;
        let more = |what: &str| format!("{what}, by more than {pct:.0}% of the two's mean");
        let rise = format!(
            "the last value exceeds the first by more than {pct:.0}% of the mean and the least-squares slope is positive"
        );
        let saving = |paper: f64| {
            format!(
                "1 − proposed/baseline ≥ {:.0}% of the paper's {:.1}%, i.e. ≥ {:.1}%",
                SAVING_FRACTION * 100.0,
                paper * 100.0,
                SAVING_FRACTION * paper * 100.0
            )
        };
        match self {
            Finding::ProposedCheapest => {
                more("energy: proposed < sequential access and < leader-follower")
            }
            Finding::BaselineOrder => more("energy: leader-follower < sequential access"),
            Finding::SavingVsSequential => saving(paper_saving(1)),
            Finding::SavingVsLeaderFollower => saving(paper_saving(2)),
            Finding::FewerHoverPoints => more("hover points: proposed < sequential access"),
            Finding::PmaxLongerHovers => more("hover slots in all: 15 W > 20 W"),
            Finding::PmaxMoreHoverPoints => more("hover points: 15 W > 20 W"),
            Finding::KEnergy => format!("energy over K rises: {rise}"),
            Finding::KTime => format!("mission time over K rises: {rise}"),
            Finding::Sigma => format!("energy over σ rises: {rise}"),
            Finding::GammaSMoreHoverPoints => more("hover points: 5 dB > 1 dB (Z = 8)"),
            Finding::GammaSCloser => more(
                "mean horizontal distance from a target to its hover point: 5 dB < 1 dB (Z = 8)",
            ),
            Finding::GammaSShorterHovers => {
                more("hover slots per hover point: 5 dB < 1 dB (Z = 8)")
            }
            Finding::ZFallsAtLowGammaS => format!(
                "energy over Z at 1 dB falls: the first value exceeds the last by more than {pct:.0}% of the mean and the slope is negative"
            ),
            Finding::ZFlatAtHighGammaS => format!(
                "energy over Z at 5 dB varies by at most {:.0}% of its mean (max − min)",
                FLAT_TOLERANCE * 100.0
            ),
            Finding::GammaC => format!("on every Γ_s^total line, energy over Γ_c rises: {rise}"),
            Finding::GammaSTotal => {
                format!("at every Γ_c, energy over Γ_s^total rises: {rise}")
            }
            Finding::Wave => more("energy: −3 m/s > +3 m/s"),
        }
    }

    /// What the row is measured with.
    pub fn need(self) -> Need {
        match self {
            Finding::ProposedCheapest
            | Finding::BaselineOrder
            | Finding::SavingVsSequential
            | Finding::SavingVsLeaderFollower
            | Finding::FewerHoverPoints => Need::Compare,
            Finding::PmaxLongerHovers | Finding::PmaxMoreHoverPoints => Need::Study(Study::Power),
            Finding::KEnergy | Finding::KTime => Need::Study(Study::K),
            Finding::Sigma => Need::Study(Study::Sigma),
            Finding::GammaSMoreHoverPoints
            | Finding::GammaSCloser
            | Finding::GammaSShorterHovers
            | Finding::ZFallsAtLowGammaS
            | Finding::ZFlatAtHighGammaS => Need::Study(Study::ZGammaS),
            Finding::GammaC | Finding::GammaSTotal => Need::Study(Study::GammaC),
            Finding::Wave => Need::Study(Study::Wave),
        }
    }
}

/// The paper's saving of the proposed method against method `i` (1: SA, 2: LF).
fn paper_saving(i: usize) -> f64 {
    1.0 - PAPER_ENERGY_KJ[0] / PAPER_ENERGY_KJ[i]
}

/// What to measure.
#[derive(Debug, Clone)]
pub struct Config {
    /// A name for the tables (`full`, `quick`).
    pub name: &'static str,
    /// The arrays.
    pub arrays: Vec<ArrayCase>,
    /// The rows.
    pub findings: Vec<Finding>,
    /// Layout seeds of the base scenario's generator for the comparison and the single-change
    /// rows (p_max, K, Γ_s, wave).
    pub layouts: Vec<u64>,
    /// Layout seeds for the line studies (σ, Z, Γ_c).
    pub line_layouts: Vec<u64>,
    /// The swept values of each study (x, and the lines of `z-gamma-s` and `gamma-c`).
    pub values: BTreeMap<Study, Values>,
}

impl Config {
    /// The configuration of `sim findings`: the paper's values, five layouts for the comparison
    /// and single-change rows, three for the line studies.
    pub fn full() -> Config {
        let v = |x: &[f64], lines: &[f64]| Values {
            x: x.to_vec(),
            lines: lines.to_vec(),
        };
        Config {
            name: "full",
            arrays: ARRAYS.to_vec(),
            findings: Finding::ALL.to_vec(),
            layouts: (1..=5).collect(),
            line_layouts: (1..=3).collect(),
            values: BTreeMap::from([
                (Study::Power, v(&[20.0, 15.0], &[])),
                (Study::K, v(&[15.0, 32.0, 56.0], &[])),
                (Study::Sigma, v(&[30.0, 40.0, 50.0, 60.0, 70.0, 80.0], &[])),
                (
                    Study::ZGammaS,
                    v(
                        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0],
                        &[GAMMA_S_LINES_DB[0], 3.0, GAMMA_S_LINES_DB[1]],
                    ),
                ),
                (
                    Study::GammaC,
                    v(&[10.0, 11.0, 12.0, 13.0], &[10.0, 12.0, 14.0]),
                ),
                (Study::Wave, v(&[3.0, -3.0], &[])),
            ]),
        }
    }

    /// The tests' configuration (`sim findings --quick`): the default layout only, and each
    /// sweep at its ends (K = 15 and 32, σ = 30 and 80 m, Z = 1, 4 and 8, Γ_c = 10 and 13,
    /// Γ_s^total = 10 and 14 dB).
    pub fn quick() -> Config {
        let mut c = Config::full();
        c.name = "quick";
        c.layouts = vec![1];
        c.line_layouts = vec![1];
        let v = |x: &[f64], lines: &[f64]| Values {
            x: x.to_vec(),
            lines: lines.to_vec(),
        };
        c.values.insert(Study::K, v(&[15.0, 32.0], &[]));
        c.values.insert(Study::Sigma, v(&[30.0, 80.0], &[]));
        c.values
            .insert(Study::ZGammaS, v(&[1.0, 4.0, 8.0], &GAMMA_S_LINES_DB));
        c.values
            .insert(Study::GammaC, v(&[10.0, 13.0], &[10.0, 14.0]));
        c
    }

    /// The layouts a row is measured on.
    pub fn layouts_of(&self, finding: Finding) -> &[u64] {
        match finding.need() {
            Need::Study(s) if s.is_line() => &self.line_layouts,
            _ => &self.layouts,
        }
    }

    fn values_of(&self, study: Study) -> Values {
        self.values
            .get(&study)
            .cloned()
            .unwrap_or_else(|| Values::default_for(study))
    }
}

/// The figures of one verified plan that the rows use.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanStats {
    /// Total energy (kJ), recomputed by the verifier.
    pub total_kj: f64,
    /// Mission time (s).
    pub mission_s: f64,
    /// Hover points.
    pub hover_points: usize,
    /// Hover slots in all.
    pub hover_slots: usize,
    /// Mean horizontal distance from a target to the hover point that senses it (m).
    pub target_distance_m: f64,
    /// Whether the verifier accepts the plan.
    pub verified: bool,
}

impl PlanStats {
    /// The figures of `plan` with its verifier report.
    pub fn of(scenario: &Scenario, plan: &planner::Plan, report: &VerifyReport) -> PlanStats {
        let (mut sum, mut n) = (0.0, 0usize);
        for h in &plan.hover_points {
            for &k in &h.targets {
                sum += (h.position - plan.targets[k]).norm();
                n += 1;
            }
        }
        PlanStats {
            total_kj: report.energy_kj.total,
            mission_s: report.slots as f64 * scenario.params.slot,
            hover_points: plan.hover_points.len(),
            hover_slots: plan
                .slots
                .iter()
                .filter(|s| s.mode == planner::plan::Mode::Hovering)
                .count(),
            target_distance_m: if n == 0 { f64::NAN } else { sum / n as f64 },
            verified: report.ok(),
        }
    }

    /// Hover slots per hover point.
    pub fn hover_length(&self) -> f64 {
        self.hover_slots as f64 / self.hover_points.max(1) as f64
    }
}

/// A plan's figures, or why there are none (the planning error, or "does not verify").
pub type PlanOutcome = Result<PlanStats, String>;

/// A sweep point's place: (study, line, x, layout seed), the line being Γ_s (dB) in
/// `z-gamma-s`, Γ_s^total (dB) in `gamma-c` and 0 elsewhere; numbers as their bits.
pub type PointKey = (Study, u64, u64, u64);

fn point_key(study: Study, line: f64, x: f64, seed: u64) -> PointKey {
    (study, line.to_bits(), x.to_bits(), seed)
}

/// Everything measured for one array.
#[derive(Debug, Clone, Default)]
pub struct Measured {
    /// Per layout seed: proposed, sequential access, leader-follower.
    pub compare: BTreeMap<u64, [PlanOutcome; 3]>,
    /// The proposed method at every point of every study, with the point's figure label.
    pub points: BTreeMap<PointKey, (String, PlanOutcome)>,
    /// Planning time (s, summed over the threads) of the comparisons (`compare`) and of each
    /// study's points; not in `findings.json`, which stays the same from run to run.
    pub plan_seconds: BTreeMap<&'static str, f64>,
}

impl Measured {
    fn at(&self, study: Study, line: f64, x: f64, seed: u64) -> Option<&PlanStats> {
        match self.points.get(&point_key(study, line, x, seed)) {
            Some((_, Ok(s))) if s.verified => Some(s),
            _ => None,
        }
    }

    fn compared(&self, seed: u64) -> Option<[&PlanStats; 3]> {
        fn ok(o: &PlanOutcome) -> Option<&PlanStats> {
            match o {
                Ok(s) if s.verified => Some(s),
                _ => None,
            }
        }
        let c = self.compare.get(&seed)?;
        Some([ok(&c[0])?, ok(&c[1])?, ok(&c[2])?])
    }
}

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

/// Formats a number with `d` decimals.
fn f(x: f64, d: usize) -> String {
    format!("{x:.d$}")
}

/// Joins the values of a line with " → ".
fn arrow(ys: &[f64], d: usize) -> String {
    ys.iter().map(|y| f(*y, d)).collect::<Vec<_>>().join(" → ")
}

/// Judges one row for one array from what was measured.
pub fn judge(finding: Finding, m: &Measured, config: &Config) -> Verdict {
    let seeds = config.layouts_of(finding);
    let per_layout = |sample: &dyn Fn(u64) -> Option<Vec<f64>>| -> Vec<Option<Vec<f64>>> {
        seeds.iter().map(|&s| sample(s)).collect()
    };
    let values = |study| config.values_of(study);
    let series_of = |study: Study, line: f64, what: fn(&PlanStats) -> f64| {
        let xs = values(study).x;
        per_layout(&|seed| {
            xs.iter()
                .map(|&x| m.at(study, line, x, seed).map(what))
                .collect()
        })
    };
    let pair = |study: Study, line: [f64; 2], x: [f64; 2], what: fn(&PlanStats) -> f64| {
        per_layout(&|seed| {
            Some(vec![
                what(m.at(study, line[0], x[0], seed)?),
                what(m.at(study, line[1], x[1], seed)?),
            ])
        })
    };
    let compared = |what: fn(&PlanStats) -> f64| {
        per_layout(&|seed| {
            m.compared(seed)
                .map(|c| c.iter().map(|s| what(s)).collect())
        })
    };
    let z_max = 8.0;
    let [low, high] = GAMMA_S_LINES_DB;
    match finding {
        Finding::ProposedCheapest => verdict(
            &compared(energy),
            |e| exceeds(e[1], e[0]) && exceeds(e[2], e[0]),
            |e| {
                format!(
                    "{} kJ against {} (SA), {} (LF)",
                    f(e[0], 2),
                    f(e[1], 2),
                    f(e[2], 2)
                )
            },
        ),
        Finding::BaselineOrder => verdict(
            &compared(energy),
            |e| exceeds(e[1], e[2]),
            |e| format!("LF {} against SA {} kJ", f(e[2], 2), f(e[1], 2)),
        ),
        Finding::SavingVsSequential | Finding::SavingVsLeaderFollower => {
            let i = if finding == Finding::SavingVsSequential {
                1
            } else {
                2
            };
            let need = SAVING_FRACTION * paper_saving(i);
            verdict(
                &compared(energy),
                move |e| 1.0 - e[0] / e[i] >= need,
                move |e| {
                    format!(
                        "{:.1}% ({} against {} kJ)",
                        100.0 * (1.0 - e[0] / e[i]),
                        f(e[0], 2),
                        f(e[i], 2)
                    )
                },
            )
        }
        Finding::FewerHoverPoints => verdict(
            &compared(hover_points),
            |h| exceeds(h[1], h[0]),
            |h| format!("{} against {} hover points", f(h[0], 1), f(h[1], 1)),
        ),
        Finding::PmaxLongerHovers => verdict(
            &pair(Study::Power, [0.0, 0.0], [20.0, 15.0], |s| {
                s.hover_slots as f64
            }),
            |h| exceeds(h[1], h[0]),
            |h| format!("{} → {} hover slots (20 → 15 W)", f(h[0], 1), f(h[1], 1)),
        ),
        Finding::PmaxMoreHoverPoints => verdict(
            &pair(Study::Power, [0.0, 0.0], [20.0, 15.0], hover_points),
            |h| exceeds(h[1], h[0]),
            |h| format!("{} → {} hover points (20 → 15 W)", f(h[0], 1), f(h[1], 1)),
        ),
        Finding::KEnergy | Finding::KTime => {
            let xs = values(Study::K).x;
            let is_energy = finding == Finding::KEnergy;
            let what: fn(&PlanStats) -> f64 = if is_energy { energy } else { mission_time };
            let (unit, d) = if is_energy { ("kJ", 1) } else { ("s", 0) };
            let label = xs.iter().map(|x| f(*x, 0)).collect::<Vec<_>>().join(", ");
            verdict(
                &series_of(Study::K, 0.0, what),
                |y| rises(&zip(&xs, y)),
                |y| format!("{} {unit} (K = {label})", arrow(y, d)),
            )
        }
        Finding::Sigma => {
            let xs = values(Study::Sigma).x;
            verdict(
                &series_of(Study::Sigma, 0.0, energy),
                |y| rises(&zip(&xs, y)),
                |y| {
                    format!(
                        "{} kJ (σ = {} → {} m; {} of {} steps up)",
                        arrow(&[y[0], y[y.len() - 1]], 1),
                        f(xs[0], 0),
                        f(xs[xs.len() - 1], 0),
                        steps_up(y),
                        y.len() - 1
                    )
                },
            )
        }
        Finding::GammaSMoreHoverPoints => verdict(
            &pair(Study::ZGammaS, [low, high], [z_max, z_max], hover_points),
            |h| exceeds(h[1], h[0]),
            |h| format!("{} → {} hover points (1 → 5 dB)", f(h[0], 1), f(h[1], 1)),
        ),
        Finding::GammaSCloser => verdict(
            &pair(Study::ZGammaS, [low, high], [z_max, z_max], |s| {
                s.target_distance_m
            }),
            |d| exceeds(d[0], d[1]),
            |d| format!("{} → {} m (1 → 5 dB)", f(d[0], 1), f(d[1], 1)),
        ),
        Finding::GammaSShorterHovers => verdict(
            &pair(Study::ZGammaS, [low, high], [z_max, z_max], |s| {
                s.hover_length()
            }),
            |h| exceeds(h[0], h[1]),
            |h| format!("{} → {} slots per point (1 → 5 dB)", f(h[0], 2), f(h[1], 2)),
        ),
        Finding::ZFallsAtLowGammaS | Finding::ZFlatAtHighGammaS => {
            let xs = values(Study::ZGammaS).x;
            let falling = finding == Finding::ZFallsAtLowGammaS;
            let line = if falling { low } else { high };
            verdict(
                &series_of(Study::ZGammaS, line, energy),
                |y| {
                    if falling {
                        falls(&zip(&xs, y))
                    } else {
                        flat(&zip(&xs, y))
                    }
                },
                |y| {
                    let (lo, hi) = min_max(y);
                    format!(
                        "{} kJ (Z = {} → {}; range {} kJ)",
                        arrow(&[y[0], y[y.len() - 1]], 1),
                        f(xs[0], 0),
                        f(xs[xs.len() - 1], 0),
                        f(hi - lo, 1)
                    )
                },
            )
        }
        Finding::GammaC | Finding::GammaSTotal => {
            let v = values(Study::GammaC);
            let (xs, lines) = (v.x.clone(), v.lines.clone());
            let grid = per_layout(&|seed| {
                lines
                    .iter()
                    .flat_map(|&l| xs.iter().map(move |&x| (l, x)))
                    .map(|(l, x)| m.at(Study::GammaC, l, x, seed).map(energy))
                    .collect()
            });
            let nx = xs.len();
            // Γ_c lines: one per Γ_s^total (rows of the grid); Γ_s^total lines: one per Γ_c.
            let by_line = |y: &[f64], li: usize| -> Vec<(f64, f64)> {
                (0..nx).map(|j| (xs[j], y[li * nx + j])).collect()
            };
            let by_x = |y: &[f64], j: usize| -> Vec<(f64, f64)> {
                (0..lines.len())
                    .map(|li| (lines[li], y[li * nx + j]))
                    .collect()
            };
            if finding == Finding::GammaC {
                verdict(
                    &grid,
                    |y| (0..lines.len()).all(|li| rises(&by_line(y, li))),
                    |y| {
                        (0..lines.len())
                            .map(|li| {
                                let p = by_line(y, li);
                                format!(
                                    "{} dB: {} kJ",
                                    f(lines[li], 0),
                                    arrow(&[p[0].1, p[nx - 1].1], 1)
                                )
                            })
                            .collect::<Vec<_>>()
                            .join("; ")
                    },
                )
            } else {
                verdict(
                    &grid,
                    |y| (0..nx).all(|j| rises(&by_x(y, j))),
                    |y| {
                        [0, nx - 1]
                            .iter()
                            .map(|&j| {
                                let p: Vec<f64> = by_x(y, j).iter().map(|p| p.1).collect();
                                format!("Γ_c = {}: {} kJ", f(xs[j], 0), arrow(&p, 1))
                            })
                            .collect::<Vec<_>>()
                            .join("; ")
                    },
                )
            }
        }
        Finding::Wave => verdict(
            &pair(Study::Wave, [0.0, 0.0], [3.0, -3.0], energy),
            |e| exceeds(e[1], e[0]),
            |e| format!("{} (−3 m/s) against {} kJ (+3 m/s)", f(e[1], 2), f(e[0], 2)),
        ),
    }
}

fn energy(s: &PlanStats) -> f64 {
    s.total_kj
}

fn mission_time(s: &PlanStats) -> f64 {
    s.mission_s
}

fn hover_points(s: &PlanStats) -> f64 {
    s.hover_points as f64
}

fn zip(xs: &[f64], ys: &[f64]) -> Vec<(f64, f64)> {
    xs.iter().copied().zip(ys.iter().copied()).collect()
}

fn steps_up(ys: &[f64]) -> usize {
    ys.windows(2).filter(|w| w[1] > w[0]).count()
}

fn min_max(ys: &[f64]) -> (f64, f64) {
    ys.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(*y), b.max(*y))
        })
}

/// One planning job: the three methods on a layout, or the proposed method at a sweep point.
enum Job {
    Compare {
        array: usize,
        seed: u64,
        def: Box<Definition>,
    },
    Point {
        array: usize,
        study: Study,
        point: Box<Point>,
        base_name: String,
    },
}

/// What a job produced.
enum JobResult {
    Compare(
        [PlanOutcome; 3],
        Option<Vec<(Method, Mission, VerifyReport)>>,
    ),
    Point(PlanOutcome),
}

/// The base scenario with layout seed `seed` and the array.
fn layout_def(base: &Definition, seed: u64, array: &ArrayCase) -> Definition {
    let mut def = base.clone();
    def.layout = def.layout.with_seed(seed);
    if !matches!(def.layout, TargetLayout::Positions { .. }) {
        def.scenario.targets = def.layout.generate();
    }
    array.apply(&mut def.scenario);
    def
}

/// The line of a point: Γ_s in `z-gamma-s`, Γ_s^total in `gamma-c`, 0 elsewhere.
fn line_of(study: Study, s: &Scenario) -> f64 {
    match study {
        Study::ZGammaS => s.params.gamma_s_db,
        Study::GammaC => s.params.gamma_s_total_db,
        _ => 0.0,
    }
}

fn outcome_of(scenario: &Scenario, mission: &Mission, report: &VerifyReport) -> PlanOutcome {
    let stats = PlanStats::of(scenario, &mission.plan, report);
    if stats.verified {
        Ok(stats)
    } else {
        Err("the plan does not verify".into())
    }
}

/// The result of [`measure`]: per array, what was measured, and the default layout's three
/// plans (for the trajectory picture).
pub struct Measurement {
    /// The configuration.
    pub config: Config,
    /// Per array of the configuration, in its order.
    pub arrays: Vec<Measured>,
    /// Per array, the three methods' plans on the first layout.
    pub compare_plans: Vec<Option<Vec<(Method, Mission, VerifyReport)>>>,
    /// Plans made (after removing duplicates).
    pub plans: usize,
}

/// Plans everything the configuration's rows need, `jobs` plans at a time, with a progress bar
/// on a terminal when `progress` is set. `base` is the base scenario (`paper-default`).
pub fn measure(
    base: &Definition,
    config: &Config,
    jobs: usize,
    progress: bool,
) -> Result<Measurement, String> {
    let mut studies: Vec<Study> = Vec::new();
    let mut compare = false;
    for f in &config.findings {
        match f.need() {
            Need::Compare => compare = true,
            Need::Study(s) if !studies.contains(&s) => studies.push(s),
            Need::Study(_) => {}
        }
    }
    // Jobs, with a key per plan so that identical scenarios are planned once.
    let key = |s: &Scenario| serde_json::to_string(s).map_err(|e| e.to_string());
    let mut work: Vec<Job> = Vec::new();
    let mut planned: HashMap<String, usize> = HashMap::new();
    // (array, study, line, x, seed, label, job index).
    let mut wanted: Vec<(usize, PointKey, String, usize)> = Vec::new();
    for (ai, array) in config.arrays.iter().enumerate() {
        if compare {
            for &seed in &config.layouts {
                let def = layout_def(base, seed, array);
                def.scenario
                    .validate()
                    .map_err(|e| format!("{} layout {seed}: {e}", array.name))?;
                planned.insert(key(&def.scenario)?, work.len());
                work.push(Job::Compare {
                    array: ai,
                    seed,
                    def: Box::new(def),
                });
            }
        }
        for &study in &studies {
            let seeds = if study.is_line() {
                &config.line_layouts
            } else {
                &config.layouts
            };
            for &seed in seeds {
                let def = layout_def(base, seed, array);
                let points = sweep::points(study, &def, 1, &config.values_of(study))
                    .map_err(|e| e.to_string())?;
                for p in points {
                    let k = point_key(study, line_of(study, &p.scenario), p.x, seed);
                    let label = p.series.clone();
                    let sk = key(&p.scenario)?;
                    let index = match planned.get(&sk) {
                        Some(&i) => i,
                        None => {
                            planned.insert(sk, work.len());
                            work.push(Job::Point {
                                array: ai,
                                study,
                                point: Box::new(p),
                                base_name: def.scenario.name.clone(),
                            });
                            work.len() - 1
                        }
                    };
                    wanted.push((ai, k, label, index));
                }
            }
        }
    }
    // The heaviest plans first, for an even load: the comparisons, then by target count.
    let mut order: Vec<usize> = (0..work.len()).collect();
    let weight = |j: &Job| match j {
        Job::Compare { def, .. } => 3 * def.scenario.targets.len(),
        Job::Point { point, .. } => point.scenario.targets.len(),
    };
    order.sort_by_key(|&i| std::cmp::Reverse(weight(&work[i])));
    let plans: usize = work
        .iter()
        .map(|j| match j {
            Job::Compare { .. } => 3,
            Job::Point { .. } => 1,
        })
        .sum();
    let bar = if progress && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let bar = indicatif::ProgressBar::new(plans as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "findings {bar:30} {pos}/{len} plans, {elapsed} elapsed, about {eta} to go",
            )
            .map_err(|e| e.to_string())?,
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    let first_layout = config.layouts.first().copied();
    let results: Vec<(usize, JobResult, f64)> = pool.install(|| {
        order
            .par_iter()
            .map(|&i| {
                let t = std::time::Instant::now();
                let r = match &work[i] {
                    Job::Compare { seed, def, .. } => {
                        let s = &def.scenario;
                        let results = Method::ALL
                            .iter()
                            .map(|&method| {
                                let r = planner::plan_method(s, method)
                                    .map_err(|e| format!("{}: {e}", method.name()))
                                    .map(|mission| {
                                        let report = planner::verify(s, &mission.plan);
                                        (method, mission, report)
                                    });
                                bar.inc(1);
                                r
                            })
                            .collect::<Vec<_>>();
                        let outcomes = [0, 1, 2].map(|k| match &results[k] {
                            Ok((_, mission, report)) => outcome_of(s, mission, report),
                            Err(e) => Err(e.clone()),
                        });
                        let keep = (Some(*seed) == first_layout)
                            .then(|| results.into_iter().collect::<Result<Vec<_>, _>>().ok())
                            .flatten();
                        JobResult::Compare(outcomes, keep)
                    }
                    Job::Point {
                        study,
                        point,
                        base_name,
                        ..
                    } => {
                        let o = sweep::plan_point(*study, base_name, point, true);
                        bar.inc(1);
                        let row = &o.rows[0];
                        JobResult::Point(match (&o.plan, row.error.is_empty()) {
                            (Some((s, plan)), true) => {
                                let report = planner::verify(s, plan);
                                let stats = PlanStats::of(s, plan, &report);
                                if stats.verified {
                                    Ok(stats)
                                } else {
                                    Err("the plan does not verify".into())
                                }
                            }
                            _ => Err(row.error.clone()),
                        })
                    }
                };
                (i, r, t.elapsed().as_secs_f64())
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut by_job: Vec<Option<JobResult>> = (0..work.len()).map(|_| None).collect();
    let mut arrays: Vec<Measured> = vec![Measured::default(); config.arrays.len()];
    for (i, r, seconds) in results {
        let (array, what) = match &work[i] {
            Job::Compare { array, .. } => (*array, "compare"),
            Job::Point { array, study, .. } => (*array, study.name()),
        };
        *arrays[array].plan_seconds.entry(what).or_default() += seconds;
        by_job[i] = Some(r);
    }
    let mut compare_plans: Vec<Option<Vec<(Method, Mission, VerifyReport)>>> =
        (0..config.arrays.len()).map(|_| None).collect();
    // The proposed plan of a comparison is also the base point of the studies.
    let proposed_of = |r: &JobResult| match r {
        JobResult::Compare(o, _) => o[0].clone(),
        JobResult::Point(o) => o.clone(),
    };
    for (i, job) in work.iter().enumerate() {
        if let (Job::Compare { array, seed, .. }, Some(JobResult::Compare(o, _))) =
            (job, &by_job[i])
        {
            arrays[*array].compare.insert(*seed, o.clone());
        }
    }
    for (ai, k, label, index) in wanted {
        let r = by_job[index].as_ref().expect("every job ran");
        arrays[ai].points.insert(k, (label, proposed_of(r)));
    }
    for (i, job) in work.iter().enumerate() {
        if let (Job::Compare { array, .. }, Some(JobResult::Compare(_, keep))) =
            (job, by_job[i].take())
            && keep.is_some()
        {
            compare_plans[*array] = keep;
        }
    }
    Ok(Measurement {
        config: config.clone(),
        arrays,
        compare_plans,
        plans,
    })
}

impl Measurement {
    /// Planning time per array and what it went to, for the terminal.
    pub fn timing(&self) -> String {
        let mut out = String::from("planning time (s, summed over threads):\n");
        for (a, m) in self.config.arrays.iter().zip(&self.arrays) {
            let total: f64 = m.plan_seconds.values().sum();
            let parts: Vec<String> = m
                .plan_seconds
                .iter()
                .map(|(k, v)| format!("{k} {v:.0}"))
                .collect();
            let _ = writeln!(out, "  {:<12} {total:>6.0}  ({})", a.name, parts.join(", "));
        }
        out
    }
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

    /// The table as Markdown (`findings.md`).
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "# The paper's findings, array by array\n");
        let _ = writeln!(
            out,
            "Measured by `sim findings` ({} configuration) on `{}`: layout seeds {} for the comparison and single-change rows, {} for the line studies (σ, Z, Γ_c); {} plans, every one verified before it counts. A row **holds** when its statement is true of the mean over the layouts and of more than half of them; a cell gives our means and, in brackets, on how many layouts the statement was true.\n",
            self.config,
            self.scenario,
            seeds(&self.layouts),
            seeds(&self.line_layouts),
            self.plans
        );
        let _ = write!(out, "| finding | paper |");
        for a in &self.arrays {
            let _ = write!(out, " {} |", a.label());
        }
        let _ = writeln!(out, " layouts |");
        let _ = write!(out, "|---|---|");
        for _ in &self.arrays {
            let _ = write!(out, "---|");
        }
        let _ = writeln!(out, "---|");
        for r in &self.rows {
            let _ = write!(out, "| {} | {} |", r.statement, r.paper);
            for a in &self.arrays {
                let v = &r.arrays[a.name];
                let _ = write!(
                    out,
                    " {}: {} ({}/{}{}) |",
                    if v.holds { "**holds**" } else { "no" },
                    v.ours,
                    v.agree,
                    v.layouts,
                    if v.failed > 0 {
                        format!(", {} failed", v.failed)
                    } else {
                        String::new()
                    }
                );
            }
            let _ = writeln!(out, " {} |", r.layouts);
        }
        let _ = write!(out, "| **rows that hold** | |");
        for a in &self.arrays {
            let _ = write!(out, " {} of {} |", self.holding(a.name), self.rows.len());
        }
        let _ = writeln!(out, " |");
        let _ = writeln!(
            out,
            "\nThe paper's claims hold best under the {} array.\n\n## What \"holds\" means\n",
            ArrayCase::by_name(self.best_array).map_or(self.best_array.to_string(), |a| a.label())
        );
        for r in &self.rows {
            let _ = writeln!(out, "* `{}`: {}.", r.id, r.rule);
        }
        out
    }

    /// The terminal summary: one line per row, a mark per array.
    pub fn summary(&self) -> String {
        let mut out = String::new();
        let width = self.rows.iter().map(|r| r.id.len()).max().unwrap_or(0);
        let _ = write!(out, "{:<width$}", "finding");
        for a in &self.arrays {
            let _ = write!(out, "  {:>12}", a.name);
        }
        let _ = writeln!(out);
        for r in &self.rows {
            let _ = write!(out, "{:<width$}", r.id);
            for a in &self.arrays {
                let v = &r.arrays[a.name];
                let mark = format!(
                    "{} {}/{}",
                    if v.holds { "holds" } else { "no" },
                    v.agree,
                    v.layouts
                );
                let _ = write!(out, "  {mark:>12}");
            }
            let _ = writeln!(out);
        }
        let _ = write!(out, "{:<width$}", "rows that hold");
        for a in &self.arrays {
            let _ = write!(
                out,
                "  {:>12}",
                format!("{}/{}", self.holding(a.name), self.rows.len())
            );
        }
        let _ = writeln!(out);
        out
    }
}

fn seeds(s: &[u64]) -> String {
    match s {
        [] => "none".into(),
        [one] => one.to_string(),
        [a, .., b] if (*b - *a) as usize + 1 == s.len() => format!("{a}-{b}"),
        _ => s
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// The pictures of the paper for the best array: the three methods' trajectories on the first
/// layout (`findings-compare.svg`), energy against Z (`findings-z.svg`) and against Γ_c
/// (`findings-gamma-c.svg`), means over the layouts with their min-max bands.
pub fn write_pictures(
    base: &Definition,
    m: &Measurement,
    table: &Table,
    out: &Path,
) -> Result<Vec<String>, String> {
    let Some(ai) = m
        .config
        .arrays
        .iter()
        .position(|a| a.name == table.best_array)
    else {
        return Ok(Vec::new());
    };
    let array = m.config.arrays[ai];
    let mut written = Vec::new();
    if let (Some(plans), Some(&seed)) = (&m.compare_plans[ai], m.config.layouts.first()) {
        let def = layout_def(base, seed, &array);
        let path = out.join("findings-compare.svg");
        crate::compare::write_svg(&def, plans, &path)?;
        written.push("findings-compare.svg".to_string());
    }
    let title = format!("{}, {} array", base.scenario.name, array.label());
    for (study, name) in [
        (Study::ZGammaS, "findings-z.svg"),
        (Study::GammaC, "findings-gamma-c.svg"),
    ] {
        let rows: Vec<sweep::Row> = m.arrays[ai]
            .points
            .iter()
            .filter(|(k, _)| k.0 == study)
            .enumerate()
            .filter_map(|(i, (k, (label, o)))| {
                let s = o.as_ref().ok()?;
                Some(sweep::Row {
                    point: i,
                    series: label.clone(),
                    x: f64::from_bits(k.2),
                    seed: k.3,
                    scenario: base.scenario.name.clone(),
                    slot: 0,
                    time_s: f64::NAN,
                    mode: String::new(),
                    total_kj: s.total_kj,
                    uav_propulsion_kj: f64::NAN,
                    uav_radio_kj: f64::NAN,
                    usv_kj: f64::NAN,
                    mission_s: s.mission_s,
                    hover_points: s.hover_points,
                    hover_slots: s.hover_slots,
                    verified: s.verified,
                    comm_w: f64::NAN,
                    sensing_w: f64::NAN,
                    error: String::new(),
                })
            })
            .collect();
        if rows.is_empty() {
            continue;
        }
        let figure = sweep::figure(study, &rows);
        sweep::draw_lines(&out.join(name), &figure, &title)?;
        written.push(name.to_string());
    }
    Ok(written)
}

/// Writes `findings.md` and `findings.json` into `out` (each to a temporary file, renamed).
pub fn write(table: &Table, out: &Path) -> Result<(), String> {
    crate::output::write_atomic(&out.join("findings.md"), table.markdown().as_bytes())
        .map_err(|e| e.to_string())?;
    crate::output::write_json(&out.join("findings.json"), table).map_err(|e| e.to_string())
}

/// The pinned expectations: per array name, the identifiers of the rows that hold, read from a
/// `findings.json` that `sim findings` wrote (the repository keeps one in `docs/`).
pub fn holding_rows(findings_json: &str) -> Result<BTreeMap<String, Vec<Finding>>, String> {
    let v: serde_json::Value = serde_json::from_str(findings_json).map_err(|e| e.to_string())?;
    let rows = v["rows"]
        .as_array()
        .ok_or("findings.json: no `rows` list")?;
    let mut out: BTreeMap<String, Vec<Finding>> = BTreeMap::new();
    for r in rows {
        let id = r["id"]
            .as_str()
            .ok_or("findings.json: a row without `id`")?;
        let finding =
            Finding::by_id(id).ok_or_else(|| format!("findings.json: unknown row `{id}`"))?;
        let arrays = r["arrays"]
            .as_object()
            .ok_or_else(|| format!("findings.json: row `{id}` has no `arrays`"))?;
        for (name, verdict) in arrays {
            let e = out.entry(name.clone()).or_default();
            if verdict["holds"].as_bool() == Some(true) {
                e.push(finding);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(ys: &[f64]) -> Vec<(f64, f64)> {
        ys.iter().enumerate().map(|(i, y)| (i as f64, *y)).collect()
    }

    #[test]
    fn trends_need_a_real_change_and_the_right_slope() {
        assert!(rises(&line(&[39.0, 39.5, 40.2])));
        assert!(!rises(&line(&[39.0, 39.1, 39.2])), "0.5% is not a rise");
        // The ends rise but the line mostly falls: not a rise.
        assert!(!rises(&line(&[40.0, 45.0, 30.0, 30.0, 30.0, 40.5])));
        assert!(falls(&line(&[40.0, 38.0, 36.0])));
        assert!(!falls(&line(&[40.0, 41.0, 42.0])));
        assert!(flat(&line(&[39.0, 39.5, 39.8, 39.2])));
        assert!(!flat(&line(&[39.0, 41.0])));
        assert!(!rises(&line(&[39.0])), "one point has no trend");
        assert!(!rises(&line(&[39.0, f64::NAN])));
    }

    #[test]
    fn a_verdict_needs_the_mean_and_a_majority_of_layouts() {
        let bigger = |s: &[f64]| s[1] > s[0];
        let d = |s: &[f64]| format!("{} {}", s[0], s[1]);
        let v = verdict(
            &[Some(vec![1.0, 2.0]), Some(vec![1.0, 2.0]), None],
            bigger,
            d,
        );
        assert!(v.holds);
        assert_eq!((v.layouts, v.agree, v.failed), (2, 2, 1));
        assert_eq!(v.ours, "1 2");
        // True of the mean (an outlier) but of one layout in three: does not hold.
        let v = verdict(
            &[
                Some(vec![1.0, 10.0]),
                Some(vec![2.0, 1.0]),
                Some(vec![2.0, 1.0]),
            ],
            bigger,
            d,
        );
        assert!(!v.holds);
        assert_eq!(v.agree, 1);
        // True of two layouts in three but not of the mean: does not hold.
        let v = verdict(
            &[
                Some(vec![1.0, 1.1]),
                Some(vec![1.0, 1.1]),
                Some(vec![9.0, 1.0]),
            ],
            bigger,
            d,
        );
        assert!(!v.holds);
        let v = verdict(&[None], bigger, d);
        assert!(!v.holds);
        assert_eq!(v.failed, 1);
    }

    fn stats(total_kj: f64, hover_points: usize, hover_slots: usize) -> PlanStats {
        PlanStats {
            total_kj,
            mission_s: 180.0 + total_kj,
            hover_points,
            hover_slots,
            target_distance_m: 100.0 / hover_points as f64,
            verified: true,
        }
    }

    /// A measurement with the paper's numbers: everything the paper says holds.
    fn paper_like(config: &Config) -> Measured {
        let mut m = Measured::default();
        for &seed in &config.layouts {
            m.compare.insert(
                seed,
                [
                    Ok(stats(40.91, 5, 30)),
                    Ok(stats(58.06, 15, 30)),
                    Ok(stats(50.94, 5, 30)),
                ],
            );
        }
        let mut put = |study: Study, line: f64, x: f64, seed: u64, s: PlanStats| {
            m.points
                .insert(point_key(study, line, x, seed), (String::new(), Ok(s)));
        };
        for &seed in &config.layouts {
            put(Study::Power, 0.0, 20.0, seed, stats(40.9, 5, 30));
            put(Study::Power, 0.0, 15.0, seed, stats(45.0, 7, 40));
            for (i, &k) in config.values[&Study::K].x.iter().enumerate() {
                put(Study::K, 0.0, k, seed, stats(40.0 + 10.0 * i as f64, 5, 30));
            }
            put(Study::Wave, 0.0, 3.0, seed, stats(62.34, 5, 30));
            put(Study::Wave, 0.0, -3.0, seed, stats(87.20, 5, 30));
        }
        for &seed in &config.line_layouts {
            for (i, &x) in config.values[&Study::Sigma].x.iter().enumerate() {
                put(Study::Sigma, 0.0, x, seed, stats(39.0 + i as f64, 5, 30));
            }
            let z = &config.values[&Study::ZGammaS];
            for &l in &z.lines {
                for &x in &z.x {
                    let (e, hp, hs) = if l < 3.0 {
                        (50.0 - x, 4, 32)
                    } else {
                        (45.0 + 0.01 * x, 10, 30)
                    };
                    put(Study::ZGammaS, l, x, seed, stats(e, hp, hs));
                }
            }
            let g = &config.values[&Study::GammaC];
            for &l in &g.lines {
                for &x in &g.x {
                    put(Study::GammaC, l, x, seed, stats(x + l, 5, 30));
                }
            }
        }
        m
    }

    #[test]
    fn the_papers_own_numbers_hold_every_row() {
        for config in [Config::full(), Config::quick()] {
            let m = paper_like(&config);
            for f in Finding::ALL {
                let v = judge(f, &m, &config);
                assert!(v.holds, "{} ({}): {v:?}", f.id(), config.name);
                assert_eq!(v.layouts, config.layouts_of(f).len());
            }
        }
    }

    #[test]
    fn main_branch_comparison_numbers_fail_the_margins_but_keep_the_ranking() {
        // paper-default on main with the vertical array: 38.97 / 40.32 / 45.36 kJ.
        let config = Config::quick();
        let mut m = paper_like(&config);
        m.compare.insert(
            1,
            [
                Ok(stats(38.97, 15, 30)),
                Ok(stats(40.32, 15, 30)),
                Ok(stats(45.36, 5, 30)),
            ],
        );
        let v = |f| judge(f, &m, &config);
        assert!(v(Finding::ProposedCheapest).holds);
        assert!(!v(Finding::BaselineOrder).holds);
        assert!(!v(Finding::SavingVsSequential).holds);
        assert!(v(Finding::SavingVsLeaderFollower).holds, "14.1% >= 9.8%");
        assert!(!v(Finding::FewerHoverPoints).holds);
        assert_eq!(
            v(Finding::SavingVsSequential).ours,
            "3.3% (38.97 against 40.32 kJ)"
        );
        // A failed plan leaves the layout out.
        m.compare.get_mut(&1).unwrap()[2] = Err("leader-follower: no".into());
        let r = judge(Finding::ProposedCheapest, &m, &config);
        assert!(!r.holds);
        assert_eq!((r.layouts, r.failed), (0, 1));
    }

    #[test]
    fn holding_rows_reads_back_a_table() {
        let config = Config::quick();
        let m = Measurement {
            config: config.clone(),
            arrays: vec![
                paper_like(&config),
                Measured::default(),
                Measured::default(),
                Measured::default(),
            ],
            compare_plans: vec![None, None, None, None],
            plans: 0,
        };
        let t = table(&m, "paper-default");
        assert_eq!(t.best_array, "vertical");
        assert_eq!(t.holding("vertical"), Finding::ALL.len());
        assert_eq!(t.holding("planar-4x4"), 0);
        let json = serde_json::to_string(&t).unwrap();
        let back = holding_rows(&json).unwrap();
        assert_eq!(back["vertical"], Finding::ALL.to_vec());
        assert!(back["horizontal"].is_empty());
        assert!(
            t.markdown()
                .contains("| **rows that hold** | | 18 of 18 | 0 of 18 |")
        );
    }
}
