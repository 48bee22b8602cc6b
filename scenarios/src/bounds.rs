//! The model's range: how large a scenario may be, so that the physics and the solvers represent
//! it faithfully and a plan takes bounded time and memory. A scenario outside it is refused at
//! load, before any planning, with a one-line reason that names the field (exit status 2 in
//! `sim`).
//!
//! Why these bounds:
//!
//! * **Coordinates** (`start`, `end`, `targets`, obstacle centres and the generators' centre and
//!   box), `|x|, |y| ≤` [`MAX_COORD`] = 10 km, and the altitude below it too. The Rapier world
//!   stores positions in `f32` as given (no shifted origin): at 10 km one `f32` step is 1 mm,
//!   and a physics substep moves a vehicle by a few millimetres to metres, so rounding stays
//!   below a millimetre per substep against the Monte Carlo studies' 0.3 m position noise and
//!   the planner's 0.5 m obstacle buffer; at 1e12 m one step is 65 km, and the solvers (Clarabel, tolerances near 1e-8)
//!   would see squared distances of 1e24 m² beside per-slot steps of metres. 10 km is 30 times
//!   the built-in layouts' extent (the largest layout measured to plan, 200 targets, spans 600 m;
//!   wider ones are inside the range but unmeasured). Place the origin near the mission (local
//!   metres, not UTM).
//! * **Target count** `1..=`[`MAX_TARGETS`], explicit or generated: the planner's work grows
//!   with `K` (ordering, one P6 per hover slot); 10 000 is ten times the 1000 targets the planner
//!   is meant to scale to (issue 17).
//! * **Obstacles**: at most [`MAX_OBSTACLES`], each radius at most [`MAX_COORD`]. Every
//!   obstacle is a keep-out row in every slot of P4 and P7, so rows grow as slots × obstacles.
//! * **Mission length**: a lower bound on the slots any plan needs (the UAV's straight path
//!   from the start to within sensing reach of the farthest-out target and on to the end at
//!   `v_uav_max`, the USV's straight path at `v_usv_max` over ground, and
//!   `ceil(K / z_max)` hover slots) must not exceed [`MAX_SLOTS`]: plan, outputs and
//!   recording grow with the slot count (`plan.json` about 1 kB per slot), and 100 000 slots is
//!   28 h at one-second slots.
//! * **Time and speed scales**: `slot` in [[`MIN_SLOT`], [`MAX_SLOT`]] s (the model takes one
//!   straight segment and one current sample per slot, and Rapier integrates a slot in
//!   `--substeps` steps); `v_uav_max < u_tip` (the rotor power model of eq. (fly11) is for
//!   advance ratios `v / U_tip` below one); `v_usv_max` and `|current.vw_max|` at most
//!   [`MAX_WATER_SPEED`] (about 100 knots, beyond any surface vessel or sea current).
//!
//! Every built-in scenario, the generated `paper-default` layouts and uniform layouts of up to
//! 1000 targets over a 2 km square are well inside.

use models::Scenario;
use nalgebra::Vector2;

/// Largest absolute coordinate of any position, and largest altitude and obstacle radius (m).
pub const MAX_COORD: f64 = 1e4;
/// Largest target count, explicit or generated.
pub const MAX_TARGETS: usize = 10_000;
/// Largest number of obstacles.
pub const MAX_OBSTACLES: usize = 1000;
/// Largest lower bound on a plan's slot count.
pub const MAX_SLOTS: usize = 100_000;
/// Shortest slot `δ` (s).
pub const MIN_SLOT: f64 = 0.01;
/// Longest slot `δ` (s).
pub const MAX_SLOT: f64 = 10.0;
/// Largest USV speed and current amplitude (m/s).
pub const MAX_WATER_SPEED: f64 = 50.0;

/// Checks that a point lies within the model's coordinate range.
pub fn check_point(field: &str, p: &Vector2<f64>) -> Result<(), String> {
    if p.x.abs() <= MAX_COORD && p.y.abs() <= MAX_COORD {
        Ok(())
    } else {
        Err(format!(
            "{field} = [{}, {}]: coordinates must be within ±{MAX_COORD} m (local metres: \
             put the origin near the mission)",
            p.x, p.y
        ))
    }
}

