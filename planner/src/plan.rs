//! The [`Plan`]: the public result of planning, serialized as `plan.json` (DESIGN.md "Plan and
//! verification"). SI units; complex numbers as `[re, im]`.

use crate::hover::HoverPlan;
use crate::hover::order::OrderMethod;
use models::{CVector, Current, Obstacle, Params, Scenario};
use nalgebra::{Vector2, Vector3};
use num_complex::Complex64;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;

/// Planning method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The paper's method.
    #[default]
    Proposed,
    /// Hover directly above every target (Khalili et al. 2024, as the paper sets it up).
    SequentialAccess,
    /// UAV path first (TSPN), then the USV follows it.
    LeaderFollower,
}

/// A complex beam vector, serialized as `[[re, im], ...]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Beam(pub CVector);

impl Serialize for Beam {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let pairs: Vec<[f64; 2]> = self.0.iter().map(|c| [c.re, c.im]).collect();
        pairs.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Beam {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let pairs: Vec<[f64; 2]> = Vec::deserialize(d)?;
        Ok(Beam(CVector::from_iterator(
            pairs.len(),
            pairs.into_iter().map(|[re, im]| Complex64::new(re, im)),
        )))
    }
}

/// Flying or hovering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Flying mode, `n ∈ F`.
    Flying,
    /// Hovering mode, `n ∈ H`.
    Hovering,
}

/// Energy split (J per slot in [`Slot`], kJ in [`Plan::energy_kj`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergySplit {
    /// UAV propulsion, eq. (fly11) or hover power.
    pub uav_propulsion: f64,
    /// UAV radiated power of all beams.
    pub uav_radio: f64,
    /// USV, eq. (h111).
    pub usv: f64,
}

impl EnergySplit {
    /// Sum of the three terms.
    pub fn total(&self) -> f64 {
        self.uav_propulsion + self.uav_radio + self.usv
    }
}

/// Totals in kJ, with the sum.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyKj {
    /// UAV propulsion (kJ).
    pub uav_propulsion: f64,
    /// UAV radiated (kJ).
    pub uav_radio: f64,
    /// USV (kJ).
    pub usv: f64,
    /// Sum (kJ).
    pub total: f64,
}

impl From<EnergySplit> for EnergyKj {
    fn from(e: EnergySplit) -> Self {
        EnergyKj {
            uav_propulsion: e.uav_propulsion / 1e3,
            uav_radio: e.uav_radio / 1e3,
            usv: e.usv / 1e3,
            total: e.total() / 1e3,
        }
    }
}

/// One time slot of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Slot {
    /// Slot index `n` (1-based).
    pub n: usize,
    /// Flying or hovering.
    pub mode: Mode,
    /// Stage index `e` (0-based): flying slots of stage e lead to hover point e; the last stage
    /// leads to the end point.
    pub stage: usize,
    /// UAV position `q[n]` (m).
    pub uav: Vector3<f64>,
    /// USV position `b[n]` (m).
    pub usv: Vector2<f64>,
    /// Communication beam `w_f[n]` or `w_h[n]`.
    pub w: Beam,
    /// Sensing beams `v_k[n]` of the targets sensed in this slot (`r_k[n] = 1`), by target index.
    pub v: BTreeMap<usize, Beam>,
    /// Predicted energy of the slot (J).
    pub energy_j: EnergySplit,
}

impl Slot {
    /// Radiated power of the slot's beams, `‖w‖² + Σ_k ‖v_k‖²` (W): what (p0-8) and (p0-10)
    /// bound by `p_max`.
    pub fn radio_power(&self) -> f64 {
        models::array::power(&self.w.0)
            + self
                .v
                .values()
                .map(|b| models::array::power(&b.0))
                .sum::<f64>()
    }
}

/// The Bi-TSPN order as written to `plan.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrderRecord {
    /// Node 0 = start, last = end, the others are cluster centroids (m).
    pub nodes: Vec<Vector2<f64>>,
    /// Cost matrix (J), eq. (cost).
    pub cost: Vec<Vec<f64>>,
    /// Visiting sequence of node indices.
    pub sequence: Vec<usize>,
    /// Cost of the sequence (J).
    pub cost_total: f64,
    /// `held-karp` (exact) or `heuristic`.
    pub solver: String,
    /// Lower bound and gap, for the heuristic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gap: Option<f64>,
}

