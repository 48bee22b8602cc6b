//! What the closed loop does about a scenario's faults (`[faults]`, [`models::Faults`];
//! `docs/model.md` §28), and what it reports of them.
//!
//! * **Thrust loss**: the world's USV thrust limit falls from the fault's slot; the loop is not
//!   told, its controllers saturate and the replanner sees the USV fall behind.
//! * **Position dropout**: the replanner dead-reckons the vehicle from its last fix with its
//!   commanded velocities ([`DeadReckoning`]; the controllers track ground-velocity set-points,
//!   so the current enters through them), and keeps the USV's set-points
//!   [`DEAD_RECKONING_SIGMAS`] dead-reckoning deviations further from the obstacles.
//! * **Link blockage**: the true coefficient loses the fault's dB; the replanner learns it
//!   through its channel estimate like a fade (`crate::link`).
//! * **A USV that cannot follow** ([`guarded_usv_velocity`]): once the USV ends a slot more
//!   than [`IMPAIRED_MISS`] from its set-point (a thrust loss, a strong current), the loop
//!   guards its velocity commands against the obstacles with the slot's prediction.
//! * **Battery** ([`BatteryMonitor`]): the loop counts the UAV's energy; when the rest of the
//!   plan would leave less than the reserve, it ends the hovers (the remaining hover slots are
//!   skipped, no more sensing) and flies the plan's legs to the end point; the run reports the
//!   slot, and the targets left short.

use crate::world::World;
use models::{CurrentField, Faults, Obstacle};
use nalgebra::Vector2;
use planner::plan::{Mode, Plan};
use serde::Serialize;

/// Standard deviations of the dead-reckoning error the replanner keeps the USV's set-points
/// beyond the obstacles' safety circles, on top of the measurement noise's margin.
pub const DEAD_RECKONING_SIGMAS: f64 = 3.0;

/// Share of the plan's UAV energy flown before the battery rule extrapolates the overrun so far.
pub const EXTRAPOLATE_AFTER: f64 = 0.25;

/// A vehicle's position as the replanner knows it: the last fix moved on by the commanded
/// velocities while there is no fix.
#[derive(Debug, Clone, Copy)]
pub struct DeadReckoning {
    estimate: Vector2<f64>,
    since_fix: usize,
}

impl DeadReckoning {
    /// Known to be at `start` (the mission's start point).
    pub fn starting_at(start: Vector2<f64>) -> DeadReckoning {
        DeadReckoning {
            estimate: start,
            since_fix: 0,
        }
    }

    /// The position for this slot: `fix` when there is one (the estimate restarts there),
    /// else the estimate.
    pub fn position(&mut self, fix: Option<Vector2<f64>>) -> Vector2<f64> {
        if let Some(f) = fix {
            self.estimate = f;
            self.since_fix = 0;
        }
        self.estimate
    }

    /// Moves the estimate on by the slot's commanded `velocity` over `slot` seconds.
    pub fn advance(&mut self, velocity: Vector2<f64>, slot: f64) {
        self.estimate += velocity * slot;
        self.since_fix += 1;
    }

    /// Slots since the last fix (0 with one).
    pub fn since_fix(&self) -> usize {
        self.since_fix
    }
}

/// Distance (m) between the USV's set-point and where it ended the slot above which the loop
/// counts the USV as unable to follow, and guards its commands ([`guarded_usv_velocity`]).
pub const IMPAIRED_MISS: f64 = 3.0;

/// Clearance (m) beyond an obstacle's safety circle that the guard keeps the USV's predicted
/// end-of-slot position.
pub const GUARD_CLEARANCE: f64 = 1.0;

