//! The rerun recording of a run (`recording.rrd`): timelines `slot` and `sim_time`; targets,
//! obstacles, a grid of current arrows and the hover points; planned and realized UAV and USV
//! paths; the UAV-USV link coloured by its rate margin; time series of powers, rate, sensing
//! SINRs and cumulative energies, and of the link's fading gain, design gain and margin.
//!
//! Compiled with the `recording` cargo feature of `sim` (on by default): rerun's SDK (`re_sdk`,
//! whose archetypes are `re_sdk_types`'s; the `rerun` facade re-exports both) is most of a first
//! build, and a user who only plans does not need it.

use crate::run::SlotRecord;
use models::{CurrentField, Scenario};
use planner::plan::Plan;
use re_sdk_types::archetypes::{
    Arrows3D, Clear, Cylinders3D, LineStrips3D, Points3D, Scalars, SeriesLines,
};
use std::collections::BTreeSet;
use std::path::Path;

/// Writes the recording to `path` (through a temporary file, renamed when complete).
pub fn write_recording(
    path: &Path,
    scenario: &Scenario,
    plan: &Plan,
    records: &[SlotRecord],
) -> Result<(), String> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let tmp = dir.join(format!(".recording.rrd.tmp-{}", std::process::id()));
    let result = log_all(&tmp, scenario, plan, records);
    match result {
        Ok(()) => std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display())),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn log_all(
    path: &Path,
    scenario: &Scenario,
    plan: &Plan,
    records: &[SlotRecord],
) -> Result<(), String> {
    let err = |e: re_sdk::RecordingStreamError| e.to_string();
    let rec = re_sdk::RecordingStreamBuilder::new("isac-uav-usv")
        .recording_id(format!("{}-{}", scenario.name, records.len()))
        .enabled(true)
        .save(path)
        .map_err(err)?;
    rec.set_log_time_enabled(false);
    let p = &scenario.params;
    let h = p.altitude as f32;
    let pt = |x: f64, y: f64, z: f32| [x as f32, y as f32, z];
    // Static scene.
    rec.log_static(
        "world/targets",
        &Points3D::new(scenario.targets.iter().map(|t| pt(t.x, t.y, 0.0)))
            .with_colors([[220, 50, 50]])
            .with_radii([2.0])
            .with_labels(
                scenario
                    .targets
                    .iter()
                    .enumerate()
                    .map(|(k, _)| format!("t{k}")),
            ),
    )
    .map_err(err)?;
    if !scenario.obstacles.is_empty() {
        rec.log_static(
            "world/obstacles",
            &Cylinders3D::from_lengths_and_radii(
                scenario.obstacles.iter().map(|_| 4.0f32),
                scenario.obstacles.iter().map(|o| o.radius as f32),
            )
            .with_centers(
                scenario
                    .obstacles
                    .iter()
                    .map(|o| pt(o.center.x, o.center.y, 0.0)),
            )
            .with_colors([[120, 120, 120]]),
        )
        .map_err(err)?;
    }
    let (mut origins, mut vectors) = (Vec::new(), Vec::new());
    for i in 0..=10 {
        for j in 0..=10 {
            let b = scenario.start
                + (scenario.end - scenario.start)
                    .component_mul(&nalgebra::Vector2::new(i as f64 / 10.0, j as f64 / 10.0));
            let w = scenario.current.velocity_at(&b, 0.0) * 5.0;
            origins.push(pt(b.x, b.y, 0.0));
            vectors.push([w.x as f32, w.y as f32, 0.0]);
        }
    }
    rec.log_static(
        "world/current",
        &Arrows3D::from_vectors(vectors)
            .with_origins(origins)
            .with_colors([[80, 140, 255]]),
    )
    .map_err(err)?;
    rec.log_static(
        "world/hover_points",
        &Points3D::new(
            plan.hover_points
                .iter()
                .map(|hp| pt(hp.position.x, hp.position.y, h)),
        )
        .with_colors([[255, 170, 0]])
        .with_radii([3.0])
        .with_labels((1..=plan.hover_points.len()).map(|e| format!("hover {e}"))),
    )
    .map_err(err)?;
    let planned_uav: Vec<[f32; 3]> = std::iter::once(pt(scenario.start.x, scenario.start.y, h))
        .chain(plan.slots.iter().map(|s| pt(s.uav.x, s.uav.y, h)))
        .collect();
    let planned_usv: Vec<[f32; 3]> = std::iter::once(pt(scenario.start.x, scenario.start.y, 0.0))
        .chain(plan.slots.iter().map(|s| pt(s.usv.x, s.usv.y, 0.0)))
        .collect();
    rec.log_static(
        "world/uav/planned",
        &LineStrips3D::new([planned_uav])
            .with_colors([[255, 200, 120]])
            .with_radii([0.4]),
    )
    .map_err(err)?;
    rec.log_static(
        "world/usv/planned",
        &LineStrips3D::new([planned_usv])
            .with_colors([[120, 200, 255]])
            .with_radii([0.4]),
    )
    .map_err(err)?;
    for (name, color) in [
        ("plots/power/comm", [0, 150, 255]),
        ("plots/power/sensing", [255, 120, 0]),
        ("plots/rate", [0, 200, 100]),
        ("plots/energy/planned", [150, 150, 150]),
        ("plots/energy/realized", [220, 50, 50]),
    ] {
        rec.log_static(
            name,
            &SeriesLines::new().with_colors([color]).with_names([name]),
        )
        .map_err(err)?;
    }
    // Per slot.
    let mut uav_path = vec![pt(scenario.start.x, scenario.start.y, h)];
    let mut usv_path = vec![pt(scenario.start.x, scenario.start.y, 0.0)];
    let (mut cum_planned, mut cum_realized) = (0.0, 0.0);
    for r in records {
        rec.set_time_sequence("slot", r.n as i64);
        rec.set_duration_secs("sim_time", r.n as f64 * p.slot);
        uav_path.push(pt(r.realized_uav.x, r.realized_uav.y, h));
        usv_path.push(pt(r.realized_usv.x, r.realized_usv.y, 0.0));
        rec.log(
            "world/uav/realized",
            &LineStrips3D::new([uav_path.clone()])
                .with_colors([[255, 140, 0]])
                .with_radii([0.6]),
        )
        .map_err(err)?;
        rec.log(
            "world/usv/realized",
            &LineStrips3D::new([usv_path.clone()])
                .with_colors([[0, 120, 255]])
                .with_radii([0.6]),
        )
        .map_err(err)?;
        rec.log(
            "world/uav/position",
            &Points3D::new([pt(r.realized_uav.x, r.realized_uav.y, h)])
                .with_colors([[255, 140, 0]])
                .with_radii([2.5]),
        )
        .map_err(err)?;
        rec.log(
            "world/usv/position",
            &Points3D::new([pt(r.realized_usv.x, r.realized_usv.y, 0.0)])
                .with_colors([[0, 120, 255]])
                .with_radii([2.5]),
        )
        .map_err(err)?;
        // The link: green with margin, red below Γ_c.
        let margin = (r.rate - p.gamma_c).clamp(-1.0, 1.0);
        let color = if margin >= 0.0 {
            [(80.0 * (1.0 - margin)) as u8, 200, 80]
        } else {
            [230, (120.0 * (1.0 + margin)) as u8, 60]
        };
        rec.log(
            "world/link",
            &LineStrips3D::new([vec![
                pt(r.realized_uav.x, r.realized_uav.y, h),
                pt(r.realized_usv.x, r.realized_usv.y, 0.0),
            ]])
            .with_colors([color])
            .with_radii([0.3]),
        )
        .map_err(err)?;
        if !r.sensing.is_empty() {
            let beams: Vec<Vec<[f32; 3]>> = r
                .sensing
                .iter()
                .map(|(k, _)| {
                    let t = scenario.targets[*k];
                    vec![pt(r.realized_uav.x, r.realized_uav.y, h), pt(t.x, t.y, 0.0)]
                })
                .collect();
            rec.log(
                "world/sensing",
                &LineStrips3D::new(beams).with_colors([[255, 60, 160]]),
            )
            .map_err(err)?;
        } else {
            rec.log("world/sensing", &Clear::flat()).map_err(err)?;
        }
        cum_planned += r.planned.total() / 1e3;
        cum_realized += r.realized.total() / 1e3;
        for (name, value) in [
            ("plots/power/comm", r.comm_power),
            ("plots/power/sensing", r.sensing_power),
            ("plots/rate", r.rate),
            ("plots/energy/planned", cum_planned),
            ("plots/energy/realized", cum_realized),
        ] {
            rec.log(name, &Scalars::single(value)).map_err(err)?;
        }
        for (k, g) in &r.sensing {
            rec.log(
                format!("plots/snr/t{k}"),
                &Scalars::single(10.0 * g.max(1e-12).log10()),
            )
            .map_err(err)?;
        }
        log_link(&rec, r)?;
    }
    rec.flush_blocking().map_err(|e| e.to_string())?;
    drop(rec);
    Ok(())
}

