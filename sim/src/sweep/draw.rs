//! A study's pictures (`<study>.svg`): line plots of a [`Figure`] ([`draw_lines`]) and, for the
//! `wave` and `k` studies, the plans' top views side by side.

use super::figure::{Figure, Series};
use super::rows::Row;
use super::study::Study;
use crate::plots::{Track, line_key, plan_tracks, top_view_panels_of, write_svg};
use models::Scenario;
use plotters::prelude::*;
use std::path::Path;

const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 110, 230),
    RGBColor(255, 120, 0),
    RGBColor(40, 160, 60),
    RGBColor(200, 40, 40),
    RGBColor(140, 80, 200),
    RGBColor(90, 90, 90),
];

/// Line plots: one panel per distinct `panel` of the figure, stacked; a min-max band where a
/// point averages several rows. `scenario` names the base scenario in the titles.
pub fn draw_lines(path: &Path, fig: &Figure, scenario: &str) -> Result<(), String> {
    let mut panels: Vec<&str> = Vec::new();
    for s in &fig.series {
        if !panels.contains(&s.panel.as_str()) {
            panels.push(&s.panel);
        }
    }
    if panels.is_empty() {
        panels.push("");
    }
    let y_label = if fig.study == Study::Power {
        "radiated power (W)"
    } else {
        "total energy (kJ)"
    };
    let height = 420 * panels.len() as u32;
    let to_err = |e: &dyn std::fmt::Display| e.to_string();
    write_svg(path, (860, height), |root| {
        let areas = root.split_evenly((panels.len(), 1));
        for (area, panel) in areas.iter().zip(&panels) {
            let lines: Vec<&Series> = fig.series.iter().filter(|s| s.panel == *panel).collect();
            let all = lines.iter().flat_map(|s| &s.points);
            let (mut x0, mut x1, mut y0, mut y1) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for p in all {
                x0 = x0.min(p.x);
                x1 = x1.max(p.x);
                y0 = y0.min(p.lo);
                y1 = y1.max(p.hi);
            }
            if !x0.is_finite() {
                (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
            }
            let (dx, dy) = ((x1 - x0).max(1e-9) * 0.05, (y1 - y0).max(1e-3) * 0.1);
            let y_floor = if fig.study == Study::Power {
                0.0
            } else {
                y0 - dy
            };
            let title = if panel.is_empty() {
                format!("{scenario}: {}", fig.study.name())
            } else {
                format!("{scenario}: {panel}")
            };
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(52)
                .build_cartesian_2d(x0 - dx..x1 + dx, y_floor..y1 + dy)
                .map_err(|e| to_err(&e))?;
            chart
                .configure_mesh()
                .x_desc(fig.study.x_label())
                .y_desc(y_label)
                .draw()
                .map_err(|e| to_err(&e))?;
            for (i, s) in lines.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                if s.points.iter().any(|p| p.n > 1) {
                    let band: Vec<(f64, f64)> = s
                        .points
                        .iter()
                        .map(|p| (p.x, p.hi))
                        .chain(s.points.iter().rev().map(|p| (p.x, p.lo)))
                        .collect();
                    chart
                        .draw_series(std::iter::once(Polygon::new(
                            band,
                            color.mix(0.18).filled(),
                        )))
                        .map_err(|e| to_err(&e))?;
                }
                let pts: Vec<(f64, f64)> = s.points.iter().map(|p| (p.x, p.y)).collect();
                chart
                    .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                    .map_err(|e| to_err(&e))?
                    .label(s.label.clone())
                    .legend(line_key(color));
                if fig.study != Study::Power {
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                        .map_err(|e| to_err(&e))?;
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(|e| to_err(&e))?;
        }
        Ok(())
    })
}

/// Top views side by side, titled with the energy the figure holds for each panel.
pub(super) fn draw_top_views(
    path: &Path,
    fig: &Figure,
    plans: &[(&Row, &Scenario, &planner::Plan)],
    base: &Scenario,
) -> Result<(), String> {
    let tracks: Vec<Vec<Track<'_>>> = plans
        .iter()
        .map(|(_, s, p)| plan_tracks(s, p, None))
        .collect();
    let panels: Vec<(String, &Scenario, &planner::Plan, &[Track<'_>])> = plans
        .iter()
        .zip(&tracks)
        .map(|((row, s, p), t)| {
            let kj = fig
                .series
                .iter()
                .find(|x| x.label == row.series)
                .and_then(|x| x.points.first())
                .map_or(f64::NAN, |x| x.y);
            (
                format!("{}: {kj:.2} kJ, {:.0} s", row.series, row.mission_s),
                *s,
                *p,
                t.as_slice(),
            )
        })
        .collect();
    if panels.is_empty() {
        // Every point failed: an empty chart says so rather than leaving an old picture.
        return draw_lines(path, fig, &base.name);
    }
    top_view_panels_of(path, &panels)
}
