//! `sim compare`: the proposed method against the two baselines of the paper's Section VI.

use crate::output::write_json;
use crate::plots::{Track, top_view_panels};
use planner::{Method, Mission, VerifyReport};
use scenarios::Definition;
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

/// One method's row of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct CompareRow {
    /// Method name.
    pub method: &'static str,
    /// Whether the verifier accepts the plan.
    pub verified: bool,
    /// Energy split (kJ), recomputed by the verifier.
    pub energy_kj: planner::plan::EnergyKj,
    /// Hover points.
    pub hover_points: usize,
    /// Mission time (s).
    pub mission_s: f64,
    /// Worst margin of every constraint (name, value, unit).
    pub margins: Vec<(String, f64, String)>,
    /// Hover slots added by the recovery.
    pub extra_hover_slots: usize,
    /// Planning time (ms).
    pub plan_ms: f64,
}

/// Plans all three methods; a failed method is an error naming it.
pub fn compare(def: &Definition) -> Result<Vec<(Method, Mission, VerifyReport)>, String> {
    let s = &def.scenario;
    Method::ALL
        .iter()
        .map(|&m| {
            let progress = crate::progress::TerminalProgress::new(true);
            let mission = planner::plan_method_with_progress(s, m, &progress)
                .map_err(|e| format!("{}: {e}", m.name()))?;
            drop(progress);
            let report = planner::verify(s, &mission.plan);
            Ok((m, mission, report))
        })
        .collect()
}

/// The rows of `compare.json`.
pub fn rows(results: &[(Method, Mission, VerifyReport)], slot: f64) -> Vec<CompareRow> {
    results
        .iter()
        .map(|(m, mission, r)| CompareRow {
            method: m.name(),
            verified: r.ok(),
            energy_kj: r.energy_kj,
            hover_points: mission.plan.hover_points.len(),
            mission_s: r.slots as f64 * slot,
            margins: r
                .margins
                .iter()
                .map(|g| (g.name.to_string(), g.worst, g.unit.to_string()))
                .collect(),
            extra_hover_slots: mission.stages.iter().map(|s| s.extra_hover_slots).sum(),
            plan_ms: mission.plan.solve_ms.total,
        })
        .collect()
}

/// Writes `compare.json` and `compare.svg` into `out`.
pub fn write(
    def: &Definition,
    results: &[(Method, Mission, VerifyReport)],
    out: &Path,
) -> Result<(), String> {
    let s = &def.scenario;
    let table = rows(results, s.params.slot);
    write_json(
        &out.join("compare.json"),
        &serde_json::json!({ "scenario": s.name, "methods": table }),
    )
    .map_err(|e| e.to_string())?;
    write_svg(def, results, &out.join("compare.svg"))
}

/// Draws the methods' planned trajectories side by side (`compare.svg`) at `path`.
pub fn write_svg(
    def: &Definition,
    results: &[(Method, Mission, VerifyReport)],
    path: &Path,
) -> Result<(), String> {
    let s = &def.scenario;
    let panels: Vec<(String, &planner::plan::Plan, Vec<Track<'_>>)> = results
        .iter()
        .map(|(m, mission, r)| {
            (
                format!("{}: {:.2} kJ", m.name(), r.energy_kj.total),
                &mission.plan,
                crate::plots::plan_tracks(s, &mission.plan, None),
            )
        })
        .collect();
    top_view_panels(path, s, &panels)
}

/// The comparison table for the terminal.
pub fn table(results: &[(Method, Mission, VerifyReport)], slot: f64) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<18} {:>9} {:>9} {:>8} {:>8} {:>6} {:>9} {:>9} {:>9} {:>8}",
        "method",
        "total kJ",
        "UAV prop",
        "radio",
        "USV",
        "hovers",
        "time (s)",
        "rate",
        "sensing",
        "verified"
    );
    for row in rows(results, slot) {
        let m = |n: &str| {
            row.margins
                .iter()
                .find(|x| x.0 == n)
                .map_or(f64::NAN, |x| x.1)
        };
        let _ = writeln!(
            out,
            "{:<18} {:>9.2} {:>9.2} {:>8.2} {:>8.2} {:>6} {:>9.0} {:>+9.3} {:>+8.2}dB {:>8}",
            row.method,
            row.energy_kj.total,
            row.energy_kj.uav_propulsion,
            row.energy_kj.uav_radio,
            row.energy_kj.usv,
            row.hover_points,
            row.mission_s,
            m("rate"),
            m("sensing"),
            if row.verified { "yes" } else { "NO" }
        );
    }
    out
}
