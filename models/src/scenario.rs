//! The [`Scenario`]: everything the planner and the simulator need to know about one mission.

use crate::current::{Current, TrueCurrent, Truth};
use crate::faults::Faults;
use crate::obstacle::Obstacle;
use crate::params::{ParamError, Params};
use crate::planner_options::{MissionOptions, PlannerOptions, ReplannerOptions, SearchOptions};
use crate::thresholds::{comm_distance, sensing_distance_for};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// One inspection mission: parameters, start and end (shared by both vehicles,
/// `docs/model.md` §13), targets `t_k`, obstacles `t̃_k'` and the current model the planner sees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Scenario name (`wave3`, ...).
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Model parameters.
    pub params: Params,
    /// Start of both vehicles (m).
    pub start: Vector2<f64>,
    /// End of both vehicles (m); they arrive together.
    pub end: Vector2<f64>,
    /// Target positions on the water (m).
    pub targets: Vec<Vector2<f64>>,
    /// USV keep-out circles.
    pub obstacles: Vec<Obstacle>,
    /// Current model used for planning.
    pub current: Current,
    /// How the simulator's true current differs from the model (default: not at all).
    #[serde(default)]
    pub truth: Truth,
    /// Choices of the planner beyond the paper's method (the `[planner]` table).
    #[serde(default)]
    pub planner: PlannerChoices,
    /// Hard faults the simulator injects (the `[faults]` table; none by default). The planner
    /// ignores them.
    #[serde(default, skip_serializing_if = "Faults::is_none")]
    pub faults: Faults,
}

/// Choices of the planner beyond the paper's method (a scenario's `[planner]` table). The
/// defaults are the method the benchmarks and the figures of `docs/results.md` measure.
///
/// Its tuned numbers ([`PlannerChoices::options`]) are the sub-tables `[planner.search]`,
/// `[planner.mission]` and `[planner.replanner]` of a scenario file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "RawPlannerChoices", into = "RawPlannerChoices")]
pub struct PlannerChoices {
    /// Also refine clusterings of several targets per hover point with the hover lengths that
    /// P6 will need at P3's start (probed with the stages' P6), and plan the baselines so. P3's
    /// model (A.II) ignores the beams' interference, so P6 often lengthens its hovers
    /// afterwards; planned with the longer hovers, P3 times the legs and places the USV for
    /// them. The proposed method's search always does this for one hover point per target
    /// (where it won on every measured layout); the choice widens the search to the clusters,
    /// for more planning time, and never plans dearer.
    pub probed_hover_lengths: bool,
    /// Fraction of `p_max` the offline hovering beams leave unused (P6 plans with
    /// `(1 − headroom) p_max`; the plan is still verified against the whole `p_max`), so that
    /// the in-loop replanner has power for its link margin and tracking errors. In
    /// `[0, MAX_HOVER_POWER_HEADROOM]`. When not given, [`Scenario::hover_power_headroom`]
    /// resolves it: [`DEFAULT_HOVER_POWER_HEADROOM`] without a link reserve, 0 with one (the
    /// reserve covers the replanner's link margin). A larger one is a cruder fading reserve:
    /// the hovers grow longer and the closed loop meets the link in more slots (`docs/results.md`,
    /// "Monte Carlo by channel state", and `CHANGELOG.md` measure both).
    pub hover_power_headroom: Option<f64>,
    /// Fading reserve (dB) of the hovers' link: the offline hovers plan the UAV-USV link with
    /// its noise raised by this much, so that a hover slot still closes the link with all of
    /// its sensing while the link fades by up to this much; the stand-offs keep the USV
    /// within the link's reach at the raised noise. In `[0, MAX_HOVER_LINK_RESERVE_DB]`. When
    /// not given, [`Scenario::hover_link_reserve_db`] derives it from the `[truth]` table's
    /// fading: 0 without fading, else the fade depth of the link's Rician law exceeded with
    /// probability [`crate::fading::LINK_RESERVE_QUANTILE`] (2.6 dB at K = 15 dB).
    pub hover_link_reserve_db: Option<f64>,
    /// The tuned numbers of the search, the mission's ranking and the replanner (the
    /// `[planner.search]`, `[planner.mission]` and `[planner.replanner]` tables); `plan()` of
    /// the scenario plans with them, and the simulator's replanner runs with them.
    pub options: PlannerOptions,
}

/// [`PlannerChoices`] as the `[planner]` table writes it: the options' groups are its
/// sub-tables.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RawPlannerChoices {
    probed_hover_lengths: bool,
    hover_power_headroom: Option<f64>,
    hover_link_reserve_db: Option<f64>,
    search: SearchOptions,
    mission: MissionOptions,
    replanner: ReplannerOptions,
}

impl From<RawPlannerChoices> for PlannerChoices {
    fn from(r: RawPlannerChoices) -> Self {
        PlannerChoices {
            probed_hover_lengths: r.probed_hover_lengths,
            hover_power_headroom: r.hover_power_headroom,
            hover_link_reserve_db: r.hover_link_reserve_db,
            options: PlannerOptions {
                search: r.search,
                mission: r.mission,
                replanner: r.replanner,
            },
        }
    }
}

