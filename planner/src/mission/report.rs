//! What planning reports besides the plan: [`Mission`] (the plan, its hover plan and the
//! reports of its stages), [`StageReport`] (what one stage's solvers did) and
//! [`CandidateReport`] (one candidate of the paper's method and what became of it, as
//! `sim plan` lists it).

use crate::hover::HoverPlan;
use crate::plan::{Mode, Plan};
use crate::sca::ScaReport;
use crate::stage::hovering::AlternationReport;
use serde::Serialize;

/// What one stage's solvers did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageReport {
    /// Stage index.
    pub stage: usize,
    /// `flying` or `hovering`.
    pub mode: Mode,
    /// Slots.
    pub slots: usize,
    /// P4's SCA report (flying stages).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sca: Option<ScaReport>,
    /// P5's alternation report (hovers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alternation: Option<AlternationReport>,
    /// Slots added to the hover as a last resort (`docs/model.md` §21).
    pub extra_hover_slots: usize,
    /// Wall-clock time (ms).
    pub solve_ms: f64,
}

/// A complete plan with the reports of every stage.
#[derive(Debug, Clone)]
pub struct Mission {
    /// The plan (`plan.json`).
    pub plan: Plan,
    /// The hover plan it was built from.
    pub hover: HoverPlan,
    /// Per-stage solver reports.
    pub stages: Vec<StageReport>,
    /// The candidate hover plans the proposed method compared (empty for the baselines).
    pub candidates: Vec<CandidateReport>,
    /// Whether P3 was given the hover lengths P6 needs at its start (the scenario's
    /// `[planner] probed_hover_lengths`).
    pub hover_lengths_probed: bool,
}

/// One candidate of [`crate::mission::plan`] and what became of it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CandidateReport {
    /// What the candidate is.
    pub label: String,
    /// Hover points.
    pub hover_points: usize,
    /// P3's estimate χ_Δ (kJ).
    pub estimate_kj: f64,
    /// P3's estimate plus the hover slots the P6 probe adds
    /// (`hover::probe::probe_extra_slots`) at hover power (kJ): the figure candidates
    /// are ranked and skipped by; `None` when P3's estimate alone was enough to skip the
    /// candidate (probing only adds).
    pub probed_kj: Option<f64>,
    /// The complete plan's energy (kJ), or `None` when its stages failed.
    pub energy_kj: Option<f64>,
    /// The stage error, if any.
    pub error: Option<String>,
    /// Whether this candidate's plan was kept.
    pub chosen: bool,
}

/// One line: chosen mark, label, hover points, P3's estimate, the probed figure and the plan's
/// energy, its error, or why it was skipped (`sim plan` lists the candidates so).
impl std::fmt::Display for CandidateReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let result = match (&self.energy_kj, &self.error) {
            (Some(e), _) => format!("{e:8.2} kJ"),
            // A candidate skipped before its stages (`PlanError::Skipped`) did not fail.
            (None, Some(err)) if err.starts_with("skipped: ") => err.clone(),
            (None, Some(err)) => format!("failed: {err}"),
            (None, None) => String::new(),
        };
        write!(
            f,
            "{} {:<58} E = {:>3}  P3 {:7.2}  probed {:>7} kJ  plan {result}",
            if self.chosen { "*" } else { " " },
            self.label,
            self.hover_points,
            self.estimate_kj,
            self.probed_kj
                .map_or_else(|| "-".to_string(), |j| format!("{j:.2}"))
        )
    }
}
