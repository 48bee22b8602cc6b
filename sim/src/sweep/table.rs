//! A study's terminal table: per line and x the mean, least and largest energy and how many
//! points verified (for `power`, each p_max's energy and peak powers), and the failed points.

use super::rows::Row;
use super::run::StudyResult;
use super::study::{Study, fmt_value};
use std::fmt::Write as _;

/// The terminal table of a study.
pub fn table(result: &StudyResult) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: {} points, {} failed",
        result.study.name(),
        result.points,
        result.failed_points
    );
    if result.study == Study::Power {
        let _ = writeln!(
            out,
            "  {:<16} {:>9} {:>7} {:>7} {:>12} {:>12}",
            "series", "total kJ", "hovers", "time s", "max comm W", "max sense W"
        );
        for head in result.rows.iter().filter(|r| r.slot == 0) {
            let slots = result
                .rows
                .iter()
                .filter(|r| r.point == head.point && r.slot > 0);
            let (c, s) = slots.fold((f64::NAN, f64::NAN), |(c, s), r| {
                (c.max(r.comm_w), s.max(r.sensing_w))
            });
            let _ = writeln!(
                out,
                "  {:<16} {:>9.2} {:>7} {:>7.0} {:>12.2} {:>12.2}{}",
                head.series,
                head.total_kj,
                head.hover_points,
                head.mission_s,
                c,
                s,
                flag(head)
            );
        }
        return out;
    }
    let _ = writeln!(
        out,
        "  {:<22} {:>8} {:>9} {:>9} {:>9} {:>5}",
        "series", "x", "mean kJ", "min kJ", "max kJ", "ok"
    );
    for s in &result.figure.series {
        for p in &s.points {
            let total = result
                .rows
                .iter()
                .filter(|r| r.slot == 0 && r.series == s.label && r.x == p.x)
                .count();
            let _ = writeln!(
                out,
                "  {:<22} {:>8} {:>9.2} {:>9.2} {:>9.2} {:>2}/{:<2}",
                s.label,
                fmt_value(p.x),
                p.y,
                p.lo,
                p.hi,
                p.n,
                total
            );
        }
    }
    for r in result
        .rows
        .iter()
        .filter(|r| r.slot == 0 && (!r.error.is_empty() || !r.verified))
    {
        let _ = writeln!(
            out,
            "  point {} ({}, x = {}, seed {}): {}",
            r.point,
            r.series,
            fmt_value(r.x),
            r.seed,
            if r.error.is_empty() {
                "plan does not verify"
            } else {
                &r.error
            }
        );
    }
    out
}

fn flag(r: &Row) -> &'static str {
    if !r.error.is_empty() {
        "  FAILED"
    } else if !r.verified {
        "  (not verified)"
    } else {
        ""
    }
}