/// The USV's commanded velocity `usv`, guarded against the obstacles: where the slot predicted
/// with the model current (the world's controllers and thrust limit) ends within
/// [`GUARD_CLEARANCE`] of an obstacle's safety circle, the velocity loses its component toward
/// the obstacle and gains one away from it that covers the shortfall, at most `v_max`; three
/// tries. Returns the velocity and whether it changed. Why: a USV that cannot follow its
/// set-points sails the straight line toward them through the current, and the replanner's
/// set-points keep clear of the circles only at their ends.
pub fn guarded_usv_velocity(
    world: &World,
    model: &dyn CurrentField,
    obstacles: &[Obstacle],
    uav: Vector2<f64>,
    usv: Vector2<f64>,
    slot: f64,
    v_max: f64,
) -> (Vector2<f64>, bool) {
    let at = world.state().usv;
    let mut v = usv;
    let mut changed = false;
    for _ in 0..3 {
        let end = world.predict(model, uav, v).usv;
        let Some((o, c)) = obstacles
            .iter()
            .map(|o| (o, o.clearance(&end)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            break;
        };
        if c >= GUARD_CLEARANCE {
            break;
        }
        let away = (at - o.center)
            .try_normalize(1e-9)
            .unwrap_or(Vector2::new(1.0, 0.0));
        let toward = v.dot(&away);
        if toward < 0.0 {
            v -= away * toward;
        }
        v += away * ((GUARD_CLEARANCE - c) / slot);
        if v.norm() > v_max {
            v *= v_max / v.norm();
        }
        changed = true;
    }
    (v, changed)
}

/// The loop's battery bookkeeping.
#[derive(Debug, Clone, Copy)]
pub struct BatteryMonitor {
    capacity_j: f64,
    reserve_j: f64,
    used_j: f64,
    planned_flown_j: f64,
    /// Slot from which the hovers were ended.
    pub hovers_ended_at: Option<usize>,
    /// First slot that ended below the reserve.
    pub reserve_broken_at: Option<usize>,
    /// Slot in which the battery ran flat.
    pub depleted_at: Option<usize>,
}

impl BatteryMonitor {
    /// The monitor of `faults`' battery, if any.
    pub fn of(faults: &Faults) -> Option<BatteryMonitor> {
        faults.battery.map(|b| BatteryMonitor {
            capacity_j: b.capacity_kj * 1e3,
            reserve_j: b.reserve_kj * 1e3,
            used_j: 0.0,
            planned_flown_j: 0.0,
            hovers_ended_at: None,
            reserve_broken_at: None,
            depleted_at: None,
        })
    }

    /// Before slot `t` flies the plan's slot of index `next` (0-based): whether the hovers are
    /// to be ended from now on. The rest of the plan is estimated as its planned UAV energy
    /// times the overrun so far (at least 1, and 1 until [`EXTRAPOLATE_AFTER`] of the plan's
    /// UAV energy is flown).
    pub fn ends_hovers(&mut self, plan: &Plan, next: usize, t: usize) -> bool {
        if self.hovers_ended_at.is_some() {
            return true;
        }
        let rest: f64 = plan.slots[next.min(plan.slots.len())..]
            .iter()
            .map(|s| s.energy_j.uav_propulsion + s.energy_j.uav_radio)
            .sum();
        // The overrun so far is extrapolated once a quarter of the plan is flown: over the
        // first slots it says more about the start (accelerating, a first fade) than about
        // the rest.
        let flown = self.planned_flown_j / (self.planned_flown_j + rest).max(1e-9);
        let overrun = if flown >= EXTRAPOLATE_AFTER {
            (self.used_j / self.planned_flown_j).max(1.0)
        } else {
            1.0
        };
        if self.capacity_j - self.used_j - rest * overrun < self.reserve_j {
            self.hovers_ended_at = Some(t);
            return true;
        }
        false
    }

    /// Slot `t` drew `used_j` from the battery for `planned_j` of the plan's UAV energy.
    /// Returns whether the battery is flat.
    pub fn draw(&mut self, t: usize, used_j: f64, planned_j: f64) -> bool {
        self.used_j += used_j;
        self.planned_flown_j += planned_j;
        let left = self.capacity_j - self.used_j;
        if left < self.reserve_j && self.reserve_broken_at.is_none() {
            self.reserve_broken_at = Some(t);
        }
        if left <= 0.0 && self.depleted_at.is_none() {
            self.depleted_at = Some(t);
        }
        self.depleted_at.is_some()
    }

    /// The report of the run.
    pub fn report(&self) -> BatteryReport {
        BatteryReport {
            capacity_kj: self.capacity_j / 1e3,
            reserve_kj: self.reserve_j / 1e3,
            used_kj: self.used_j / 1e3,
            left_kj: (self.capacity_j - self.used_j) / 1e3,
            hovers_ended_at_slot: self.hovers_ended_at,
            reserve_broken_at_slot: self.reserve_broken_at,
            depleted_at_slot: self.depleted_at,
        }
    }
}

/// The first plan slot at or after `i` (0-based index into `plan.slots`) that is not a hover
/// slot: where a loop that ended its hovers goes on.
pub fn skip_hovers(plan: &Plan, mut i: usize) -> usize {
    while plan.slots.get(i).is_some_and(|s| s.mode == Mode::Hovering) {
        i += 1;
    }
    i
}

/// The battery in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatteryReport {
    /// Capacity (kJ).
    pub capacity_kj: f64,
    /// Reserve (kJ).
    pub reserve_kj: f64,
    /// UAV energy drawn (kJ).
    pub used_kj: f64,
    /// Left at the end (kJ).
    pub left_kj: f64,
    /// Slot from which the loop ended the hovers to keep the reserve.
    pub hovers_ended_at_slot: Option<usize>,
    /// First slot that ended below the reserve.
    pub reserve_broken_at_slot: Option<usize>,
    /// Slot in which the battery ran flat (the run ends there).
    pub depleted_at_slot: Option<usize>,
}

