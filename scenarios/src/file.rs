//! The scenario file format (TOML) and its loader.
//!
//! ```toml
//! name = "wave3"
//! description = "Paper Fig. (w3): wave-like current, vw_max = 3 m/s"
//! extends = "paper-default"     # optional: start from another scenario, override what follows
//! start = [0.0, 0.0]
//! end = [300.0, 300.0]
//! [params]                      # optional overrides of the paper defaults (models::Params)
//! gamma_c = 13.0
//! [current]                     # optional; still water when absent
//! kind = "wave"                 # "wave" | "none"
//! vw_max = 3.0
//! [targets]                     # explicit positions ...
//! positions = [[50.0, 60.0], [120.0, 140.0]]
//! # ... or kind = "gaussian", count, center, sigma, seed
//! #     or kind = "uniform", count, min, max, seed
//! [[obstacles]]
//! center = [150.0, 100.0]
//! radius = 10.0                 # optional; params.obstacle_radius when absent
//! [truth]                       # optional: how the simulator's current differs from the model
//! scale = 1.2                   # amplitude factor; also shift = [dx, dy], gust_amplitude,
//!                               # gust_period, gust_direction_deg, noise, seed
//! fading = true                 # Rician fading on the link (models::fading); then rician_k_db,
//!                               # fading_correlation or coherence_time, channel_state
//!                               # ("none" | "delayed" | "estimated"), csi_nmse_db,
//!                               # outage_probability (the same keys in [monte_carlo])
//! [faults.blockage]             # optional: hard faults the simulator injects (models::Faults):
//! from_slot = 40                # also [faults.thrust] (from_slot, fraction), [faults.dropout]
//! slots = 5                     # (vehicle = "uav" | "usv", from_slot, slots) and
//! loss_db = 15.0                # [faults.battery] (capacity_kj, reserve_kj)
//! [planner]                     # optional: choices beyond the paper's method
//! probed_hover_lengths = true   # P3 plans the hover lengths P6 needs for clusters too (models::PlannerChoices)
//! hover_power_headroom = 0.3    # fraction of p_max the offline hovers leave to the loop
//!                               # (0 to 0.6; 0.1, or 0 with a link reserve, when absent)
//! hover_link_reserve_db = 2.0   # fade (dB) the hovers' link is planned to survive with all its
//!                               # sensing (0 to 6; the Rician 2% fade with fading, else 0)
//! [planner.search]              # optional: the planner's tuned numbers (models::PlannerOptions),
//! screen_margin = 0.05          # also [planner.mission] and [planner.replanner]; README's table
//! ```
//!
//! `extends` names a built-in scenario or a file path relative to the extending file. Tables
//! merge key by key (the extending file wins); arrays such as `obstacles` are replaced whole.
//!
//! The UAV's array is `[params] array = "vertical"` (the paper's, the default), `"horizontal"`,
//! or `"planar"` with `antennas_x` and `antennas_y` (each 1..=64, both required): a planar array
//! of `antennas_x * antennas_y` elements, which is then the antenna count `M`. `antennas` may be
//! left out (it becomes the product) or given, and then must equal the product; `antennas_x` and
//! `antennas_y` with another array are an error (`planar_array`).

use crate::error::LoadError;
use crate::layout::TargetLayout;
use models::{Current, Obstacle, Params, Scenario};
use nalgebra::Vector2;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A loaded scenario: the model's [`Scenario`] plus how its targets were made.
#[derive(Debug, Clone, PartialEq)]
pub struct Definition {
    /// The scenario, validated.
    pub scenario: Scenario,
    /// The target layout it was generated from (for redraws in robustness studies).
    pub layout: TargetLayout,
    /// Where it came from (`builtin:<name>` or a path).
    pub source: String,
    /// Ranges of a Monte Carlo study (the `[monte_carlo]` table).
    pub monte_carlo: crate::monte_carlo::MonteCarloSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    #[allow(dead_code)]
    extends: Option<String>,
    start: [f64; 2],
    end: [f64; 2],
    #[serde(default)]
    params: Params,
    #[serde(default = "still_water")]
    current: Current,
    targets: RawTargets,
    #[serde(default)]
    obstacles: Vec<RawObstacle>,
    #[serde(default)]
    truth: models::Truth,
    #[serde(default)]
    monte_carlo: crate::monte_carlo::MonteCarloSpec,
    #[serde(default)]
    planner: models::PlannerChoices,
    #[serde(default)]
    faults: models::Faults,
}

