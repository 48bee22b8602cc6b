//! A study's rows and `<study>.csv`: one [`Row`] per plan (and per slot of the `power` study),
//! written and read back by column name through the crate's `csv_cells` (NaN is an empty cell),
//! so a CSV re-plots to the same figure.

use super::error::SweepError;
use super::study::Point;
use crate::csv_cells::{number, quoted, shortest_or_empty};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One row of `<study>.csv`. A whole-plan row has `slot = 0`; the `power` study adds one row per
/// slot (`slot = n ≥ 1`), whose energy columns are that slot's energy. NaN is an empty cell.
/// The columns are the fields, by name (the crate's `csv_cells` gives the cells' formats).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Index of the point (plan) within the study.
    pub point: usize,
    /// The figure line (`Gamma_s = 3 dB`, `p_max = 20 W`, ...).
    pub series: String,
    /// The swept value (σ, Z, Γ_c, p_max, v_max^w or K).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub x: f64,
    /// Layout seed (0 when the layout is fixed).
    pub seed: u64,
    /// Base scenario name.
    pub scenario: String,
    /// 0 for the plan's row, n for slot n.
    pub slot: usize,
    /// Start of the slot (s); NaN in a plan row.
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub time_s: f64,
    /// `flying` or `hovering` in a slot row; empty in a plan row.
    pub mode: String,
    /// Total energy (kJ), recomputed by the verifier (plan row) or the slot's (slot row).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub total_kj: f64,
    /// UAV propulsion energy (kJ).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub uav_propulsion_kj: f64,
    /// UAV radiated energy (kJ).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub uav_radio_kj: f64,
    /// USV energy (kJ).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub usv_kj: f64,
    /// Mission time (s).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub mission_s: f64,
    /// Hover points of the plan.
    pub hover_points: usize,
    /// Hover slots of the plan.
    pub hover_slots: usize,
    /// Whether the verifier accepts the plan.
    pub verified: bool,
    /// Communication power ‖w‖² of the slot (W); NaN in a plan row.
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub comm_w: f64,
    /// Sensing power Σ‖v_k‖² of the slot (W); NaN in a plan row.
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub sensing_w: f64,
    /// Why the point failed; empty when it did not.
    #[serde(serialize_with = "quoted")]
    pub error: String,
}

/// The CSV header: the columns of [`Row`], in order.
pub const HEADER: &str = "point,series,x,seed,scenario,slot,time_s,mode,total_kj,uav_propulsion_kj,uav_radio_kj,usv_kj,mission_s,hover_points,hover_slots,verified,comm_w,sensing_w,error";

impl Row {
    /// The row of a point that failed with `error` (also the head of a plan row).
    pub(super) fn failed(p: &Point, base: &str, error: String) -> Row {
        Row {
            point: p.index,
            series: p.series.clone(),
            x: p.x,
            seed: p.seed,
            scenario: base.replace([',', '"'], "_"),
            slot: 0,
            time_s: f64::NAN,
            mode: String::new(),
            total_kj: f64::NAN,
            uav_propulsion_kj: f64::NAN,
            uav_radio_kj: f64::NAN,
            usv_kj: f64::NAN,
            mission_s: f64::NAN,
            hover_points: 0,
            hover_slots: 0,
            verified: false,
            comm_w: f64::NAN,
            sensing_w: f64::NAN,
            error: error.replace(['"', ','], "'").replace('\n', " "),
        }
    }

    /// The row as one CSV line (no newline).
    pub fn csv(&self) -> String {
        csv_text(std::slice::from_ref(self), false)
            .map(|t| t.trim_end_matches('\n').to_string())
            .unwrap_or_default()
    }
}

/// The text of `<study>.csv`: the header and one line per row.
pub fn csv_text(rows: &[Row], header: bool) -> Result<String, String> {
    crate::csv_cells::to_text(rows, header)
}

/// Reads the rows of a `<study>.csv` text (columns by name); `file` names it in errors.
pub fn rows_of_csv(text: &str, file: &Path) -> Result<Vec<Row>, SweepError> {
    let mut reader = crate::csv_cells::reader(text);
    let mut rows = Vec::new();
    for row in reader.deserialize::<Row>() {
        rows.push(row.map_err(|e| SweepError::Read {
            path: file.to_path_buf(),
            line: e.position().map_or(0, |p| p.line() as usize),
            message: match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => err.to_string(),
                _ => e.to_string(),
            },
        })?);
    }
    Ok(rows)
}

/// Reads a `<study>.csv` back.
pub fn read_csv(path: &Path) -> Result<Vec<Row>, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|e| SweepError::Read {
        path: path.to_path_buf(),
        line: 0,
        message: e.to_string(),
    })?;
    rows_of_csv(&text, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::study::{Study, Values, points};

    #[test]
    fn a_row_survives_its_csv_line() {
        let def = scenarios::builtin("paper-default").unwrap();
        let p = &points(Study::Power, &def, 1, &Values::default_for(Study::Power)).unwrap()[1];
        let mut r = Row::failed(p, "paper-default", "bad, \"very\"\nbad".into());
        assert_eq!(r.error, "bad' 'very' bad");
        let parse = |line: &str| {
            rows_of_csv(&format!("{HEADER}\n{line}\n"), Path::new("t.csv")).unwrap()[0].clone()
        };
        assert_eq!(parse(&r.csv()).csv(), r.csv());
        assert_eq!(
            r.csv(),
            "1,p_max = 15 W,15,0,paper-default,0,,,,,,,,0,0,false,,,\"bad' 'very' bad\""
        );
        r.total_kj = 0.1 + 0.2;
        r.error.clear();
        let back = parse(&r.csv());
        assert_eq!(back.total_kj.to_bits(), r.total_kj.to_bits());
        assert!(back.comm_w.is_nan());
        assert_eq!(back.series, "p_max = 15 W");
        assert!(
            r.csv().ends_with(",\"\""),
            "an empty error is still a quoted cell"
        );
        // The header is the fields' names, in the file's historic order.
        assert_eq!(
            csv_text(&[back], true).unwrap().lines().next(),
            Some(HEADER)
        );
    }

    #[test]
    fn a_bad_cell_is_an_error_naming_the_file_and_line() {
        let text =
            format!("{HEADER}\n0,proposed,30,1,paper-default,0,,,forty,,,,,0,0,true,,,\"\"\n");
        let e = rows_of_csv(&text, Path::new("sigma.csv")).unwrap_err();
        let m = e.to_string();
        assert!(m.starts_with("sigma.csv: line 2: "), "{m}");
        assert!(m.contains("`forty` is not a number"), "{m}");
    }
}