impl From<PlannerChoices> for RawPlannerChoices {
    fn from(c: PlannerChoices) -> Self {
        RawPlannerChoices {
            probed_hover_lengths: c.probed_hover_lengths,
            hover_power_headroom: c.hover_power_headroom,
            hover_link_reserve_db: c.hover_link_reserve_db,
            search: c.options.search,
            mission: c.options.mission,
            replanner: c.options.replanner,
        }
    }
}

/// Default of [`PlannerChoices::hover_power_headroom`] without a link reserve: room for the
/// replanner's 0.5 dB link margin and the USV's tracking error, not for fading.
pub const DEFAULT_HOVER_POWER_HEADROOM: f64 = 0.1;

/// Largest [`PlannerChoices::hover_power_headroom`]: beyond it the sensing beams have too
/// little of `p_max` to plan hovers of any useful length.
pub const MAX_HOVER_POWER_HEADROOM: f64 = 0.6;

/// Largest [`PlannerChoices::hover_link_reserve_db`]: 6 dB quarters the link's reach in power
/// (the hovers of `paper-default` already cost 40% more at 3 dB).
pub const MAX_HOVER_LINK_RESERVE_DB: f64 = 6.0;

impl PlannerChoices {
    /// Checks the ranges of the `[planner]` table.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if let Some(h) = self.hover_power_headroom
            && !(h.is_finite() && (0.0..=MAX_HOVER_POWER_HEADROOM).contains(&h))
        {
            return Err(ScenarioError::Planner(format!(
                "planner.hover_power_headroom = {h}: must be a fraction of p_max in \
                 [0, {MAX_HOVER_POWER_HEADROOM}]"
            )));
        }
        if let Some(r) = self.hover_link_reserve_db
            && !(r.is_finite() && (0.0..=MAX_HOVER_LINK_RESERVE_DB).contains(&r))
        {
            return Err(ScenarioError::Planner(format!(
                "planner.hover_link_reserve_db = {r}: must be a level in dB in \
                 [0, {MAX_HOVER_LINK_RESERVE_DB}]"
            )));
        }
        self.options
            .validate()
            .map_err(|e| ScenarioError::Planner(e.to_string()))
    }
}

/// A scenario that is well-formed but cannot describe a mission.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// A fault of the `[faults]` table is out of range (the message names the key).
    #[error("{0}")]
    Faults(String),
    /// A parameter is out of range.
    #[error("params.{0}")]
    Param(#[from] ParamError),
    /// A position is NaN or infinite.
    #[error("{field} = [{x}, {y}]: coordinates must be finite numbers")]
    NonFinite {
        /// Which position (`start`, `targets[3]`, ...).
        field: String,
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
    },
    /// An obstacle radius is negative or not finite.
    #[error("obstacles[{index}].radius = {radius}: must be a finite number >= 0 m")]
    BadRadius {
        /// Obstacle index.
        index: usize,
        /// The radius given.
        radius: f64,
    },
    /// Start or end lies inside an obstacle's safety circle.
    #[error(
        "{field} = [{x}, {y}] lies inside obstacles[{index}] (centre [{cx}, {cy}], radius {r} m): \
         (p0-3) forbids the USV there"
    )]
    InsideObstacle {
        /// `start` or `end`.
        field: &'static str,
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
        /// Obstacle index.
        index: usize,
        /// Obstacle centre x.
        cx: f64,
        /// Obstacle centre y.
        cy: f64,
        /// Obstacle radius.
        r: f64,
    },
    /// The `[truth]` table is out of range.
    #[error("{0}")]
    Truth(String),
    /// The `[planner]` table is out of range.
    #[error("{0}")]
    Planner(String),
    /// No targets.
    #[error("targets: at least one target is needed")]
    NoTargets,
    /// Even one target alone cannot be sensed from any hover point.
    #[error(
        "targets cannot be sensed at all: D_s for a single target is {ds:.1} m, below the altitude \
         H = {h} m (raise p_sense or beta_dbm, or lower gamma_s_db or altitude)"
    )]
    Unsensable {
        /// D_s(Γ_s, p_s) for one target.
        ds: f64,
        /// Altitude.
        h: f64,
    },
    /// The UAV cannot reach the USV from its altitude even at full power.
    #[error(
        "no communication is possible: D_c(gamma_c, p_max) = {dc:.1} m is below the altitude \
         H = {h} m (lower gamma_c, or raise p_max or rho0_dbm)"
    )]
    NoLink {
        /// D_c(Γ_c, p_max).
        dc: f64,
        /// Altitude.
        h: f64,
    },
}