fn still_water() -> Current {
    Current::None
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTargets {
    kind: Option<String>,
    positions: Option<Vec<[f64; 2]>>,
    count: Option<usize>,
    center: Option<[f64; 2]>,
    sigma: Option<f64>,
    min: Option<[f64; 2]>,
    max: Option<[f64; 2]>,
    seed: Option<u64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    center: [f64; 2],
    radius: Option<f64>,
}

/// Largest target count, explicit or generated (see [`crate::bounds`]).
pub use crate::bounds::MAX_TARGETS;

/// Turns a toml error into one line: `line:col: message`.
fn toml_message(text: Option<&str>, e: &toml::de::Error) -> String {
    let msg = e.message().trim().replace('\n', " ");
    match (text, e.span()) {
        (Some(text), Some(span)) => {
            let at = span.start.min(text.len());
            let before = &text[..at];
            let line = before.matches('\n').count() + 1;
            let line_start = before.rfind('\n').map_or(0, |i| i + 1);
            let col = at - line_start + 1;
            let line_end = text[line_start..]
                .find('\n')
                .map_or(text.len(), |i| line_start + i);
            let source = text[line_start..line_end].trim();
            if source.is_empty() {
                format!("{line}:{col}: {msg}")
            } else {
                format!("{line}:{col}: `{source}`: {msg}")
            }
        }
        _ => msg,
    }
}

/// Merges `over` into `base`: tables recursively, everything else replaced.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(key, v);
            }
        }
    }
}

/// Where `extends` may look.
pub(crate) enum Origin<'a> {
    /// A built-in scenario: `extends` may name other built-ins only.
    Builtin,
    /// A file: `extends` may name a built-in or a path relative to `dir`.
    File { dir: &'a Path },
}

/// Resolves `extends` chains into one merged table (depth-limited against cycles).
fn resolve(
    file: &str,
    mut table: toml::Table,
    origin: &Origin<'_>,
    depth: usize,
) -> Result<toml::Table, LoadError> {
    let Some(parent) = table.remove("extends") else {
        return Ok(table);
    };
    let invalid = |message: String| LoadError::Invalid {
        file: file.to_string(),
        message,
    };
    let toml::Value::String(parent) = parent else {
        return Err(invalid(
            "extends: must be a string (a built-in name or a file path)".into(),
        ));
    };
    if depth >= 8 {
        return Err(invalid(format!(
            "extends = \"{parent}\": chain deeper than 8 (a cycle?)"
        )));
    }
    let (parent_file, parent_text, parent_dir): (String, String, Option<PathBuf>) = if let Some(
        text,
    ) =
        crate::texts::builtin_text(&parent)
    {
        (format!("builtin:{parent}"), text.to_string(), None)
    } else if let Origin::File { dir } = origin
        && dir.join(&parent).is_file()
    {
        let path = dir.join(&parent);
        let text = std::fs::read_to_string(&path).map_err(|source| LoadError::Io {
            path: path.clone(),
            source,
        })?;
        (
            path.display().to_string(),
            text,
            path.parent().map(Path::to_path_buf),
        )
    } else {
        return Err(invalid(format!(
            "extends = \"{parent}\": neither a built-in scenario ({}) nor a file next to this one",
            crate::texts::builtin_names().join(", ")
        )));
    };
    let parent_table: toml::Table =
        parent_text
            .parse()
            .map_err(|e: toml::de::Error| LoadError::Parse {
                file: parent_file.clone(),
                message: toml_message(Some(&parent_text), &e),
            })?;
    let parent_origin = match &parent_dir {
        Some(dir) => Origin::File { dir },
        None => Origin::Builtin,
    };
    let mut merged = resolve(&parent_file, parent_table, &parent_origin, depth + 1)?;
    merge(&mut merged, table);
    Ok(merged)
}

