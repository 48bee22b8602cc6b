//! The command line of `sim`.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Plan and co-simulate an ISAC UAV-USV inspection mission.
///
/// Without a subcommand, `sim` runs the main job (`run`): plan the scenario with the paper's
/// method, fly it in the physics world with in-loop replanning, and write `out/<scenario>/`.
#[derive(Debug, Parser)]
#[command(name = "sim", version, args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// What to do; `run` when omitted.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Arguments of `run` when no subcommand is given.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Plan a scenario and fly the plan in the physics world (the default).
    Run(RunArgs),
    /// Plan a scenario, verify the plan and write `plan.json`.
    Plan(PlanArgs),
    /// Plan with all three methods (proposed, sequential access, leader-follower), verify each,
    /// and write `compare.json` and `compare.svg`.
    Compare(ScenarioArgs),
    /// List the built-in scenarios.
    List,
}

/// Which scenario, and where to write.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// A built-in scenario by name (see `sim list`).
    #[arg(long, value_name = "NAME", conflicts_with = "scenario_file")]
    pub scenario: Option<String>,
    /// A scenario file (TOML; see the README for the format).
    #[arg(long, value_name = "PATH")]
    pub scenario_file: Option<PathBuf>,
    /// Output folder [default: out/<scenario>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Arguments of `run`.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Scenario and output folder.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Fly the offline plan open loop (no in-loop replanning), for comparison.
    #[arg(long)]
    pub no_replan: bool,
    /// Do not write `recording.rrd`.
    #[arg(long)]
    pub no_recording: bool,
    /// Physics substeps per slot.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub substeps: u32,
}

/// Arguments of `plan`.
#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// Scenario and output folder.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// How far to plan: `hover` stops after hover-point selection (Section III).
    #[arg(long, value_enum, default_value_t = Stage::Full)]
    pub stage: Stage,
    /// Planning method.
    #[arg(long, value_enum, default_value_t = MethodArg::Proposed)]
    pub method: MethodArg,
}

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The paper's method.
    Proposed,
    /// Hover directly above every target.
    SequentialAccess,
    /// UAV path first (TSPN), then the USV follows.
    LeaderFollower,
}

impl From<MethodArg> for planner::Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Proposed => planner::Method::Proposed,
            MethodArg::SequentialAccess => planner::Method::SequentialAccess,
            MethodArg::LeaderFollower => planner::Method::LeaderFollower,
        }
    }
}

/// How far `plan` goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Stage {
    /// Hover-point selection only: clustering, order, refinement (P3).
    Hover,
    /// The complete plan: every slot's positions, beams and energy.
    Full,
}