/// A hover point as written to `plan.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HoverRecord {
    /// UAV hover position (m).
    pub position: Vector2<f64>,
    /// Targets sensed from it.
    pub targets: Vec<usize>,
    /// First hover slot (1-based).
    pub first_slot: usize,
    /// Last hover slot (inclusive).
    pub last_slot: usize,
    /// USV when the hover starts (m).
    pub usv_arrive: Vector2<f64>,
    /// USV when the hover ends (m).
    pub usv_leave: Vector2<f64>,
}

/// Solve times (ms).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SolveMs {
    /// Algorithm 1.
    pub cluster: f64,
    /// Bi-TSPN.
    pub order: f64,
    /// P3.
    pub refine: f64,
    /// P4 and P5.
    pub stages: f64,
    /// Everything.
    pub total: f64,
}

/// A complete (or, before stage optimization, hover-only) plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Scenario name.
    pub scenario: String,
    /// Planning method.
    pub method: Method,
    /// Every parameter used.
    pub params: Params,
    /// Start of both vehicles.
    pub start: Vector2<f64>,
    /// End of both vehicles.
    pub end: Vector2<f64>,
    /// Targets.
    pub targets: Vec<Vector2<f64>>,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Current model used for planning.
    pub current: Current,
    /// Bi-TSPN order.
    pub order: OrderRecord,
    /// Hover points in visiting order.
    pub hover_points: Vec<HoverRecord>,
    /// Every slot; empty in a hover-only plan.
    pub slots: Vec<Slot>,
    /// Energy totals (kJ): of the slots, or P3's estimate in a hover-only plan.
    pub energy_kj: EnergyKj,
    /// P3's estimate χ_Δ (kJ).
    pub hover_estimate_kj: f64,
    /// Solve times.
    pub solve_ms: SolveMs,
}

impl Method {
    /// Every method, in the order of the paper's comparison.
    pub const ALL: [Method; 3] = [
        Method::Proposed,
        Method::SequentialAccess,
        Method::LeaderFollower,
    ];

    /// The name used on the command line and in `plan.json`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Proposed => "proposed",
            Method::SequentialAccess => "sequential-access",
            Method::LeaderFollower => "leader-follower",
        }
    }
}

impl OrderRecord {
    /// The record of an order.
    pub fn of(o: &crate::hover::order::Order) -> OrderRecord {
        let (solver, gap) = match &o.method {
            OrderMethod::HeldKarp => ("held-karp".to_string(), None),
            OrderMethod::Heuristic { gap, .. } => ("heuristic".to_string(), Some(*gap)),
            OrderMethod::LocalSearch => ("heuristic".to_string(), None),
        };
        OrderRecord {
            nodes: o.nodes.clone(),
            cost: o.cost.clone(),
            sequence: o.sequence.clone(),
            cost_total: o.cost_total,
            solver,
            gap,
        }
    }
}

impl Plan {
    /// A hover-only plan (no slots yet) from the result of Section III.
    pub fn from_hover(scenario: &Scenario, method: Method, hover: &HoverPlan) -> Plan {
        let ranges = hover.hover_slot_ranges();
        let t = hover.timing_ms;
        let estimate = hover.estimated_energy_j / 1e3;
        Plan {
            scenario: scenario.name.clone(),
            method,
            params: scenario.params.clone(),
            start: scenario.start,
            end: scenario.end,
            targets: scenario.targets.clone(),
            obstacles: scenario.obstacles.clone(),
            current: scenario.current.clone(),
            order: OrderRecord::of(&hover.order),
            hover_points: hover
                .points
                .iter()
                .zip(&ranges)
                .map(|(p, &(first, last))| HoverRecord {
                    position: p.position,
                    targets: p.targets.clone(),
                    first_slot: first,
                    last_slot: last,
                    usv_arrive: p.usv_arrive,
                    usv_leave: p.usv_leave,
                })
                .collect(),
            slots: Vec::new(),
            energy_kj: EnergyKj {
                total: estimate,
                ..EnergyKj::default()
            },
            hover_estimate_kj: estimate,
            solve_ms: SolveMs {
                cluster: t.cluster,
                order: t.order,
                refine: t.refine,
                stages: 0.0,
                total: t.cluster + t.order + t.refine,
            },
        }
    }
}
