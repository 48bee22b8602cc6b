//! [`PlanError`]: why a plan, or one candidate of the paper's method, failed or was not
//! planned, naming the stage, the subproblem and the solver status; and [`SkipRule`], the rule
//! that skipped a candidate before any of its stages was planned.

use crate::conic::SolveError;
use crate::hover::probe::PROBE_MAX_EXTRA;
use crate::hover::refine::RefineError;
use crate::stage::hovering::HoverError;

/// A planning failure, naming the stage, the subproblem and the solver status.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// An option of [`models::PlannerOptions`] is out of its range.
    #[error(transparent)]
    Options(#[from] models::OptionsError),
    /// Hover-point selection failed.
    #[error(transparent)]
    Hover(#[from] RefineError),
    /// A flying stage failed.
    #[error("stage {stage} (flying), P4 SCA iteration {iteration}: {source}")]
    Flying {
        /// Stage index.
        stage: usize,
        /// SCA iteration.
        iteration: usize,
        /// Solver error with status.
        #[source]
        source: SolveError,
    },
    /// A hover failed.
    #[error("stage {stage} (hovering), {source}")]
    Hovering {
        /// Stage index.
        stage: usize,
        /// What failed.
        #[source]
        source: HoverError,
    },
    /// A hover stayed over budget after every recovery.
    #[error(
        "stage {stage} (hovering): P6 exceeds p_max by {excess:.3} W even after lengthening the \
         hover by {extra} slots"
    )]
    HoverInfeasible {
        /// Stage index.
        stage: usize,
        /// Remaining excess (W).
        excess: f64,
        /// Slots added.
        extra: usize,
    },
    /// A candidate's stages were stopped once its energy passed a cheaper complete plan's
    /// (see [`crate::mission::plan`]); never returned by [`crate::mission::plan_stages`]
    /// without a cap.
    #[error("stage {stage}: abandoned at {energy_kj:.2} kJ, above a cheaper plan's {cap_kj:.2} kJ")]
    Abandoned {
        /// Stage index.
        stage: usize,
        /// Energy spent by then, counting the hover being lengthened (kJ).
        energy_kj: f64,
        /// The cheaper plan's energy (kJ).
        cap_kj: f64,
    },
    /// A candidate with a hover that P6 alone meets at no length up to `PROBE_MAX_EXTRA`
    /// more slots, skipped because another plan is complete at no more than its figure, with a
    /// figure no more than it either.
    #[error(
        "stage {stage} (hovering): P6 alone meets p_max at no hover length up to \
         {PROBE_MAX_EXTRA} more slots; skipped, a complete plan and its estimate cost no more \
         than this one's estimate"
    )]
    Unpromising {
        /// Stage index.
        stage: usize,
    },
    /// A candidate with a hover that P6 alone meets at no probed length, skipped because P5
    /// meets `p_max` there at no length its figure affords under a complete plan (see
    /// [`crate::mission::plan`]).
    #[error(
        "stage {stage} (hovering): P5 meets p_max at no hover length up to {extra} more slots, \
         the most this candidate affords ({figure_kj:.2} kJ with them, against a complete \
         plan's {cap_kj:.2} kJ); skipped"
    )]
    Unaffordable {
        /// Stage index.
        stage: usize,
        /// The most slots tried (or needed, by all such hovers together).
        extra: usize,
        /// The candidate's figure with them (kJ).
        figure_kj: f64,
        /// The complete plan's energy (kJ).
        cap_kj: f64,
    },
    /// A candidate whose stages were not planned at all: its figure or a lower bound on its
    /// energy already exceeded a cheaper complete plan's (`why` names the rule).
    #[error("skipped: {why}")]
    Skipped {
        /// The rule that skipped it.
        why: SkipRule,
    },
}

/// Why a candidate was skipped before any of its stages was planned ([`PlanError::Skipped`]).
#[derive(Debug, Clone, PartialEq)]
pub enum SkipRule {
    /// The ranking's rule (`planner.mission.skip_above`): its figure (P3's estimate plus the
    /// hover slots the P6 probe adds, or P3's estimate alone before the probe) is at least
    /// `skip_above` above both a cheaper complete plan's energy and that plan's figure.
    FigureAbove {
        /// The candidate's figure (kJ).
        figure_kj: f64,
        /// The complete plan's energy (kJ).
        cap_kj: f64,
        /// The complete plan's figure (kJ).
        cap_figure_kj: f64,
        /// The fraction it may be above both (`planner.mission.skip_above`).
        skip_above: f64,
    },
    /// The stages' cap, checked before their first stage: a lower bound on the whole plan's
    /// energy (every stage at its least, [`crate::mission::plan_stages_capped`]) is above a
    /// cheaper complete plan's energy.
    BoundAbove {
        /// The lower bound (kJ).
        bound_kj: f64,
        /// The complete plan's energy (kJ).
        cap_kj: f64,
    },
}

impl std::fmt::Display for SkipRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::FigureAbove {
                figure_kj,
                cap_kj,
                cap_figure_kj,
                skip_above,
            } => write!(
                f,
                "figure {figure_kj:.2} kJ, {:.1}% or more above the larger of a complete \
                 plan's {cap_kj:.2} kJ and its figure {cap_figure_kj:.2} kJ",
                100.0 * skip_above
            ),
            Self::BoundAbove { bound_kj, cap_kj } => write!(
                f,
                "a lower bound on its energy, {bound_kj:.2} kJ, is above a complete plan's \
                 {cap_kj:.2} kJ"
            ),
        }
    }
}
