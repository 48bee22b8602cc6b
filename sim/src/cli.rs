//! The command line of `sim`: clap's arguments, and what each maps to in the library.

use clap::{Args, Parser, Subcommand};
use sim::job::JobOptions;
use sim::{Definition, LoadError, PlannerOverrides, ScenarioSource};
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
    /// Monte Carlo robustness study: plan and fly many perturbed runs (see the README).
    MonteCarlo(MonteCarloArgs),
    /// Parameter studies of the paper's Section VI: write `<study>.csv` and `<study>.svg`.
    Sweep(SweepArgs),
    /// The paper's Section VI findings under four arrays (vertical, horizontal, planar 2x2 and
    /// 4x4): plan and verify what each needs, write `findings.md` and `findings.json`.
    Findings(FindingsArgs),
    /// List the built-in scenarios.
    List,
}

/// Arguments of `findings`.
#[derive(Debug, Clone, Args)]
pub struct FindingsArgs {
    /// Output folder: `findings.md`, `findings.json` and the pictures of the best array.
    #[arg(long, value_name = "DIR", default_value = "out/findings")]
    pub out: PathBuf,
    /// Worker threads [default: the machine's cores].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// The tests' small configuration: the default layout only, each sweep at its ends.
    #[arg(long)]
    pub quick: bool,
    /// Only these arrays, comma-separated: vertical, horizontal, planar-2x2, planar-4x4.
    #[arg(long, value_name = "NAME,..", value_delimiter = ',')]
    pub arrays: Option<Vec<String>>,
}

/// Arguments of `monte-carlo`.
#[derive(Debug, Clone, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct MonteCarloArgs {
    /// `merge`: combine shard folders.
    #[command(subcommand)]
    pub merge: Option<MergeCommand>,
    /// Scenario, and the output folder (by default `out/<scenario>/monte-carlo`).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Runs in the whole study.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub runs: u32,
    /// Worker threads [default: the machine's cores].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// Study seed; run i draws from a seed derived from (seed, i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also fly every plan open loop and compare.
    #[arg(long)]
    pub compare_open_loop: bool,
    /// Keep the finished runs of an interrupted study in the output folder.
    #[arg(long)]
    pub resume: bool,
    /// Run only every N-th run starting at I (`I/N`, 0 <= I < N), for job arrays.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Draw this fault in every run, alone (replaces the scenario's `[monte_carlo.faults]`):
    /// `thrust` (to 0.5^S of nominal at a random slot), `dropout` (one vehicle's fix lost for
    /// 10 S slots), `blockage` (15 S dB for 5 S slots during a hover), `battery` (10/S % above
    /// the plan's UAV energy, 2% of it in reserve), S the `--severity`.
    #[arg(long, value_name = "KIND", value_parser = parse_fault)]
    pub fault: Option<scenarios::FaultKind>,
    /// Severity S of `--fault` (1: the README's moderate row, 2: twice as severe).
    #[arg(long, value_name = "S", default_value_t = 1.0, requires = "fault", value_parser = parse_severity)]
    pub severity: f64,
}

fn parse_fault(s: &str) -> Result<scenarios::FaultKind, String> {
    scenarios::FaultKind::parse(s)
}

fn parse_severity(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && (0.1..=10.0).contains(&v) => Ok(v),
        _ => Err(format!("`{s}`: must be a number in [0.1, 10]")),
    }
}

