//! What a study plots, computed from its rows alone ([`figure`]): energy lines with their
//! min-max bands over the layout seeds, or the `power` study's per-slot radiated power. The
//! sweep and a CSV read back plot through it alike.

use super::rows::Row;
use super::study::Study;

/// A plotted point: mean of the successful rows at one x, with their extremes.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotPoint {
    /// x value.
    pub x: f64,
    /// Mean y.
    pub y: f64,
    /// Smallest y.
    pub lo: f64,
    /// Largest y.
    pub hi: f64,
    /// Rows averaged.
    pub n: usize,
}

/// One plotted line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The panel it is drawn in (empty: the only panel).
    pub panel: String,
    /// Legend label.
    pub label: String,
    /// Points, by increasing x for energy lines, by time for power.
    pub points: Vec<PlotPoint>,
}

/// What a study plots, computed from its rows alone.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The study.
    pub study: Study,
    /// The lines.
    pub series: Vec<Series>,
}

/// The plotted values of a study from its rows: energy lines (mean, min and max over the seeds of
/// each x) for the line studies and the top-view studies (one point per panel), per-slot power
/// for `power`. Failed points are left out.
pub fn figure(study: Study, rows: &[Row]) -> Figure {
    fn line(series: &mut Vec<Series>, panel: &str, label: &str) -> usize {
        if let Some(i) = series
            .iter()
            .position(|s| s.panel == panel && s.label == label)
        {
            i
        } else {
            series.push(Series {
                panel: panel.to_string(),
                label: label.to_string(),
                points: Vec::new(),
            });
            series.len() - 1
        }
    }
    let mut series: Vec<Series> = Vec::new();
    let ok = rows.iter().filter(|r| r.error.is_empty());
    if study == Study::Power {
        let slot_rows: Vec<&Row> = ok.filter(|r| r.slot > 0).collect();
        for r in &slot_rows {
            let c = line(&mut series, &r.series, "communication");
            let s = line(&mut series, &r.series, "sensing");
            let at = |y| PlotPoint {
                x: r.time_s,
                y,
                lo: y,
                hi: y,
                n: 1,
            };
            series[c].points.push(at(r.comm_w));
            series[s].points.push(at(r.sensing_w));
        }
        return Figure { study, series };
    }
    let mut groups: Vec<(String, f64, Vec<f64>)> = Vec::new();
    for r in ok.filter(|r| r.slot == 0) {
        match groups
            .iter_mut()
            .find(|(s, x, _)| *s == r.series && *x == r.x)
        {
            Some(g) => g.2.push(r.total_kj),
            None => groups.push((r.series.clone(), r.x, vec![r.total_kj])),
        }
    }
    for (label, x, ys) in groups {
        let i = line(&mut series, "", &label);
        series[i].points.push(PlotPoint {
            x,
            y: ys.iter().sum::<f64>() / ys.len() as f64,
            lo: ys.iter().copied().fold(f64::INFINITY, f64::min),
            hi: ys.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            n: ys.len(),
        });
    }
    if study.is_line() {
        for s in &mut series {
            s.points.sort_by(|a, b| a.x.total_cmp(&b.x));
        }
    }
    Figure { study, series }
}