/// Checks a length (an altitude, a radius, a spread) against the model's range.
pub fn check_length(field: &str, value: f64) -> Result<(), String> {
    if value.abs() <= MAX_COORD {
        Ok(())
    } else {
        Err(format!("{field} = {value}: must be at most {MAX_COORD} m"))
    }
}

/// Checks a target count against `1..=MAX_TARGETS`.
pub fn check_count(field: &str, count: usize) -> Result<(), String> {
    if (1..=MAX_TARGETS).contains(&count) {
        Ok(())
    } else {
        Err(format!("{field} = {count}: must be in 1..={MAX_TARGETS}"))
    }
}

/// A lower bound on the number of slots of any plan of `s` (see the module doc). Assumes the
/// scenario passed [`Scenario::validate`] (finite values, positive speeds and slot).
pub fn slots_lower_bound(s: &Scenario) -> f64 {
    let p = &s.params;
    let reach = models::thresholds::sensing_reach(p, 1).unwrap_or(0.0);
    let uav_path = s
        .targets
        .iter()
        .map(|t| ((t - s.start).norm() + (s.end - t).norm() - 2.0 * reach).max(0.0))
        .fold((s.end - s.start).norm(), f64::max);
    // v_usv_max bounds the USV's speed over ground.
    let travel = (uav_path / p.v_uav_max).max((s.end - s.start).norm() / p.v_usv_max) / p.slot;
    let hovers = s.targets.len().div_ceil(p.z_max.max(1)) as f64;
    travel.ceil().max(hovers)
}

/// Checks a validated scenario against the model's range; the first offending field, named as
/// in a scenario file, and what is allowed.
pub fn check(s: &Scenario) -> Result<(), String> {
    check_point("start", &s.start)?;
    check_point("end", &s.end)?;
    check_count("targets (count)", s.targets.len())?;
    for (k, t) in s.targets.iter().enumerate() {
        check_point(&format!("targets[{k}]"), t)?;
    }
    if s.obstacles.len() > MAX_OBSTACLES {
        return Err(format!(
            "obstacles: {} given, at most {MAX_OBSTACLES} allowed",
            s.obstacles.len()
        ));
    }
    for (i, o) in s.obstacles.iter().enumerate() {
        check_point(&format!("obstacles[{i}].center"), &o.center)?;
        check_length(&format!("obstacles[{i}].radius"), o.radius)?;
    }
    let p = &s.params;
    check_length("params.altitude", p.altitude)?;
    if !(MIN_SLOT..=MAX_SLOT).contains(&p.slot) {
        return Err(format!(
            "params.slot = {}: must be in [{MIN_SLOT}, {MAX_SLOT}] s",
            p.slot
        ));
    }
    if p.v_uav_max >= p.u_tip {
        return Err(format!(
            "params.v_uav_max = {}: must be below params.u_tip = {} m/s (the rotor power \
             model, eq. (fly11), holds for advance ratios below one)",
            p.v_uav_max, p.u_tip
        ));
    }
    if p.v_usv_max > MAX_WATER_SPEED {
        return Err(format!(
            "params.v_usv_max = {}: must be at most {MAX_WATER_SPEED} m/s",
            p.v_usv_max
        ));
    }
    if let models::Current::Wave { vw_max } = s.current
        && vw_max.abs() > MAX_WATER_SPEED
    {
        return Err(format!(
            "current.vw_max = {vw_max}: must be within ±{MAX_WATER_SPEED} m/s"
        ));
    }
    let slots = slots_lower_bound(s);
    if slots > MAX_SLOTS as f64 {
        return Err(format!(
            "params.slot = {} s: the mission needs at least {slots} slots, more than the \
             {MAX_SLOTS} allowed (longer slots, faster vehicles or a smaller layout)",
            p.slot
        ));
    }
    Ok(())
}