impl Scenario {
    /// The fading reserve (dB) the offline hovers plan their link with: the `[planner]`
    /// table's [`PlannerChoices::hover_link_reserve_db`], or when not given, 0 without fading
    /// in `[truth]` and the fade depth [`crate::fading::RicianFading::fade_depth_db`] of its
    /// Rician law at [`crate::fading::LINK_RESERVE_QUANTILE`] with it.
    pub fn hover_link_reserve_db(&self) -> f64 {
        match (
            self.planner.hover_link_reserve_db,
            self.truth.link(self.params.slot),
        ) {
            (Some(r), _) => r,
            (None, Some(link)) => link
                .fading
                .fade_depth_db(crate::fading::LINK_RESERVE_QUANTILE),
            (None, None) => 0.0,
        }
    }

    /// The scenario with its fading reserve resolved: `[planner] hover_link_reserve_db` set
    /// to [`Scenario::hover_link_reserve_db`] where it was derived from the fading. The same
    /// plans, without finding the fade depth's quantile (a root of the Marcum Q function)
    /// again at each of the hundreds of uses in one plan.
    ///
    /// ```
    /// use models::{Current, Params, Scenario};
    /// use nalgebra::Vector2;
    ///
    /// let mut s = Scenario {
    ///     name: "one target".into(),
    ///     description: String::new(),
    ///     params: Params::default(),
    ///     start: Vector2::zeros(),
    ///     end: Vector2::new(100.0, 0.0),
    ///     targets: vec![Vector2::new(50.0, 20.0)],
    ///     obstacles: Vec::new(),
    ///     current: Current::None,
    ///     truth: Default::default(),
    ///     planner: Default::default(),
    ///     faults: Default::default(),
    /// };
    /// s.truth.fading = true;
    /// let resolved = s.with_resolved_reserve();
    /// assert_eq!(resolved.planner.hover_link_reserve_db, Some(s.hover_link_reserve_db()));
    /// assert!(s.hover_link_reserve_db() > 0.0);
    /// s.truth.fading = false;
    /// assert!(matches!(s.with_resolved_reserve(), std::borrow::Cow::Borrowed(_)));
    /// ```
    pub fn with_resolved_reserve(&self) -> std::borrow::Cow<'_, Scenario> {
        if self.planner.hover_link_reserve_db.is_some()
            || self.truth.link(self.params.slot).is_none()
        {
            return std::borrow::Cow::Borrowed(self);
        }
        let mut s = self.clone();
        s.planner.hover_link_reserve_db = Some(self.hover_link_reserve_db());
        std::borrow::Cow::Owned(s)
    }

    /// The fraction of `p_max` the offline hovers leave unused: the `[planner]` table's
    /// [`PlannerChoices::hover_power_headroom`], or when not given,
    /// [`DEFAULT_HOVER_POWER_HEADROOM`] without a link reserve
    /// ([`Scenario::hover_link_reserve_db`]) and 0 with one.
    pub fn hover_power_headroom(&self) -> f64 {
        match self.planner.hover_power_headroom {
            Some(h) => h,
            None if self.hover_link_reserve_db() > 0.0 => 0.0,
            None => DEFAULT_HOVER_POWER_HEADROOM,
        }
    }

    /// The simulator's true current: the model transformed by [`Scenario::truth`].
    pub fn true_current(&self) -> TrueCurrent {
        TrueCurrent {
            model: self.current.clone(),
            truth: self.truth.clone(),
        }
    }

    /// Checks that the scenario describes a mission the model can plan (not that a plan exists).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.params.validate()?;
        let finite = |field: String, p: &Vector2<f64>| {
            if p.x.is_finite() && p.y.is_finite() {
                Ok(())
            } else {
                Err(ScenarioError::NonFinite {
                    field,
                    x: p.x,
                    y: p.y,
                })
            }
        };
        finite("start".into(), &self.start)?;
        finite("end".into(), &self.end)?;
        for (k, t) in self.targets.iter().enumerate() {
            finite(format!("targets[{k}]"), t)?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            finite(format!("obstacles[{i}].center"), &o.center)?;
            if !(o.radius.is_finite() && o.radius >= 0.0) {
                return Err(ScenarioError::BadRadius {
                    index: i,
                    radius: o.radius,
                });
            }
            for (field, p) in [("start", &self.start), ("end", &self.end)] {
                if o.clearance(p) < 0.0 {
                    return Err(ScenarioError::InsideObstacle {
                        field,
                        x: p.x,
                        y: p.y,
                        index: i,
                        cx: o.center.x,
                        cy: o.center.y,
                        r: o.radius,
                    });
                }
            }
        }
        if self.targets.is_empty() {
            return Err(ScenarioError::NoTargets);
        }
        self.truth.validate().map_err(ScenarioError::Truth)?;
        self.faults.validate().map_err(ScenarioError::Faults)?;
        self.planner.validate()?;
        let h = self.params.altitude;
        let ds = sensing_distance_for(&self.params, 1);
        if ds < h {
            return Err(ScenarioError::Unsensable { ds, h });
        }
        let dc = comm_distance(&self.params, self.params.gamma_c, self.params.p_max);
        if dc < h {
            return Err(ScenarioError::NoLink { dc, h });
        }
        Ok(())
    }
}
