//! `sim`: plan and co-simulate an ISAC UAV-USV inspection mission. See `sim --help`.
//!
//! A thin layer over the `sim` library: [`cli`] parses the arguments, each subcommand maps them
//! to the library's plain options, calls it, prints its tables and sets the exit status.

mod cli;

use clap::Parser;
use cli::{Cli, Command, PlanArgs, RunArgs, Stage};
use std::process::ExitCode;

/// mimalloc: a plan sets up and drops a conic solver's workspace thousands of times (planning
/// takes about a twentieth less CPU than with the system allocator, plans identical).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Exit status of bad input (unknown scenario, bad file, bad arguments).
const EXIT_BAD_INPUT: u8 = 2;
/// Exit status when the requested work is not possible (planning not built, failed plan).
const EXIT_FAILED: u8 = 1;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::List) => list(),
        Some(Command::Compare(args)) => compare(&args),
        Some(Command::MonteCarlo(args)) => monte_carlo(&args),
        Some(Command::Run(args)) => run(&args),
        Some(Command::Plan(args)) => plan(&args),
        Some(Command::Sweep(args)) => sweep(&args),
        Some(Command::Findings(args)) => findings(&args),
        None => run(&cli.run),
    }
}

fn list() -> ExitCode {
    match scenarios::all_builtin() {
        Ok(defs) => {
            let width = defs
                .iter()
                .map(|d| d.scenario.name.len())
                .max()
                .unwrap_or(0);
            for d in defs {
                println!("{:<width$}  {}", d.scenario.name, d.scenario.description);
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(EXIT_BAD_INPUT, &e.to_string()),
    }
}

fn run(args: &RunArgs) -> ExitCode {
    let def = match args.scenario.load() {
        Ok(d) => d,
        Err(e) => return fail(EXIT_BAD_INPUT, &e.to_string()),
    };
    let out = args.scenario.out_dir(&def);
    match sim::job::run_scenario(&def, &args.options(out)) {
        Ok(result) => {
            print!("{}", sim::job::run_table(&result));
            for note in &result.notes {
                eprintln!("note: {note}");
            }
            if result.verify.ok() {
                ExitCode::SUCCESS
            } else {
                fail(
                    EXIT_FAILED,
                    "the offline plan violates a constraint (see summary.json)",
                )
            }
        }
        Err(e) => fail(EXIT_FAILED, &e),
    }
}

fn monte_carlo(args: &cli::MonteCarloArgs) -> ExitCode {
    use sim::monte_carlo::{MergeError, StudyOptions, StudySummary, merge, study};
    let report = |s: &StudySummary, out: &std::path::Path| {
        println!(
            "monte carlo: {} runs ({} planned, {} failed); success rate {:.1}%",
            s.runs,
            s.planned_runs,
            s.failed_runs,
            100.0 * s.success_rate
        );
        let o = &s.energy_overrun_pct;
        println!(
            "energy overrun (%): mean {:+.2}, std {:.2}, p5 {:+.2}, p50 {:+.2}, p95 {:+.2}",
            o.mean, o.std, o.p5, o.p50, o.p95
        );
        println!(
            "rate-outage slots: mean {:.2}, p95 {:.0}; targets short: mean {:.2}; collisions: mean {:.2}",
            s.rate_outage_slots.mean,
            s.rate_outage_slots.p95,
            s.targets_short.mean,
            s.collisions.mean
        );
        println!(
            "runs with no target short {:.1}%, with all data delivered {:.1}%, missions completed {:.1}%, with a collision {}",
            100.0 * s.no_target_short_rate,
            100.0 * s.all_data_delivered_rate,
            100.0 * s.missions_completed_rate,
            s.collision_runs
        );
        if !s.first_broken.is_empty() {
            let list: Vec<String> = s
                .first_broken
                .iter()
                .map(|(k, n)| format!("{k} {n}"))
                .collect();
            println!(
                "first constraint broken after the fault (runs): {}",
                list.join(", ")
            );
        }
        let l = &s.link;
        println!(
            "link: channel state {}, eps {:.0e}: per-slot outage rate {:.4}%; fading margin mean {:.2} dB (p95 of runs {:.2}); p_max bound in {:.2} slots per run (outage relaxed in {:.2}); hovers lengthened by {:.2} slots per run; the UAV closed in on the USV in {:.2}",
            l.channel_state,
            l.outage_probability,
            100.0 * l.outage_rate,
            l.margin_db.mean,
            l.margin_db.p95,
            l.power_bound_slots.mean,
            l.outage_relaxed_slots.mean,
            l.inserted_slots.mean,
            l.closed_in_slots.mean
        );
        if let Some(ol) = &s.open_loop {
            println!(
                "open loop: success rate {:.1}%, overrun mean {:+.2}%, rate-outage slots mean {:.2}",
                100.0 * ol.success_rate,
                ol.energy_overrun_pct.mean,
                ol.rate_outage_slots.mean
            );
        }
        if let Some(t) = &s.timings {
            let sec = |t: &sim::monte_carlo::TimeStats| {
                format!(
                    "mean {:.2} s, p50 {:.2}, p95 {:.2}, max {:.2}",
                    t.mean / 1e3,
                    t.p50 / 1e3,
                    t.p95 / 1e3,
                    t.max / 1e3
                )
            };
            println!(
                "time per run ({} runs timed): planning {}; closed loop {}",
                t.runs,
                sec(&t.plan_ms),
                sec(&t.loop_ms)
            );
        }
        println!(
            "wrote {}/{{runs.csv, summary.json, overrun.svg, study.json, timings.csv, timings.json}}",
            out.display()
        );
        if s.planned_runs == 0 {
            fail(
                EXIT_FAILED,
                &format!("every run failed to plan (first: {:?})", s.failures.first()),
            )
        } else {
            ExitCode::SUCCESS
        }
    };
    if let Some(cli::MergeCommand::Merge { dirs, out }) = &args.merge {
        return match merge(dirs, out) {
            Ok(s) => report(&s, out),
            Err(e @ MergeError::Incomplete(_)) => fail(EXIT_FAILED, &e.to_string()),
            Err(e) => fail(EXIT_BAD_INPUT, &e.to_string()),
        };
    }
    let mut def = match args.scenario.load() {
        Ok(d) => d,
        Err(e) => return fail(EXIT_BAD_INPUT, &e.to_string()),
    };
    if let Some(kind) = args.fault {
        def.monte_carlo.faults = kind.at(args.severity);
        if let Err(e) = def.monte_carlo.validate() {
            return fail(
                EXIT_BAD_INPUT,
                &format!("--fault {} --severity {}: {e}", kind.name(), args.severity),
            );
        }
    }
    let out = args
        .scenario
        .out
        .clone()
        .unwrap_or_else(|| sim::default_out_dir(&def).join("monte-carlo"));
    let jobs = args.jobs.map_or_else(sim::default_jobs, |j| j as usize);
    let options = StudyOptions {
        runs: args.runs as usize,
        jobs,
        seed: args.seed,
        compare_open_loop: args.compare_open_loop,
        shard: args.shard,
        resume: args.resume,
        out: out.clone(),
        progress: true,
    };
    let t = std::time::Instant::now();
    match study(&def, &options) {
        Ok(s) => {
            let secs = t.elapsed().as_secs_f64();
            println!(
                "{} runs in {secs:.1} s ({:.2} runs/s, {jobs} jobs)",
                s.runs,
                s.runs as f64 / secs
            );
            if let Some(t) = &s.timing {
                println!(
                    "per run (mean of {}): plan {:.0} ms, closed loop {:.0} ms (replan {:.2} ms per slot)",
                    t.runs, t.plan_ms, t.loop_ms, t.replan_ms
                );
            }
            report(&s, &out)
        }
        Err(e) => fail(EXIT_FAILED, &e),
    }
}

fn sweep(args: &cli::SweepArgs) -> ExitCode {
    use sim::sweep::{Study, SweepError, SweepOptions};
    let scenario = cli::ScenarioArgs {
        scenario: match (&args.scenario, &args.scenario_file) {
            (None, None) => Some("paper-default".into()),
            (s, _) => s.clone(),
        },
        scenario_file: args.scenario_file.clone(),
        out: None,
        probed_hover_lengths: false,
    };
    let def = match scenario.load() {
        Ok(d) => d,
        Err(e) => return fail(EXIT_BAD_INPUT, &e.to_string()),
    };
    let studies: Vec<Study> = match args.study {
        Some(s) => vec![s],
        None => Study::ALL.to_vec(),
    };
    let options = SweepOptions {
        seeds: args.seeds.map(|n| n as usize),
        jobs: args.jobs.map_or_else(sim::default_jobs, |j| j as usize),
        out: args.out.clone(),
        progress: true,
        values: args.study.map(|study| {
            let d = sim::sweep::Values::default_for(study);
            sim::sweep::Values {
                x: args.values.clone().unwrap_or(d.x),
                lines: args.lines.clone().unwrap_or(d.lines),
            }
        }),
    };
    let t = std::time::Instant::now();
    let results = match sim::sweep::sweep(&studies, &def, &options) {
        Ok(r) => r,
        Err(e @ SweepError::BadInput { .. }) => return fail(EXIT_BAD_INPUT, &e.to_string()),
        Err(e) => return fail(EXIT_FAILED, &e.to_string()),
    };
    for r in &results {
        print!("{}", sim::sweep::table(r));
    }
    let names: Vec<&str> = studies.iter().map(|s| s.name()).collect();
    let names = match names.as_slice() {
        [one] => one.to_string(),
        many => format!("{{{}}}", many.join(", ")),
    };
    println!(
        "wrote {}/{names}.{{csv, svg}} in {:.1} s",
        args.out.display(),
        t.elapsed().as_secs_f64()
    );
    let empty: Vec<&str> = results
        .iter()
        .filter(|r| r.failed_points == r.points)
        .map(|r| r.study.name())
        .collect();
    if empty.is_empty() {
        ExitCode::SUCCESS
    } else {
        fail(
            EXIT_FAILED,
            &format!("every point failed in: {}", empty.join(", ")),
        )
    }
}

fn findings(args: &cli::FindingsArgs) -> ExitCode {
    use sim::findings::{ArrayCase, Config, measure, table, write, write_pictures};
    let mut config = if args.quick {
        Config::quick()
    } else {
        Config::full()
    };
    if let Some(names) = &args.arrays {
        let mut arrays = Vec::new();
        for n in names {
            match ArrayCase::by_name(n.trim()) {
                Some(a) => arrays.push(a),
                None => {
                    return fail(
                        EXIT_BAD_INPUT,
                        &format!(
                            "--arrays: unknown array `{n}`; allowed: vertical, horizontal, planar-2x2, planar-4x4"
                        ),
                    );
                }
            }
        }
        config.arrays = arrays;
    }
    let base = match scenarios::builtin("paper-default") {
        Ok(d) => d,
        Err(e) => return fail(EXIT_FAILED, &e.to_string()),
    };
    let jobs = args.jobs.map_or_else(sim::default_jobs, |j| j as usize);
    let t = std::time::Instant::now();
    let measured = match measure(&base, &config, jobs, true) {
        Ok(m) => m,
        Err(e) => return fail(EXIT_FAILED, &e),
    };
    let secs = t.elapsed().as_secs_f64();
    let table = table(&measured, &base.scenario.name);
    print!("{}{}", table.summary(), measured.timing());
    if let Err(e) = write(&table, &args.out) {
        return fail(EXIT_FAILED, &e);
    }
    let pictures = match write_pictures(&base, &measured, &table, &args.out) {
        Ok(p) => p,
        Err(e) => return fail(EXIT_FAILED, &e),
    };
    println!(
        "{} plans in {secs:.1} s ({jobs} jobs); the claims hold best under the {} array",
        measured.plans, table.best_array
    );
    let mut files = vec!["findings.md".to_string(), "findings.json".to_string()];
    files.extend(pictures);
    println!("wrote {}/{{{}}}", args.out.display(), files.join(", "));
    ExitCode::SUCCESS
}

fn compare(args: &cli::ScenarioArgs) -> ExitCode {
    let def = match args.load() {
        Ok(d) => d,
        Err(e) => return fail(EXIT_BAD_INPUT, &e.to_string()),
    };
    let out = args.out_dir(&def);
    let results = match sim::compare::compare(&def) {
        Ok(r) => r,
        Err(e) => return fail(EXIT_FAILED, &e),
    };
    print!(
        "{}",
        sim::compare::table(&results, def.scenario.params.slot)
    );
    if let Err(e) = sim::compare::write(&def, &results, &out) {
        return fail(EXIT_FAILED, &e);
    }
    println!("wrote {}/{{compare.json, compare.svg}}", out.display());
    if results.iter().all(|(_, _, r)| r.ok()) {
        ExitCode::SUCCESS
    } else {
        fail(
            EXIT_FAILED,
            "a method's plan violates a constraint (see compare.json)",
        )
    }
}

fn plan(args: &PlanArgs) -> ExitCode {
    let def = match args.scenario.load() {
        Ok(d) => d,
        Err(e) => return fail(EXIT_BAD_INPUT, &e.to_string()),
    };
    let s = &def.scenario;
    print!("{}", sim::summary::scenario_summary(s));
    let out = args.scenario.out_dir(&def).join("plan.json");
    match args.stage {
        Stage::Hover => {
            let hover = match planner::plan_hover(s, &planner::hover::plan::HoverOptions::default())
            {
                Ok(h) => h,
                Err(e) => return fail(EXIT_FAILED, &e.to_string()),
            };
            print!("{}", sim::report::hover_table(&hover, s.params.slot));
            let plan = planner::Plan::from_hover(s, args.method.into(), &hover);
            if let Err(e) = sim::output::write_json(&out, &plan) {
                return fail(EXIT_FAILED, &e.to_string());
            }
            println!("wrote {} (hover points only: no slots)", out.display());
            ExitCode::SUCCESS
        }
        Stage::Full => {
            let (mission, report) = match sim::job::plan_scenario(&def, args.method.into(), true) {
                Ok(m) => m,
                Err(e) => return fail(EXIT_FAILED, &e.to_string()),
            };
            print!(
                "{}",
                sim::report::hover_table(&mission.hover, s.params.slot)
            );
            print!("{}", sim::report::mission_table(&mission, &report));
            if let Err(e) = sim::output::write_json(&out, &mission.plan) {
                return fail(EXIT_FAILED, &e.to_string());
            }
            println!("wrote {}", out.display());
            if report.ok() {
                ExitCode::SUCCESS
            } else {
                let failing: Vec<&str> = report
                    .margins
                    .iter()
                    .filter(|m| !m.ok())
                    .map(|m| m.name)
                    .collect();
                fail(
                    EXIT_FAILED,
                    &format!("the plan violates: {}", failing.join(", ")),
                )
            }
        }
    }
}

fn fail(code: u8, message: &str) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(code)
}
