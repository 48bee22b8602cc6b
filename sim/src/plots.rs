//! SVG plots (plotters, SVG backend: no system fonts or bitmap codecs needed).

use crate::run::SlotRecord;
use models::Scenario;
use nalgebra::Vector2;
use planner::plan::Plan;
use plotters::prelude::*;
use std::path::Path;

/// The legend key of a line series: a short stroke of `color`, 2 px wide.
pub(crate) fn line_key(color: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
}

/// A named path to draw in a top view.
pub struct Track<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Points (m).
    pub points: Vec<Vector2<f64>>,
    /// Colour.
    pub color: RGBColor,
    /// Dashed (planned) or solid.
    pub dashed: bool,
}

fn to_err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Renders an SVG to a string with `draw`, then writes it atomically.
pub(crate) fn write_svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<(), String> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(to_err)?;
        draw(root.clone())?;
        root.present().map_err(to_err)?;
    }
    crate::output::write_atomic(path, buf.as_bytes()).map_err(to_err)
}

type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The obstacles' safety circles, filled grey.
fn draw_obstacles(chart: &mut Chart<'_, '_>, scenario: &Scenario) -> Result<(), String> {
    for o in &scenario.obstacles {
        let ring: Vec<(f64, f64)> = (0..=48)
            .map(|i| {
                let a = i as f64 / 48.0 * std::f64::consts::TAU;
                (
                    o.center.x + o.radius * a.cos(),
                    o.center.y + o.radius * a.sin(),
                )
            })
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                ring,
                RGBColor(150, 150, 150).mix(0.5).filled(),
            )))
            .map_err(to_err)?;
    }
    Ok(())
}

/// A square extent (m) around the targets, the start, the end and every track, 20 m margin.
fn square_extent<'t, 'a: 't>(
    scenario: &Scenario,
    tracks: impl Iterator<Item = &'t Track<'a>>,
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    square_extent_of(std::iter::once((scenario, tracks.collect::<Vec<_>>())))
}

/// A square extent (m) around several scenes (scenario and tracks), 20 m margin.
fn square_extent_of<'s, 't, 'a: 't>(
    scenes: impl Iterator<Item = (&'s Scenario, Vec<&'t Track<'a>>)>,
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let mut grow = |p: &Vector2<f64>| {
        x0 = x0.min(p.x);
        x1 = x1.max(p.x);
        y0 = y0.min(p.y);
        y1 = y1.max(p.y);
    };
    for (scenario, tracks) in scenes {
        scenario.targets.iter().for_each(&mut grow);
        for t in tracks {
            t.points.iter().for_each(&mut grow);
        }
        grow(&scenario.start);
        grow(&scenario.end);
    }
    let span = (x1 - x0).max(y1 - y0) + 40.0;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    (
        cx - span / 2.0..cx + span / 2.0,
        cy - span / 2.0..cy + span / 2.0,
    )
}

/// A top-view chart with metre axes: `(caption size, margin, x label area, y label area)`.
fn top_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
    (font, margin, x_area, y_area): (u32, u32, u32, u32),
    (xr, yr): (std::ops::Range<f64>, std::ops::Range<f64>),
) -> Result<Chart<'a, 'b>, String> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", font))
        .margin(margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(xr, yr)
        .map_err(to_err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(to_err)?;
    Ok(chart)
}

/// Top view: targets, obstacles, hover points, and the given tracks.
pub fn top_view(
    path: &Path,
    title: &str,
    scenario: &Scenario,
    plan: &Plan,
    tracks: &[Track<'_>],
) -> Result<(), String> {
    let (xr, yr) = square_extent(scenario, tracks.iter());
    write_svg(path, (760, 760), |root| {
        let mut chart = top_chart(&root, title, (20, 12, 36, 44), (xr.clone(), yr.clone()))?;
        draw_obstacles(&mut chart, scenario)?;
        for hp in &plan.hover_points {
            for &k in &hp.targets {
                let t = scenario.targets[k];
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(hp.position.x, hp.position.y), (t.x, t.y)],
                        RGBColor(255, 170, 0).mix(0.5),
                    )))
                    .map_err(to_err)?;
            }
        }
        for t in tracks {
            let pts: Vec<(f64, f64)> = t.points.iter().map(|p| (p.x, p.y)).collect();
            let color = t.color;
            let series = if t.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, color.stroke_width(2)))
            } else {
                chart.draw_series(LineSeries::new(pts, color.stroke_width(2)))
            };
            series
                .map_err(to_err)?
                .label(t.label)
                .legend(line_key(color));
        }
        chart
            .draw_series(
                scenario
                    .targets
                    .iter()
                    .map(|t| Circle::new((t.x, t.y), 4, RGBColor(220, 50, 50).filled())),
            )
            .map_err(to_err)?
            .label("targets")
            .legend(|(x, y)| Circle::new((x + 9, y), 4, RGBColor(220, 50, 50).filled()));
        chart
            .draw_series(plan.hover_points.iter().map(|h| {
                TriangleMarker::new(
                    (h.position.x, h.position.y),
                    7,
                    RGBColor(255, 150, 0).filled(),
                )
            }))
            .map_err(to_err)?
            .label("hover points")
            .legend(|(x, y)| TriangleMarker::new((x + 9, y), 6, RGBColor(255, 150, 0).filled()));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(to_err)?;
        Ok(())
    })
}

