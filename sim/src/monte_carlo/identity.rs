//! A study's identity, `study.json`: which study (or which shard of one) a folder holds.
//!
//! The file holds the study's definition itself (the loaded scenario, its target layout and its
//! `[monte_carlo]` ranges, serialized by serde), not a hash of it. Two studies are the same when
//! their definitions are equal as JSON values after the stored one is read back through
//! today's types. Every table of a definition reads a missing field as its default
//! (`#[serde(default)]`, as the scenario file does), so a study written before a field existed
//! reads that field as the default it ran with: adding a field with a default keeps every
//! earlier study resumable and mergeable, and a study of another value of any field is refused
//! with the field named.

use super::StudyOptions;
use models::Scenario;
use scenarios::{Definition, MonteCarloSpec, TargetLayout};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;

/// The file that names the study a folder holds.
pub const STUDY_FILE: &str = "study.json";

/// What a study plans and draws: the parts of a [`Definition`] its runs depend on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyDefinition {
    /// The scenario as loaded (parameters, targets, obstacles, current, `[truth]`,
    /// `[planner]`).
    pub scenario: Scenario,
    /// The target layout the runs redraw.
    pub layout: TargetLayout,
    /// The ranges the runs draw from.
    pub monte_carlo: MonteCarloSpec,
}

impl StudyDefinition {
    /// The definition of a study of `def`.
    pub fn of(def: &Definition) -> StudyDefinition {
        StudyDefinition {
            scenario: def.scenario.clone(),
            layout: def.layout.clone(),
            monte_carlo: def.monte_carlo.clone(),
        }
    }
}

/// `study.json`: which study (or which shard of one) a folder holds. [`super::study`] writes it
/// before its first run, so that [`super::merge`] can tell a shard that never started, one that
/// was interrupted and one that finished apart, and check that the shards belong together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyMeta {
    /// Scenario name.
    pub scenario: String,
    /// What the runs plan and draw: shards of one study plan and draw the same things.
    pub definition: StudyDefinition,
    /// Runs of the whole study.
    pub runs: usize,
    /// Study seed.
    pub seed: u64,
    /// Whether every plan is also flown open loop.
    pub compare_open_loop: bool,
    /// `[I, N]` of a shard; absent for a whole study.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<(usize, usize)>,
}

impl StudyMeta {
    /// The study that `options` run on `def`.
    pub fn of(def: &Definition, options: &StudyOptions) -> StudyMeta {
        StudyMeta {
            scenario: def.scenario.name.clone(),
            definition: StudyDefinition::of(def),
            runs: options.runs,
            seed: options.seed,
            compare_open_loop: options.compare_open_loop,
            shard: options.shard,
        }
    }

    /// `(I, N)`, `(0, 1)` for a whole study.
    pub fn shard_or_whole(&self) -> (usize, usize) {
        self.shard.unwrap_or((0, 1))
    }

    /// The runs this folder must hold when it is finished.
    pub fn expected_runs(&self) -> impl Iterator<Item = usize> + use<> {
        let (k, n) = self.shard_or_whole();
        (0..self.runs).filter(move |i| i % n == k)
    }

    /// What tells this study from `other`: `(field, this, other)` of the first field that
    /// differs, a definition's field by its scenario-file key (`params.gamma_c`,
    /// `monte_carlo.fading`, `layout.seed`). `same_shard` also compares the shard index, not
    /// only the shard count.
    pub fn difference(
        &self,
        other: &StudyMeta,
        same_shard: bool,
    ) -> Option<(String, String, String)> {
        let shard = |m: &StudyMeta| match (m.shard, same_shard) {
            (None, true) => "none".to_string(),
            (Some((i, n)), true) => format!("{i}/{n}"),
            (_, false) => m.shard_or_whole().1.to_string(),
        };
        let fields = |m: &StudyMeta| {
            [
                ("--runs", m.runs.to_string()),
                ("--seed", m.seed.to_string()),
                ("--compare-open-loop", m.compare_open_loop.to_string()),
                (if same_shard { "--shard" } else { "shard count" }, shard(m)),
            ]
        };
        if self.scenario != other.scenario {
            return Some((
                "scenario".into(),
                self.scenario.clone(),
                other.scenario.clone(),
            ));
        }
        let value = |d: &StudyDefinition| serde_json::to_value(d).unwrap_or(Value::Null);
        if let Some((path, a, b)) = first_difference(
            &value(&self.definition),
            &value(&other.definition),
            String::new(),
        ) {
            let key = path.strip_prefix("scenario.").unwrap_or(&path).to_string();
            return Some((key, a, b));
        }
        fields(self)
            .into_iter()
            .zip(fields(other))
            .find(|((_, a), (_, b))| a != b)
            .map(|((name, a), (_, b))| (name.to_string(), a, b))
    }
}