/// Arguments of `sweep`.
#[derive(Debug, Clone, Args)]
#[command(group(clap::ArgGroup::new("which").required(true).args(["study", "all"])))]
pub struct SweepArgs {
    /// The study: `sigma` (energy vs target spread), `z-gamma-s` (energy vs Z for three Γ_s),
    /// `gamma-c` (energy vs Γ_c for three Γ_s^total), `power` (S&C power over time for
    /// p_max 20 and 15 W), `wave` (top views, v_max^w = ±3 m/s), `k` (top views, K = 32, 56).
    #[arg(value_parser = parse_study)]
    pub study: Option<sim::sweep::Study>,
    /// Run every study.
    #[arg(long)]
    pub all: bool,
    /// Base scenario: a built-in by name [default: paper-default].
    #[arg(long, value_name = "NAME", conflicts_with = "scenario_file")]
    pub scenario: Option<String>,
    /// Base scenario from a file (TOML).
    #[arg(long, value_name = "PATH")]
    pub scenario_file: Option<PathBuf>,
    /// Target-layout seeds per point of `sigma`, `z-gamma-s` and `gamma-c`
    /// [default: 5 for sigma, 1 for the others].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub seeds: Option<u32>,
    /// The swept values instead of the study's defaults, comma-separated: σ (m), Z, Γ_c
    /// (bit/s/Hz), p_max (W), v_max^w (m/s) or K.
    #[arg(
        long,
        value_name = "X,..",
        value_delimiter = ',',
        conflicts_with = "all"
    )]
    pub values: Option<Vec<f64>>,
    /// The lines instead of the study's defaults, comma-separated: Γ_s (dB) for `z-gamma-s`,
    /// Γ_s^total (dB) for `gamma-c`.
    #[arg(
        long,
        value_name = "DB,..",
        value_delimiter = ',',
        conflicts_with = "all"
    )]
    pub lines: Option<Vec<f64>>,
    /// Worker threads [default: the machine's cores].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/sweep")]
    pub out: PathBuf,
}

/// `monte-carlo merge`.
#[derive(Debug, Clone, Subcommand)]
pub enum MergeCommand {
    /// Merge the `runs.csv` of shard folders into one study. Every shard must be given and
    /// finished: otherwise nothing is written, and the exit status is 1 with each missing or
    /// unfinished shard named.
    Merge {
        /// Shard output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder of the merged study.
        #[arg(long)]
        out: PathBuf,
    },
}

fn parse_study(s: &str) -> Result<sim::sweep::Study, String> {
    s.parse()
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s.split_once('/').ok_or("expected I/N, e.g. 0/4")?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| format!("shard index `{i}` is not a number"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("shard count `{n}` is not a number"))?;
    if n == 0 || i >= n {
        return Err(format!("shard {i}/{n}: need 0 <= I < N"));
    }
    Ok((i, n))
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
    /// Output folder (by default `out/<scenario>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Plan with the scenario choice `[planner] probed_hover_lengths = true`: P3 also plans the
    /// hover lengths P6 will need for clusters, and for the baselines (see the README).
    #[arg(long)]
    pub probed_hover_lengths: bool,
}

impl ScenarioArgs {
    /// Where the scenario comes from.
    pub fn source(&self) -> Result<ScenarioSource, LoadError> {
        match (&self.scenario, &self.scenario_file) {
            (Some(name), None) => Ok(ScenarioSource::Builtin(name.clone())),
            (None, Some(path)) => Ok(ScenarioSource::File(path.clone())),
            _ => Err(LoadError::Invalid {
                file: "command line".into(),
                message: "give --scenario NAME or --scenario-file PATH (see `sim list`)".into(),
            }),
        }
    }

    /// The `[planner]` values the flags set: `--probed-hover-lengths` sets
    /// `probed_hover_lengths`, its absence keeps the scenario's.
    pub fn overrides(&self) -> PlannerOverrides {
        PlannerOverrides {
            probed_hover_lengths: self.probed_hover_lengths.then_some(true),
            ..PlannerOverrides::default()
        }
    }

    /// Loads the scenario the arguments name.
    pub fn load(&self) -> Result<Definition, LoadError> {
        sim::load_scenario(&self.source()?, &self.overrides())
    }

    /// The output folder: `--out`, or `out/<scenario>`.
    pub fn out_dir(&self, def: &Definition) -> PathBuf {
        self.out
            .clone()
            .unwrap_or_else(|| sim::default_out_dir(def))
    }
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
    /// Do not write `recording.rrd` (a sim built without the `recording` feature never writes
    /// it, and says so unless given this flag).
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

impl RunArgs {
    /// What `sim run` asks of [`sim::job::run_scenario`], writing into `out`.
    pub fn options(&self, out: PathBuf) -> JobOptions {
        JobOptions {
            out: Some(out),
            replan: !self.no_replan,
            recording: !self.no_recording,
            substeps: self.substeps as usize,
            progress: true,
        }
    }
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
