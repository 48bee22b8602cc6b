//! A study's definition: the paper's Section VI studies ([`Study`]), their swept values
//! ([`Values`]) and the points each makes of a base scenario ([`points`]), every point a
//! scenario changed in one or two things and checked against the model's bounds.

use super::error::SweepError;
use models::{Current, Scenario};
use scenarios::{Definition, TargetLayout};

/// One of the paper's Section VI studies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Study {
    /// Energy against the target spread σ (several layout seeds per value).
    Sigma,
    /// Energy against Z, the most targets sensed at once, for Γ_s ∈ {1, 3, 5} dB.
    ZGammaS,
    /// Energy against Γ_c for several Γ_s^total.
    GammaC,
    /// Radiated sensing and communication power over time for p_max = 20 W and 15 W.
    Power,
    /// Top views for v_max^w = +3 and −3 m/s.
    Wave,
    /// Top views for K = 32 and 56 targets.
    K,
}

impl std::str::FromStr for Study {
    type Err = String;

    /// The study of this [`Study::name`].
    fn from_str(name: &str) -> Result<Study, String> {
        Study::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = Study::ALL.iter().map(|s| s.name()).collect();
                format!("unknown study `{name}`; allowed: {}", names.join(", "))
            })
    }
}

impl Study {
    /// Every study, in the order `--all` runs them.
    pub const ALL: [Study; 6] = [
        Study::Sigma,
        Study::ZGammaS,
        Study::GammaC,
        Study::Power,
        Study::Wave,
        Study::K,
    ];

    /// The name on the command line and of the output files.
    pub fn name(self) -> &'static str {
        match self {
            Study::Sigma => "sigma",
            Study::ZGammaS => "z-gamma-s",
            Study::GammaC => "gamma-c",
            Study::Power => "power",
            Study::Wave => "wave",
            Study::K => "k",
        }
    }

    /// Whether the study draws lines of energy against a swept value (and averages over seeds).
    pub fn is_line(self) -> bool {
        matches!(self, Study::Sigma | Study::ZGammaS | Study::GammaC)
    }

    /// Layout seeds per point when `--seeds` is not given.
    pub fn default_seeds(self) -> usize {
        match self {
            Study::Sigma => 5,
            _ => 1,
        }
    }

    /// The x-axis label of the plot.
    pub(super) fn x_label(self) -> &'static str {
        match self {
            Study::Sigma => "target spread sigma (m)",
            Study::ZGammaS => "Z, most targets sensed at once",
            Study::GammaC => "Gamma_c (bit/s/Hz)",
            Study::Power => "time (s)",
            Study::Wave => "v_max^w (m/s)",
            Study::K => "K, number of targets",
        }
    }
}

/// The swept values of one study; which fields are used depends on the study.
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    /// The x values (σ in m, Z, Γ_c in bit/s/Hz, p_max in W, v_max^w in m/s, K).
    pub x: Vec<f64>,
    /// The line parameter (Γ_s in dB for `z-gamma-s`, Γ_s^total in dB for `gamma-c`).
    pub lines: Vec<f64>,
}

impl Values {
    /// The defaults of a study: the paper's values where it gives them, a modest grid otherwise.
    pub fn default_for(study: Study) -> Values {
        let v = |x: &[f64], lines: &[f64]| Values {
            x: x.to_vec(),
            lines: lines.to_vec(),
        };
        match study {
            Study::Sigma => v(&[30.0, 40.0, 50.0, 60.0, 70.0, 80.0], &[]),
            Study::ZGammaS => v(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0], &[1.0, 3.0, 5.0]),
            Study::GammaC => v(&[10.0, 11.0, 12.0, 13.0], &[10.0, 12.0, 14.0]),
            Study::Power => v(&[20.0, 15.0], &[]),
            Study::Wave => v(&[3.0, -3.0], &[]),
            Study::K => v(&[32.0, 56.0], &[]),
        }
    }
}

/// One point of a study: a scenario to plan.
#[derive(Debug, Clone)]
pub struct Point {
    /// Index of the point within its study (the CSV's sort key).
    pub index: usize,
    /// The figure line the point belongs to.
    pub series: String,
    /// The swept value.
    pub x: f64,
    /// Layout seed (0 when the layout is fixed).
    pub seed: u64,
    /// The scenario, changed for this point (not yet validated).
    pub scenario: Scenario,
}

/// The layout seeds of a point: `seeds` seeds from the layout's own, or 0 for a fixed layout.
fn layout_seeds(layout: &TargetLayout, seeds: usize) -> Vec<u64> {
    match layout {
        TargetLayout::Gaussian { seed, .. } | TargetLayout::Uniform { seed, .. } => {
            (0..seeds as u64).map(|i| seed.wrapping_add(i)).collect()
        }
        TargetLayout::Positions { .. } => vec![0],
    }
}

/// The scenario with the layout drawn with `seed` (unchanged for a fixed layout).
fn with_layout(base: &Scenario, layout: &TargetLayout, seed: u64) -> Scenario {
    let mut s = base.clone();
    if seed != 0 {
        s.targets = layout.with_seed(seed).generate();
    }
    s
}

/// A swept value as the tables and series labels write it.
pub(super) fn fmt_value(x: f64) -> String {
    format!("{x}")
}