/// The first leaf where two JSON values differ, by path (`a.b[2].c`), with both leaves as
/// JSON text (`absent` where one has no such key).
fn first_difference(a: &Value, b: &Value, path: String) -> Option<(String, String, String)> {
    let join = |key: &str| {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(u), Some(v)) => first_difference(u, v, join(k)),
                (u, v) => {
                    let text = |w: Option<&Value>| w.map_or("absent".to_string(), short);
                    Some((join(k), text(u), text(v)))
                }
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(u, v, format!("{path}[{i}]"))),
        _ if a == b => None,
        _ => Some((path, short(a), short(b))),
    }
}

/// A JSON value as text, cut to 60 characters.
fn short(v: &Value) -> String {
    let text = v.to_string();
    match text.char_indices().nth(60) {
        Some((i, _)) => format!("{}...", &text[..i]),
        None => text,
    }
}

/// Reads `study.json` of a folder (`None` when there is none). A study file of a sim that kept
/// only a hash of the definition cannot be compared with anything, and says so.
pub fn read_meta(dir: &Path) -> Result<Option<StudyMeta>, String> {
    let path = dir.join(STUDY_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    let bad = |e: String| format!("{}: not a study file: {e}", path.display());
    let value: Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    if value.get("definition").is_some_and(Value::is_string) {
        return Err(format!(
            "{}: written by an older sim, which kept a hash of the scenario rather than the \
             scenario itself, so the study cannot be matched: run it again without --resume \
             (or in another folder)",
            path.display()
        ));
    }
    serde_json::from_value(value)
        .map(Some)
        .map_err(|e| bad(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta() -> StudyMeta {
        let def = scenarios::builtin("paper-default").unwrap();
        let options = StudyOptions {
            runs: 20,
            seed: 1,
            ..StudyOptions::default()
        };
        StudyMeta::of(&def, &options)
    }

    /// `study.json` of `m` with `edit` applied to its JSON, read back.
    fn edited(m: &StudyMeta, edit: impl FnOnce(&mut Value)) -> Result<Option<StudyMeta>, String> {
        let dir = tempfile::tempdir().unwrap();
        let mut v = serde_json::to_value(m).unwrap();
        edit(&mut v);
        std::fs::write(
            dir.path().join(STUDY_FILE),
            serde_json::to_string_pretty(&v).unwrap(),
        )
        .unwrap();
        read_meta(dir.path())
    }

    fn remove(v: &mut Value, path: &[&str]) {
        let (last, parents) = path.split_last().unwrap();
        let mut at = v;
        for p in parents {
            at = at.get_mut(*p).unwrap();
        }
        assert!(
            at.as_object_mut().unwrap().remove(*last).is_some(),
            "{path:?}"
        );
    }

    #[test]
    fn a_study_written_before_a_field_existed_is_the_same_study() {
        let m = meta();
        let same = edited(&m, |_| {}).unwrap().unwrap();
        assert_eq!(same, m, "study.json reads back exactly");
        // As a sim would have written it before these fields (and the whole `[truth]` table)
        // existed: each reads as its default, which the study ran with.
        let old = edited(&m, |v| {
            remove(
                v,
                &["definition", "scenario", "planner", "hover_link_reserve_db"],
            );
            remove(v, &["definition", "scenario", "params", "rotor_area"]);
            remove(v, &["definition", "scenario", "truth"]);
            remove(v, &["definition", "monte_carlo", "thrust_fraction_min"]);
        })
        .unwrap()
        .unwrap();
        assert_eq!(old.difference(&m, true), None);
        assert_eq!(old, m);
    }

    #[test]
    fn another_value_of_any_field_is_another_study_named_by_its_key() {
        let m = meta();
        let mut other = m.clone();
        other.definition.scenario.params.gamma_c = 12.0;
        assert_eq!(
            m.difference(&other, true),
            Some(("params.gamma_c".into(), "13.0".into(), "12.0".into()))
        );
        let mut other = m.clone();
        other.definition.monte_carlo.fading = false;
        assert_eq!(m.difference(&other, true).unwrap().0, "monte_carlo.fading");
        let mut other = m.clone();
        other.definition.scenario.targets[3].x += 1e-9;
        assert_eq!(m.difference(&other, true).unwrap().0, "targets[3][0]");
        let mut other = m.clone();
        other.seed = 2;
        assert_eq!(
            m.difference(&other, true),
            Some(("--seed".into(), "1".into(), "2".into()))
        );
        // A field not at its default is not mistaken for an absent one.
        let changed = edited(&m, |v| {
            v["definition"]["scenario"]["planner"]["probed_hover_lengths"] = Value::Bool(true);
        })
        .unwrap()
        .unwrap();
        assert_eq!(
            changed.difference(&m, true).unwrap().0,
            "planner.probed_hover_lengths"
        );
    }

    #[test]
    fn a_hash_only_study_file_is_refused_with_the_reason() {
        let e = edited(&meta(), |v| {
            v["definition"] = Value::String("0123456789abcdef".into());
        })
        .unwrap_err();
        assert!(e.contains("written by an older sim"), "{e}");
        let e = edited(&meta(), |v| {
            v["definition"]["scenario"]["params"]["no_such_key"] = Value::Bool(true);
        })
        .unwrap_err();
        assert!(
            e.contains("not a study file") && e.contains("no_such_key"),
            "{e}"
        );
    }
}
