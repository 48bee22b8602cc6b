//! The paper's findings as a table of rows: one [`FindingRow`] per [`Finding`] in [`ROWS`],
//! holding everything about it in one place (its identifier, the paper's statement and numbers,
//! what "holds" means, what it is measured with and how its verdict is drawn from the measured
//! numbers). Adding or reading a finding is one row.
//!
//! Each row's judge samples the numbers its statement is about ([`Samples`]) and hands them to
//! [`verdict`] with the statement and a description of the mean.

use super::judging::{
    FLAT_TOLERANCE, PerLayout, Samples, TREND_TOLERANCE, Verdict, exceeds, falls, flat, rises,
    verdict,
};
use super::measured::PlanStats;
use crate::sweep::Study;
use serde::Serialize;

/// One finding of the paper's Section VI: a row of the table. Its data is its [`FindingRow`]
/// ([`Finding::row`]).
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

/// What a finding is measured with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Need {
    /// The three methods on each layout.
    Compare,
    /// The proposed method on the points of a sweep study on each layout.
    Study(Study),
}

/// The paper's default-layout energies (kJ): proposed, sequential access, leader-follower.
pub const PAPER_ENERGY_KJ: [f64; 3] = [40.91, 58.06, 50.94];

/// A saving "of the paper's size" is at least this fraction of the paper's saving.
pub const SAVING_FRACTION: f64 = 0.5;

/// Γ_s (dB) of the paper's low and high lines in the Z study (and of `gs1`, `gs5`).
pub const GAMMA_S_LINES_DB: [f64; 2] = [1.0, 5.0];

/// Z at which the Γ_s rows compare the low and the high line (the end of the paper's Z axis).
const Z_COMPARED: f64 = 8.0;