/// Reads a recording file back with rerun's own decoder and returns the entity paths of its
/// data (`/world/targets`, `/plots/rate`, ...): what a viewer would list. The tests check the
/// recordings with it; it needs no more of the SDK than writing does.
pub fn read_entity_paths(path: &Path) -> Result<BTreeSet<String>, String> {
    use re_sdk::external::re_log_encoding::DecoderApp;
    use re_sdk::log::{Chunk, LogMsg};
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let bad =
        |e: &dyn std::fmt::Display| format!("{}: not a readable recording: {e}", path.display());
    let decoder = DecoderApp::decode_eager(std::io::BufReader::new(file)).map_err(|e| bad(&e))?;
    let mut out = BTreeSet::new();
    for msg in decoder {
        if let LogMsg::ArrowMsg(_, arrow) = msg.map_err(|e| bad(&e))? {
            let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| bad(&e))?;
            out.insert(chunk.entity_path().to_string());
        }
    }
    Ok(out)
}

/// The link's fading, per slot (dB): the true gain `|ι|²`, the gain the communication beam was
/// designed for, and the fading margin (the replanner's mean gain over the design gain).
fn log_link(rec: &re_sdk::RecordingStream, r: &SlotRecord) -> Result<(), String> {
    for (name, value) in [
        ("plots/link/fading_gain_db", 10.0 * r.fading_gain.log10()),
        ("plots/link/design_gain_db", 10.0 * r.design_gain.log10()),
        ("plots/link/margin_db", r.margin_db),
    ] {
        rec.log(name, &Scalars::single(value))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}