/// Several top views side by side (one per plan), sharing the scene's extent.
pub fn top_view_panels(
    path: &Path,
    scenario: &Scenario,
    panels: &[(String, &Plan, Vec<Track<'_>>)],
) -> Result<(), String> {
    let panels: Vec<(String, &Scenario, &Plan, &[Track<'_>])> = panels
        .iter()
        .map(|(title, plan, tracks)| (title.clone(), scenario, *plan, tracks.as_slice()))
        .collect();
    top_view_panels_of(path, &panels)
}

/// Several top views side by side, each of its own scenario (targets, obstacles), sharing one
/// extent that covers them all.
pub fn top_view_panels_of(
    path: &Path,
    panels: &[(String, &Scenario, &Plan, &[Track<'_>])],
) -> Result<(), String> {
    let n = panels.len().max(1) as u32;
    let (xr, yr) = square_extent_of(
        panels
            .iter()
            .map(|(_, scenario, _, tracks)| (*scenario, tracks.iter().collect())),
    );
    write_svg(path, (520 * n, 540), |root| {
        let areas = root.split_evenly((1, n as usize));
        for (area, (title, scenario, plan, tracks)) in areas.iter().zip(panels) {
            let mut chart = top_chart(area, title, (18, 10, 30, 40), (xr.clone(), yr.clone()))?;
            draw_obstacles(&mut chart, scenario)?;
            for t in tracks.iter() {
                let pts: Vec<(f64, f64)> = t.points.iter().map(|p| (p.x, p.y)).collect();
                chart
                    .draw_series(LineSeries::new(pts, t.color.stroke_width(2)))
                    .map_err(to_err)?;
            }
            chart
                .draw_series(
                    scenario
                        .targets
                        .iter()
                        .map(|t| Circle::new((t.x, t.y), 4, RGBColor(220, 50, 50).filled())),
                )
                .map_err(to_err)?;
            chart
                .draw_series(plan.hover_points.iter().map(|h| {
                    TriangleMarker::new(
                        (h.position.x, h.position.y),
                        7,
                        RGBColor(255, 150, 0).filled(),
                    )
                }))
                .map_err(to_err)?;
        }
        Ok(())
    })
}

/// Tracks of a plan (dashed) and, if given, of a run (solid).
pub fn plan_tracks<'a>(
    scenario: &Scenario,
    plan: &Plan,
    records: Option<&[SlotRecord]>,
) -> Vec<Track<'a>> {
    let start = scenario.start;
    let mut tracks = vec![
        Track {
            label: "UAV planned",
            points: std::iter::once(start)
                .chain(plan.slots.iter().map(|s| Vector2::new(s.uav.x, s.uav.y)))
                .collect(),
            color: RGBColor(255, 140, 0),
            dashed: true,
        },
        Track {
            label: "USV planned",
            points: std::iter::once(start)
                .chain(plan.slots.iter().map(|s| s.usv))
                .collect(),
            color: RGBColor(0, 110, 230),
            dashed: true,
        },
    ];
    if let Some(rs) = records {
        tracks.push(Track {
            label: "UAV realized",
            points: std::iter::once(start)
                .chain(rs.iter().map(|r| r.realized_uav))
                .collect(),
            color: RGBColor(200, 90, 0),
            dashed: false,
        });
        tracks.push(Track {
            label: "USV realized",
            points: std::iter::once(start)
                .chain(rs.iter().map(|r| r.realized_usv))
                .collect(),
            color: RGBColor(0, 60, 160),
            dashed: false,
        });
    }
    tracks
}

/// Cumulative planned and realized energy, and radiated powers, over time.
pub fn energy_over_time(path: &Path, title: &str, records: &[SlotRecord]) -> Result<(), String> {
    let mut cp = Vec::with_capacity(records.len());
    let mut cr = Vec::with_capacity(records.len());
    let (mut a, mut b) = (0.0, 0.0);
    for r in records {
        a += r.planned.total() / 1e3;
        b += r.realized.total() / 1e3;
        cp.push((r.n as f64, a));
        cr.push((r.n as f64, b));
    }
    let n = records.len().max(1) as f64;
    let top = a.max(b).max(1e-3) * 1.05;
    let pmax = records
        .iter()
        .map(|r| r.comm_power + r.sensing_power)
        .fold(1.0, f64::max)
        * 1.1;
    write_svg(path, (900, 640), |root| {
        let (upper, lower) = root.split_vertically(340);
        let mut c1 = ChartBuilder::on(&upper)
            .caption(title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..n, 0.0..top)
            .map_err(to_err)?;
        c1.configure_mesh()
            .x_desc("slot")
            .y_desc("cumulative energy (kJ)")
            .draw()
            .map_err(to_err)?;
        c1.draw_series(DashedLineSeries::new(
            cp,
            6,
            4,
            RGBColor(120, 120, 120).stroke_width(2),
        ))
        .map_err(to_err)?
        .label("planned")
        .legend(line_key(RGBColor(120, 120, 120)));
        c1.draw_series(LineSeries::new(cr, RGBColor(220, 50, 50).stroke_width(2)))
            .map_err(to_err)?
            .label("realized")
            .legend(line_key(RGBColor(220, 50, 50)));
        c1.configure_series_labels()
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(to_err)?;
        let mut c2 = ChartBuilder::on(&lower)
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..n, 0.0..pmax)
            .map_err(to_err)?;
        c2.configure_mesh()
            .x_desc("slot")
            .y_desc("radiated power (W)")
            .draw()
            .map_err(to_err)?;
        c2.draw_series(LineSeries::new(
            records.iter().map(|r| (r.n as f64, r.comm_power)),
            RGBColor(0, 110, 230).stroke_width(2),
        ))
        .map_err(to_err)?
        .label("communication")
        .legend(line_key(RGBColor(0, 110, 230)));
        c2.draw_series(LineSeries::new(
            records.iter().map(|r| (r.n as f64, r.sensing_power)),
            RGBColor(255, 120, 0).stroke_width(2),
        ))
        .map_err(to_err)?
        .label("sensing")
        .legend(line_key(RGBColor(255, 120, 0)));
        c2.configure_series_labels()
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(to_err)?;
        Ok(())
    })
}

/// A histogram of `values` (20 bins).
pub fn histogram(path: &Path, title: &str, x_desc: &str, values: &[f64]) -> Result<(), String> {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0)
    };
    let bins = 20;
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for &v in values {
        let b = (((v - lo) / width) as usize).min(bins - 1);
        counts[b] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    write_svg(path, (720, 420), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(to_err)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("runs")
            .draw()
            .map_err(to_err)?;
        chart
            .draw_series(counts.iter().enumerate().map(|(i, &c)| {
                let x0 = lo + i as f64 * width;
                Rectangle::new(
                    [(x0, 0.0), (x0 + width, c as f64)],
                    RGBColor(0, 110, 230).mix(0.7).filled(),
                )
            }))
            .map_err(to_err)?;
        Ok(())
    })
}