/// Everything about one finding.
#[derive(Debug, Clone, Copy)]
pub struct FindingRow {
    /// The finding.
    pub finding: Finding,
    /// The row's identifier (in `findings.json` and the tests).
    pub id: &'static str,
    /// The paper's statement.
    pub statement: &'static str,
    /// The paper's numbers (or its figure, where it gives none).
    pub paper: &'static str,
    /// What the row is measured with.
    pub need: Need,
    /// What "holds" means for this row, on one layout's numbers or on their means.
    pub rule: fn() -> String,
    /// The row's verdict for one array from its samples.
    pub(super) judge: fn(&Samples<'_>) -> Verdict,
}

/// The rows, in the table's order (the order of [`Finding`]'s variants).
pub const ROWS: [FindingRow; 18] = [
    FindingRow {
        finding: Finding::ProposedCheapest,
        id: "proposed-cheapest",
        statement: "the proposed method costs least (VI-A)",
        paper: "40.91 kJ against 58.06 (SA), 50.94 (LF)",
        need: Need::Compare,
        rule: || more("energy: proposed < sequential access and < leader-follower"),
        judge: |s| {
            verdict(
                &s.compared(energy),
                |e| exceeds(e[1], e[0]) && exceeds(e[2], e[0]),
                |e| {
                    format!(
                        "{} kJ against {} (SA), {} (LF)",
                        f(e[0], 2),
                        f(e[1], 2),
                        f(e[2], 2)
                    )
                },
            )
        },
    },
    FindingRow {
        finding: Finding::BaselineOrder,
        id: "baseline-order",
        statement: "leader-follower costs less than sequential access (VI-A)",
        paper: "50.94 < 58.06 kJ",
        need: Need::Compare,
        rule: || more("energy: leader-follower < sequential access"),
        judge: |s| {
            verdict(
                &s.compared(energy),
                |e| exceeds(e[1], e[2]),
                |e| format!("LF {} against SA {} kJ", f(e[2], 2), f(e[1], 2)),
            )
        },
    },
    FindingRow {
        finding: Finding::SavingVsSequential,
        id: "saving-vs-sequential",
        statement: "saving against sequential access (VI-A)",
        paper: "29.5% (40.91 against 58.06 kJ)",
        need: Need::Compare,
        rule: || saving_rule(1),
        judge: |s| saving(s, 1),
    },
    FindingRow {
        finding: Finding::SavingVsLeaderFollower,
        id: "saving-vs-leader-follower",
        statement: "saving against leader-follower (VI-A)",
        paper: "19.7% (40.91 against 50.94 kJ)",
        need: Need::Compare,
        rule: || saving_rule(2),
        judge: |s| saving(s, 2),
    },
    FindingRow {
        finding: Finding::FewerHoverPoints,
        id: "fewer-hover-points",
        statement: "the UAV visits fewer hover points than sequential access (VI-A)",
        paper: "Fig. We (no count given)",
        need: Need::Compare,
        rule: || more("hover points: proposed < sequential access"),
        judge: |s| {
            verdict(
                &s.compared(hover_points),
                |h| exceeds(h[1], h[0]),
                |h| format!("{} against {} hover points", f(h[0], 1), f(h[1], 1)),
            )
        },
    },
    FindingRow {
        finding: Finding::PmaxLongerHovers,
        id: "pmax-longer-hovers",
        statement: "p_max = 15 W: longer hovers (VI-B)",
        paper: "Fig. SCa, SCc",
        need: Need::Study(Study::Power),
        rule: || more("hover slots in all: 15 W > 20 W"),
        judge: |s| {
            verdict(
                &s.pair(Study::Power, [0.0, 0.0], [20.0, 15.0], |s| {
                    s.hover_slots as f64
                }),
                |h| exceeds(h[1], h[0]),
                |h| format!("{} → {} hover slots (20 → 15 W)", f(h[0], 1), f(h[1], 1)),
            )
        },
    },
    FindingRow {
        finding: Finding::PmaxMoreHoverPoints,
        id: "pmax-more-hover-points",
        statement: "p_max = 15 W: more hover points (VI-B)",
        paper: "Fig. SCa, SCc",
        need: Need::Study(Study::Power),
        rule: || more("hover points: 15 W > 20 W"),
        judge: |s| {
            verdict(
                &s.pair(Study::Power, [0.0, 0.0], [20.0, 15.0], hover_points),
                |h| exceeds(h[1], h[0]),
                |h| format!("{} → {} hover points (20 → 15 W)", f(h[0], 1), f(h[1], 1)),
            )
        },
    },
    FindingRow {
        finding: Finding::KEnergy,
        id: "k-energy",
        statement: "more targets K cost more energy (VI-C)",
        paper: "Fig. WeK_sum (no energy given)",
        need: Need::Study(Study::K),
        rule: || format!("energy over K rises: {}", rise_rule()),
        judge: |s| k_rises(s, energy, "kJ", 1),
    },
    FindingRow {
        finding: Finding::KTime,
        id: "k-time",
        statement: "more targets K take longer (VI-C)",
        paper: "106 s (K = 32), 130 s (K = 56)",
        need: Need::Study(Study::K),
        rule: || format!("mission time over K rises: {}", rise_rule()),
        judge: |s| k_rises(s, mission_time, "s", 0),
    },
    FindingRow {
        finding: Finding::Sigma,
        id: "sigma",
        statement: "a larger spread σ costs more energy (VI-C)",
        paper: "Fig. WeKfangcha",
        need: Need::Study(Study::Sigma),
        rule: || format!("energy over σ rises: {}", rise_rule()),
        judge: sigma,
    },
    FindingRow {
        finding: Finding::GammaSMoreHoverPoints,
        id: "gamma-s-more-hover-points",
        statement: "a higher Γ_s needs more hover points (VI-D)",
        paper: "Fig. WeS (1 against 5 dB)",
        need: Need::Study(Study::ZGammaS),
        rule: || more("hover points: 5 dB > 1 dB (Z = 8)"),
        judge: |s| {
            verdict(
                &gamma_s_pair(s, hover_points),
                |h| exceeds(h[1], h[0]),
                |h| format!("{} → {} hover points (1 → 5 dB)", f(h[0], 1), f(h[1], 1)),
            )
        },
    },
    FindingRow {
        finding: Finding::GammaSCloser,
        id: "gamma-s-closer",
        statement: "a higher Γ_s puts hover points closer to targets (VI-D)",
        paper: "Fig. WeS (1 against 5 dB)",
        need: Need::Study(Study::ZGammaS),
        rule: || {
            more("mean horizontal distance from a target to its hover point: 5 dB < 1 dB (Z = 8)")
        },
        judge: |s| {
            verdict(
                &gamma_s_pair(s, |s| s.target_distance_m),
                |d| exceeds(d[0], d[1]),
                |d| format!("{} → {} m (1 → 5 dB)", f(d[0], 1), f(d[1], 1)),
            )
        },
    },
    FindingRow {
        finding: Finding::GammaSShorterHovers,
        id: "gamma-s-shorter-hovers",
        statement: "a higher Γ_s gives shorter hovers per point (VI-D)",
        paper: "Fig. WeS (1 against 5 dB)",
        need: Need::Study(Study::ZGammaS),
        rule: || more("hover slots per hover point: 5 dB < 1 dB (Z = 8)"),
        judge: |s| {
            verdict(
                &gamma_s_pair(s, |s| s.hover_length()),
                |h| exceeds(h[0], h[1]),
                |h| format!("{} → {} slots per point (1 → 5 dB)", f(h[0], 2), f(h[1], 2)),
            )
        },
    },
    FindingRow {
        finding: Finding::ZFallsAtLowGammaS,
        id: "z-falls-at-1db",
        statement: "energy falls with Z at Γ_s = 1 dB (VI-D)",
        paper: "Fig. WeKfangcha1",
        need: Need::Study(Study::ZGammaS),
        rule: || {
            format!(
                "energy over Z at 1 dB falls: the first value exceeds the last by more than {:.0}% of the mean and the slope is negative",
                TREND_TOLERANCE * 100.0
            )
        },
        judge: |s| energy_over_z(s, GAMMA_S_LINES_DB[0], falls),
    },
    FindingRow {
        finding: Finding::ZFlatAtHighGammaS,
        id: "z-flat-at-5db",
        statement: "energy is flat in Z at Γ_s = 5 dB (VI-D)",
        paper: "Fig. WeKfangcha1",
        need: Need::Study(Study::ZGammaS),
        rule: || {
            format!(
                "energy over Z at 5 dB varies by at most {:.0}% of its mean (max − min)",
                FLAT_TOLERANCE * 100.0
            )
        },
        judge: |s| energy_over_z(s, GAMMA_S_LINES_DB[1], flat),
    },
    FindingRow {
        finding: Finding::GammaC,
        id: "gamma-c",
        statement: "energy rises with Γ_c (VI-D)",
        paper: "Fig. tongxinbianhua",
        need: Need::Study(Study::GammaC),
        rule: || {
            format!(
                "on every Γ_s^total line, energy over Γ_c rises: {}",
                rise_rule()
            )
        },
        judge: gamma_c,
    },
    FindingRow {
        finding: Finding::GammaSTotal,
        id: "gamma-s-total",
        statement: "energy rises with Γ_s^total (VI-D)",
        paper: "Fig. tongxinbianhua",
        need: Need::Study(Study::GammaC),
        rule: || format!("at every Γ_c, energy over Γ_s^total rises: {}", rise_rule()),
        judge: gamma_s_total,
    },
    FindingRow {
        finding: Finding::Wave,
        id: "wave",
        statement: "upstream costs more than downstream (VI-E)",
        paper: "87.20 (−3 m/s) against 62.34 kJ (+3 m/s)",
        need: Need::Study(Study::Wave),
        rule: || more("energy: −3 m/s > +3 m/s"),
        judge: |s| {
            verdict(
                &s.pair(Study::Wave, [0.0, 0.0], [3.0, -3.0], energy),
                |e| exceeds(e[1], e[0]),
                |e| format!("{} (−3 m/s) against {} kJ (+3 m/s)", f(e[1], 2), f(e[0], 2)),
            )
        },
    },
];

impl Finding {
    /// Every finding, in the table's order.
    pub const ALL: [Finding; 18] = {
        let mut all = [Finding::ProposedCheapest; 18];
        let mut i = 0;
        while i < ROWS.len() {
            all[i] = ROWS[i].finding;
            i += 1;
        }
        all
    };