/// Rewrites the planar array's file keys of the `[params]` table of `scenario` into the form
/// `models::Params` reads (`array = { planar = { x, y } }`, `antennas = x * y`). Returns whether
/// it changed the table; an error is a one-line reason naming the field.
fn planar_array(scenario: &mut toml::Table) -> Result<bool, String> {
    let Some(toml::Value::Table(params)) = scenario.get_mut("params") else {
        return Ok(false);
    };
    let planar = matches!(params.get("array"), Some(toml::Value::String(a)) if a == "planar");
    let x = params.remove("antennas_x");
    let y = params.remove("antennas_y");
    if !planar {
        if let Some(field) = [("antennas_x", &x), ("antennas_y", &y)]
            .iter()
            .find_map(|(f, v)| v.is_some().then_some(*f))
        {
            // Quoted on one line whatever it holds (a TOML string with a newline would be
            // written as a multi-line string).
            let array = params
                .get("array")
                .map_or("\"vertical\"".to_string(), |a| match a {
                    toml::Value::String(s) => format!("{s:?}"),
                    other => other.to_string().replace('\n', " "),
                });
            return Err(format!(
                "params.{field} is only used with array = \"planar\" (this file has array = {array})"
            ));
        }
        return Ok(false);
    }
    let count = |field: &str, v: Option<toml::Value>| -> Result<i64, String> {
        match v {
            None => Err(format!(
                "params.{field} is missing (required with array = \"planar\")"
            )),
            Some(toml::Value::Integer(n)) if (1..=64).contains(&n) => Ok(n),
            Some(v) => Err(format!(
                "params.{field} = {v}: must be an integer in 1..=64"
            )),
        }
    };
    let (x, y) = (count("antennas_x", x)?, count("antennas_y", y)?);
    let m = x * y;
    match params.get("antennas") {
        None => {}
        Some(toml::Value::Integer(a)) if *a == m => {}
        Some(a) => {
            return Err(format!(
                "params.antennas = {a}: must equal antennas_x * antennas_y = {x} * {y} = {m} with \
                 array = \"planar\" (or be left out)"
            ));
        }
    }
    params.insert("antennas".into(), toml::Value::Integer(m));
    let mut dims = toml::Table::new();
    dims.insert("x".into(), toml::Value::Integer(x));
    dims.insert("y".into(), toml::Value::Integer(y));
    let mut array = toml::Table::new();
    array.insert("planar".into(), toml::Value::Table(dims));
    params.insert("array".into(), toml::Value::Table(array));
    Ok(true)
}

/// Parses scenario text. `file` names it in errors.
pub(crate) fn parse(text: &str, file: &str, origin: &Origin<'_>) -> Result<Definition, LoadError> {
    let parse_err = |text: Option<&str>, e: toml::de::Error| LoadError::Parse {
        file: file.to_string(),
        message: toml_message(text, &e),
    };
    let invalid = |message: String| LoadError::Invalid {
        file: file.to_string(),
        message,
    };
    // A merged table has no text to point into: its errors name the key's path instead.
    let from_table = |table: toml::Table| -> Result<RawScenario, LoadError> {
        serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let path = e.path().to_string();
            let message = toml_message(None, e.inner());
            LoadError::Parse {
                file: file.to_string(),
                message: if path == "." {
                    message
                } else {
                    format!("{path}: {message}")
                },
            }
        })
    };
    let mut table: toml::Table = text.parse().map_err(|e| parse_err(Some(text), e))?;
    let raw: RawScenario = if table.contains_key("extends") {
        let mut merged = resolve(file, table, origin, 0)?;
        planar_array(&mut merged).map_err(invalid)?;
        from_table(merged)?
    } else if planar_array(&mut table).map_err(invalid)? {
        from_table(table)?
    } else {
        // Straight from the text so that errors carry line and column.
        toml::from_str(text).map_err(|e| parse_err(Some(text), e))?
    };
    build(raw, file)
}

fn vec2(a: [f64; 2]) -> Vector2<f64> {
    Vector2::new(a[0], a[1])
}

fn build(raw: RawScenario, file: &str) -> Result<Definition, LoadError> {
    let invalid = |message: String| LoadError::Invalid {
        file: file.to_string(),
        message,
    };
    if raw.name.is_empty()
        || !raw
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        return Err(invalid(format!(
            "name = \"{}\": must be non-empty letters, digits, '-' or '_' (it names the output folder)",
            raw.name
        )));
    }
    let layout = layout(raw.targets).map_err(invalid)?;
    let obstacles = raw
        .obstacles
        .into_iter()
        .map(|o| Obstacle {
            center: vec2(o.center),
            radius: o.radius.unwrap_or(raw.params.obstacle_radius),
        })
        .collect();
    if let Current::Wave { vw_max } = raw.current
        && !vw_max.is_finite()
    {
        return Err(invalid(format!(
            "current.vw_max = {vw_max}: must be a finite number (m/s)"
        )));
    }
    let scenario = Scenario {
        name: raw.name,
        description: raw.description,
        params: raw.params,
        start: vec2(raw.start),
        end: vec2(raw.end),
        targets: layout.generate(),
        obstacles,
        current: raw.current,
        truth: raw.truth,
        planner: raw.planner,
        faults: raw.faults,
    };
    scenario.validate().map_err(|e| invalid(e.to_string()))?;
    crate::bounds::check(&scenario).map_err(invalid)?;
    raw.monte_carlo.validate().map_err(invalid)?;
    Ok(Definition {
        scenario,
        layout,
        source: file.to_string(),
        monte_carlo: raw.monte_carlo,
    })
}

