//! The system model of the ISAC UAV-USV joint inspection paper (Section II), with the decisions
//! of `docs/model.md`: parameters, the array response, communication and sensing channels, SNR
//! and rate in flying and hovering mode, the distance thresholds `D_c` and `D_s`, UAV and USV
//! power and energy, the water current, obstacles, the link's small-scale fading and what the
//! replanner knows of it, the faults a simulation may inject, and the [`Scenario`] type.
//!
//! Nothing here calls a solver. The planner, the verifier and the simulator all evaluate the
//! model through these functions, so that they agree by construction.
//!
//! # Example
//!
//! The link's reach under the paper's Table I: the 3-D distance at which an MRT beam of half
//! of `p_max` meets Γ_c, what it leaves horizontally at the UAV's altitude, and the power that
//! distance needs (the inverse):
//!
//! ```
//! use models::{Params, thresholds};
//!
//! let p = Params::default();
//! let d_c = thresholds::comm_distance(&p, p.gamma_c, 0.5 * p.p_max);
//! let reach = thresholds::horizontal_reach(&p, d_c).expect("D_c exceeds the altitude");
//! assert!(reach > 0.0 && reach < d_c);
//! let power = thresholds::comm_power_for_distance(&p, d_c);
//! assert!((power / (0.5 * p.p_max) - 1.0).abs() < 1e-9);
//! println!("D_c = {d_c:.1} m, {reach:.1} m across the water");
//! ```

pub mod array;
pub mod channel;
pub mod current;
pub mod fading;
pub mod faults;
pub mod marcum;
pub mod obstacle;
pub mod params;
pub mod planner_options;
pub mod rng;
pub mod scenario;
pub mod signal;
pub mod thresholds;
pub mod uav_power;
pub mod usv_energy;

pub use array::CVector;
pub use current::{Current, CurrentField, TrueCurrent, Truth};
pub use fading::{ChannelState, LinkBelief, LinkModel, RicianFading};
pub use faults::{Faults, Vehicle};
pub use obstacle::Obstacle;
pub use params::{ArrayGeometry, ParamError, Params};
pub use planner_options::{
    MissionOptions, OptionsError, PlannerOptions, ReplannerOptions, SearchOptions,
};
pub use scenario::{
    DEFAULT_HOVER_POWER_HEADROOM, MAX_HOVER_LINK_RESERVE_DB, MAX_HOVER_POWER_HEADROOM,
    PlannerChoices, Scenario, ScenarioError,
};