    /// The finding's row.
    pub fn row(self) -> &'static FindingRow {
        &ROWS[self as usize]
    }

    /// The row's identifier (in `findings.json` and the tests).
    pub fn id(self) -> &'static str {
        self.row().id
    }

    /// The finding with this identifier.
    pub fn by_id(id: &str) -> Option<Finding> {
        ROWS.iter().find(|r| r.id == id).map(|r| r.finding)
    }

    /// The paper's statement.
    pub fn statement(self) -> &'static str {
        self.row().statement
    }

    /// The paper's numbers (or its figure, where it gives none).
    pub fn paper(self) -> &'static str {
        self.row().paper
    }

    /// What "holds" means for this row, on one layout's numbers or on their means.
    pub fn rule(self) -> String {
        (self.row().rule)()
    }

    /// What the row is measured with.
    pub fn need(self) -> Need {
        self.row().need
    }
}

/// The rule of a two-value row: `what`, by more than the trend tolerance.
fn more(what: &str) -> String {
    let pct = TREND_TOLERANCE * 100.0;
    format!("{what}, by more than {pct:.0}% of the two's mean")
}

/// The rule of a rising line.
fn rise_rule() -> String {
    let pct = TREND_TOLERANCE * 100.0;
    format!(
        "the last value exceeds the first by more than {pct:.0}% of the mean and the least-squares slope is positive"
    )
}