fn layout(t: RawTargets) -> Result<TargetLayout, String> {
    let kind = t.kind.as_deref().unwrap_or(if t.positions.is_some() {
        "positions"
    } else {
        ""
    });
    let unused = |field: &str, present: bool| {
        if present {
            Err(format!(
                "targets.{field} is not used with kind = \"{kind}\""
            ))
        } else {
            Ok(())
        }
    };
    let need =
        |field: &str| format!("targets.{field} is missing (required with kind = \"{kind}\")");
    let count = |c: Option<usize>| -> Result<usize, String> {
        let c = c.ok_or_else(|| need("count"))?;
        crate::bounds::check_count("targets.count", c)?;
        Ok(c)
    };
    let point = |field: &str, p: Option<[f64; 2]>| -> Result<Vector2<f64>, String> {
        let p = p.ok_or_else(|| need(field))?;
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(format!(
                "targets.{field} = [{}, {}]: must be finite numbers",
                p[0], p[1]
            ));
        }
        crate::bounds::check_point(&format!("targets.{field}"), &vec2(p))?;
        Ok(vec2(p))
    };
    match kind {
        "positions" => {
            unused("count", t.count.is_some())?;
            unused("center", t.center.is_some())?;
            unused("sigma", t.sigma.is_some())?;
            unused("min", t.min.is_some())?;
            unused("max", t.max.is_some())?;
            unused("seed", t.seed.is_some())?;
            let positions = t.positions.ok_or_else(|| need("positions"))?;
            if positions.len() > MAX_TARGETS {
                return Err(format!(
                    "targets.positions: {} given, at most {MAX_TARGETS} allowed",
                    positions.len()
                ));
            }
            Ok(TargetLayout::Positions {
                positions: positions.into_iter().map(vec2).collect(),
            })
        }
        "gaussian" => {
            unused("positions", t.positions.is_some())?;
            unused("min", t.min.is_some())?;
            unused("max", t.max.is_some())?;
            let count = count(t.count)?;
            let center = point("center", t.center)?;
            let sigma = t.sigma.ok_or_else(|| need("sigma"))?;
            if !(sigma.is_finite() && sigma >= 0.0) {
                return Err(format!(
                    "targets.sigma = {sigma}: must be a finite number >= 0 m"
                ));
            }
            crate::bounds::check_length("targets.sigma", sigma)?;
            Ok(TargetLayout::Gaussian {
                count,
                center,
                sigma,
                seed: t.seed.unwrap_or(0),
            })
        }
        "uniform" => {
            unused("positions", t.positions.is_some())?;
            unused("center", t.center.is_some())?;
            unused("sigma", t.sigma.is_some())?;
            let min = point("min", t.min)?;
            let max = point("max", t.max)?;
            if min.x > max.x || min.y > max.y {
                return Err(format!(
                    "targets.min = [{}, {}] must not exceed targets.max = [{}, {}] in either axis",
                    min.x, min.y, max.x, max.y
                ));
            }
            Ok(TargetLayout::Uniform {
                count: count(t.count)?,
                min,
                max,
                seed: t.seed.unwrap_or(0),
            })
        }
        "" => Err(
            "targets: give `positions = [[x, y], ...]` or `kind = \"gaussian\"` or \
                   `kind = \"uniform\"`"
                .into(),
        ),
        other => Err(format!(
            "targets.kind = \"{other}\": allowed are \"positions\", \"gaussian\", \"uniform\""
        )),
    }
}

/// Loads a scenario file.
pub fn load_file(path: &Path) -> Result<Definition, LoadError> {
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    parse(&text, &path.display().to_string(), &Origin::File { dir })
}

/// Parses scenario text as if read from a file in `dir` (for `extends` paths).
pub fn load_str(text: &str, file: &str, dir: &Path) -> Result<Definition, LoadError> {
    parse(text, file, &Origin::File { dir })
}

/// Loads every `*.toml` file of a folder, sorted by file name; two files with the same scenario
/// name are an error.
pub fn load_dir(dir: &Path) -> Result<Vec<Definition>, LoadError> {
    let entries = std::fs::read_dir(dir).map_err(|source| LoadError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut paths = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|source| LoadError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "toml") {
            paths.push(path);
        }
    }
    paths.sort();
    let defs = paths
        .iter()
        .map(|p| load_file(p))
        .collect::<Result<Vec<_>, _>>()?;
    check_unique(&defs)?;
    Ok(defs)
}

/// Fails on the first two definitions that share a name.
pub fn check_unique(defs: &[Definition]) -> Result<(), LoadError> {
    for (i, a) in defs.iter().enumerate() {
        if let Some(b) = defs[i + 1..]
            .iter()
            .find(|b| b.scenario.name == a.scenario.name)
        {
            return Err(LoadError::Duplicate {
                name: a.scenario.name.clone(),
                first: a.source.clone(),
                second: b.source.clone(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod keys;