/// The points of a study on the base scenario `def`.
pub fn points(
    study: Study,
    def: &Definition,
    seeds: usize,
    values: &Values,
) -> Result<Vec<Point>, SweepError> {
    let bad = |message: String| SweepError::BadInput {
        study: study.name(),
        message,
    };
    if values.x.is_empty() {
        return Err(bad("no values to sweep (--values)".into()));
    }
    if matches!(study, Study::ZGammaS | Study::GammaC) && values.lines.is_empty() {
        return Err(bad("no lines to draw (--lines)".into()));
    }
    if let Some(v) = values
        .x
        .iter()
        .chain(&values.lines)
        .find(|v| !v.is_finite())
    {
        return Err(bad(format!("{v}: every value must be a finite number")));
    }
    if study == Study::Sigma
        && let Some(v) = values.x.iter().find(|v| **v < 0.0)
    {
        return Err(bad(format!("sigma = {v} m: the spread must be >= 0")));
    }
    let base = &def.scenario;
    let mut out = Vec::new();
    let mut push = |series: String, x: f64, seed: u64, scenario: Scenario| {
        out.push(Point {
            index: out.len(),
            series,
            x,
            seed,
            scenario,
        })
    };
    let seed_list = layout_seeds(&def.layout, seeds);
    match study {
        Study::Sigma => {
            let TargetLayout::Gaussian {
                count,
                center,
                seed,
                ..
            } = def.layout
            else {
                return Err(bad(format!(
                    "scenario `{}` has no Gaussian target layout to spread (use one with [targets] kind = \"gaussian\")",
                    base.name
                )));
            };
            for &sigma in &values.x {
                let layout = TargetLayout::Gaussian {
                    count,
                    center,
                    sigma,
                    seed,
                };
                for &s in &seed_list {
                    let mut sc = base.clone();
                    sc.targets = layout.with_seed(s).generate();
                    push("proposed".into(), sigma, s, sc);
                }
            }
        }
        Study::ZGammaS | Study::GammaC => {
            for &line in &values.lines {
                for &x in &values.x {
                    for &s in &seed_list {
                        let mut sc = with_layout(base, &def.layout, s);
                        let series = if study == Study::ZGammaS {
                            sc.params.gamma_s_db = line;
                            sc.params.z_max = if x >= 0.0 && x.fract() == 0.0 {
                                x as usize
                            } else {
                                return Err(bad(format!("Z = {x}: need a whole number >= 1")));
                            };
                            format!("Gamma_s = {} dB", fmt_value(line))
                        } else {
                            sc.params.gamma_s_total_db = line;
                            sc.params.gamma_c = x;
                            format!("Gamma_s_total = {} dB", fmt_value(line))
                        };
                        push(series, x, s, sc);
                    }
                }
            }
        }
        Study::Power => {
            for &p in &values.x {
                let mut sc = base.clone();
                sc.params.p_max = p;
                push(format!("p_max = {} W", fmt_value(p)), p, 0, sc);
            }
        }
        Study::Wave => {
            for &v in &values.x {
                let mut sc = base.clone();
                sc.current = Current::Wave { vw_max: v };
                push(format!("v_max^w = {} m/s", fmt_value(v)), v, 0, sc);
            }
        }
        Study::K => {
            for &k in &values.x {
                if !((1.0..=1000.0).contains(&k) && k.fract() == 0.0) {
                    return Err(bad(format!("K = {k}: need a whole number in 1..=1000")));
                }
                let layout = match &def.layout {
                    TargetLayout::Gaussian { count, .. } | TargetLayout::Uniform { count, .. }
                        if *count > 0 =>
                    {
                        let mut l = def.layout.clone();
                        if let TargetLayout::Gaussian { count, .. }
                        | TargetLayout::Uniform { count, .. } = &mut l
                        {
                            *count = k as usize;
                        }
                        l
                    }
                    _ => {
                        return Err(bad(format!(
                            "scenario `{}` has explicit target positions; K needs a generated layout",
                            base.name
                        )));
                    }
                };
                let mut sc = base.clone();
                sc.targets = layout.generate();
                push(format!("K = {k}"), k, 0, sc);
            }
        }
    }
    // A value that takes a scenario out of the model's range refuses the sweep, as the same
    // value in a scenario file would be refused at load (issue 17).
    for p in &out {
        scenarios::bounds::check(&p.scenario)
            .map_err(|e| bad(format!("value {}: {e}", fmt_value(p.x))))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_points_match_the_builtin_variants() {
        let def = scenarios::builtin("paper-default").unwrap();
        let cases = [
            (Study::Wave, 0, "wave3"),
            (Study::Wave, 1, "wave-3"),
            (Study::K, 0, "k32"),
            (Study::K, 1, "k56"),
            (Study::Power, 1, "pmax15"),
        ];
        for (study, i, name) in cases {
            let p = &points(study, &def, 1, &Values::default_for(study)).unwrap()[i];
            let b = scenarios::builtin(name).unwrap().scenario;
            assert_eq!(p.scenario.params, b.params, "{name}");
            assert_eq!(p.scenario.targets, b.targets, "{name}");
            assert_eq!(p.scenario.current, b.current, "{name}");
            assert_eq!(p.scenario.obstacles, b.obstacles, "{name}");
        }
    }
}