/// The paper's saving of the proposed method against method `i` (1: SA, 2: LF).
pub(super) fn paper_saving(i: usize) -> f64 {
    1.0 - PAPER_ENERGY_KJ[0] / PAPER_ENERGY_KJ[i]
}

/// The rule of a saving row against method `i`.
fn saving_rule(i: usize) -> String {
    let paper = paper_saving(i);
    format!(
        "1 − proposed/baseline ≥ {:.0}% of the paper's {:.1}%, i.e. ≥ {:.1}%",
        SAVING_FRACTION * 100.0,
        paper * 100.0,
        SAVING_FRACTION * paper * 100.0
    )
}

/// The proposed method saves at least [`SAVING_FRACTION`] of the paper's saving against method
/// `i` (1: SA, 2: LF).
fn saving(s: &Samples<'_>, i: usize) -> Verdict {
    let need = SAVING_FRACTION * paper_saving(i);
    verdict(
        &s.compared(energy),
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

/// `what` rises over K; the mean is written with `d` decimals in `unit`.
fn k_rises(s: &Samples<'_>, what: fn(&PlanStats) -> f64, unit: &str, d: usize) -> Verdict {
    let xs = s.xs(Study::K);
    let label = xs.iter().map(|x| f(*x, 0)).collect::<Vec<_>>().join(", ");
    verdict(
        &s.series(Study::K, 0.0, what),
        |y| rises(&zip(&xs, y)),
        |y| format!("{} {unit} (K = {label})", arrow(y, d)),
    )
}

/// Energy rises over σ.
fn sigma(s: &Samples<'_>) -> Verdict {
    let xs = s.xs(Study::Sigma);
    verdict(
        &s.series(Study::Sigma, 0.0, energy),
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

/// `what` on the low and the high Γ_s line at [`Z_COMPARED`].
fn gamma_s_pair(s: &Samples<'_>, what: fn(&PlanStats) -> f64) -> PerLayout {
    s.pair(
        Study::ZGammaS,
        GAMMA_S_LINES_DB,
        [Z_COMPARED, Z_COMPARED],
        what,
    )
}

/// Energy over Z on the Γ_s line `line` passes `test` (falls, or is flat).
fn energy_over_z(s: &Samples<'_>, line: f64, test: fn(&[(f64, f64)]) -> bool) -> Verdict {
    let xs = s.xs(Study::ZGammaS);
    verdict(
        &s.series(Study::ZGammaS, line, energy),
        |y| test(&zip(&xs, y)),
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

/// The Γ_c study's grid of energies (one row per Γ_s^total line, one column per Γ_c), its
/// x values and its lines.
fn gamma_c_grid(s: &Samples<'_>) -> (PerLayout, Vec<f64>, Vec<f64>) {
    let v = (s.values)(Study::GammaC);
    (s.grid(Study::GammaC, energy), v.x, v.lines)
}

/// On every Γ_s^total line, energy rises over Γ_c.
fn gamma_c(s: &Samples<'_>) -> Verdict {
    let (grid, xs, lines) = gamma_c_grid(s);
    let nx = xs.len();
    let by_line = |y: &[f64], li: usize| -> Vec<(f64, f64)> {
        (0..nx).map(|j| (xs[j], y[li * nx + j])).collect()
    };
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
}

/// At every Γ_c, energy rises over Γ_s^total.
fn gamma_s_total(s: &Samples<'_>) -> Verdict {
    let (grid, xs, lines) = gamma_c_grid(s);
    let nx = xs.len();
    let by_x = |y: &[f64], j: usize| -> Vec<(f64, f64)> {
        (0..lines.len())
            .map(|li| (lines[li], y[li * nx + j]))
            .collect()
    };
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

fn energy(s: &PlanStats) -> f64 {
    s.total_kj
}

fn mission_time(s: &PlanStats) -> f64 {
    s.mission_s
}

fn hover_points(s: &PlanStats) -> f64 {
    s.hover_points as f64
}

/// Formats a number with `d` decimals.
fn f(x: f64, d: usize) -> String {
    format!("{x:.d$}")
}

/// Joins the values of a line with " → ".
fn arrow(ys: &[f64], d: usize) -> String {
    ys.iter().map(|y| f(*y, d)).collect::<Vec<_>>().join(" → ")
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
