//! The study's files: `findings.md` (the table as Markdown, with what "holds" means for each
//! row), `findings.json` (the table as data), the terminal summary, the pictures of the best
//! array, and [`holding_rows`], which reads a `findings.json` back for the tests' pinned
//! expectations.

use super::arrays::ArrayCase;
use super::measure::{Measurement, layout_def};
use super::rows::Finding;
use super::table::Table;
use crate::sweep::{self, Study};
use scenarios::Definition;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

impl Table {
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
