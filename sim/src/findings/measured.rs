//! What the study measures, as data: the figures of one verified plan ([`PlanStats`]) and, per
//! array, those of every comparison and sweep point ([`Measured`]). The execution (`measure`)
//! fills it in; the judging and the files read it, so rows are judged without planning.

use crate::sweep::Study;
use models::Scenario;
use planner::VerifyReport;
use serde::Serialize;
use std::collections::BTreeMap;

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

/// The key of a sweep point.
pub(super) fn point_key(study: Study, line: f64, x: f64, seed: u64) -> PointKey {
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
    /// The verified plan at a sweep point, if there is one.
    pub(super) fn at(&self, study: Study, line: f64, x: f64, seed: u64) -> Option<&PlanStats> {
        match self.points.get(&point_key(study, line, x, seed)) {
            Some((_, Ok(s))) if s.verified => Some(s),
            _ => None,
        }
    }

    /// The three methods' verified plans on a layout, if all three verified.
    pub(super) fn compared(&self, seed: u64) -> Option<[&PlanStats; 3]> {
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