/// A fault or a constraint at a slot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AtSlot {
    /// What (`thrust`, `dropout`, `blockage`, `battery`; or a constraint: `rate`, `power`,
    /// `speed`, `obstacle`, `collision`, `sensing`, `data`, `mission`).
    pub what: String,
    /// Slot (1-based).
    pub slot: usize,
}

/// The faults of a run in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultReport {
    /// The faults as configured (or drawn).
    pub configured: Faults,
    /// The first fault to act; the battery counts from the slot its rule first acted.
    pub first_fault: Option<AtSlot>,
    /// The first constraint broken from that slot on (the run's end for the sensing and the
    /// data); `None` when none was.
    pub first_broken: Option<AtSlot>,
    /// Largest distance (m) between a dead-reckoned position and the truth.
    pub dead_reckoning_error_m: f64,
    /// The battery, when there is one.
    pub battery: Option<BatteryReport>,
}

/// The loop's per-slot facts [`first_broken`] reads.
#[derive(Debug, Clone, Copy)]
pub struct SlotFlags {
    /// Slot (1-based).
    pub n: usize,
    /// Rate at least Γ_c.
    pub rate_ok: bool,
    /// Power within `p_max`.
    pub power_ok: bool,
    /// Speeds within their limits.
    pub speed_ok: bool,
    /// USV clearance (m).
    pub clearance: f64,
    /// Hull contact.
    pub contact: bool,
}

/// The first constraint broken at or after slot `from`: a slot's (collision first, then the
/// obstacle, power, speed and rate), or else the end's (`mission` when the battery ran flat,
/// `sensing` with a target short, `data` with data left).
pub fn first_broken(
    slots: &[SlotFlags],
    from: usize,
    end: usize,
    depleted: bool,
    targets_short: usize,
    data_left: bool,
) -> Option<AtSlot> {
    let at = |what: &str, slot: usize| {
        Some(AtSlot {
            what: what.to_string(),
            slot,
        })
    };
    for s in slots.iter().filter(|s| s.n >= from) {
        let broken = [
            (s.contact, "collision"),
            (s.clearance < -1e-6, "obstacle"),
            (!s.power_ok, "power"),
            (!s.speed_ok, "speed"),
            (!s.rate_ok, "rate"),
        ];
        if let Some((_, what)) = broken.iter().find(|b| b.0) {
            return at(what, s.n);
        }
    }
    if depleted {
        at("mission", end)
    } else if targets_short > 0 {
        at("sensing", end)
    } else if data_left {
        at("data", end)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_reckoning_follows_the_commands_from_the_last_fix() {
        let mut d = DeadReckoning::starting_at(Vector2::zeros());
        assert_eq!(d.position(None), Vector2::zeros());
        assert_eq!(
            d.position(Some(Vector2::new(1.0, 2.0))),
            Vector2::new(1.0, 2.0)
        );
        d.advance(Vector2::new(3.0, 0.0), 1.0);
        assert_eq!(d.position(None), Vector2::new(4.0, 2.0));
        d.advance(Vector2::new(0.0, -1.0), 2.0);
        assert_eq!(d.position(None), Vector2::new(4.0, 0.0));
        assert_eq!(d.since_fix(), 2);
        assert_eq!(
            d.position(Some(Vector2::new(5.0, 5.0))),
            Vector2::new(5.0, 5.0)
        );
        assert_eq!(d.since_fix(), 0);
    }

    #[test]
    fn a_constraint_before_the_fault_is_not_its_doing() {
        let ok = |n| SlotFlags {
            n,
            rate_ok: true,
            power_ok: true,
            speed_ok: true,
            clearance: 5.0,
            contact: false,
        };
        let mut slots: Vec<SlotFlags> = (1..=10).map(ok).collect();
        slots[1].rate_ok = false;
        slots[6].rate_ok = false;
        slots[6].contact = true;
        let b = first_broken(&slots, 4, 10, false, 0, false).unwrap();
        assert_eq!((b.what.as_str(), b.slot), ("collision", 7));
        assert_eq!(first_broken(&slots, 8, 10, false, 0, false), None);
        let b = first_broken(&slots, 8, 10, false, 2, true).unwrap();
        assert_eq!((b.what.as_str(), b.slot), ("sensing", 10));
    }
}
