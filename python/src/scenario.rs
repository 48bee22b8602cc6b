//! Scenarios: the built-ins, files and dicts in the file's shape, and copies with changed keys.

use crate::convert::{bad_input, dict_to_table, matrix, to_py};
use ::scenarios::Definition;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A loaded, validated scenario, with the TOML table it was loaded from (so that a copy with
/// changed keys is loaded, and checked, as a file with those keys would be).
#[pyclass(frozen, module = "isac_uav_usv._native")]
pub struct Scenario {
    pub def: Definition,
    table: toml::Table,
    file: String,
    dir: PathBuf,
}

impl Scenario {
    fn of_table(table: toml::Table, file: String, dir: PathBuf) -> PyResult<Scenario> {
        let text = toml::to_string(&table).map_err(bad_input)?;
        let def = ::scenarios::load_str(&text, &file, &dir).map_err(bad_input)?;
        Ok(Scenario {
            def,
            table,
            file,
            dir,
        })
    }

    /// A copy with the keys of `table_name` replaced by `keys`.
    pub fn changed(&self, table_name: &str, keys: &Bound<'_, PyDict>) -> PyResult<Scenario> {
        let mut table = self.table.clone();
        let changes = dict_to_table(keys, table_name)?;
        let entry = table
            .entry(table_name)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let Some(t) = entry.as_table_mut() else {
            return Err(bad_input(format!("{table_name}: is not a table")));
        };
        for (k, v) in changes {
            t.insert(k, v);
        }
        Scenario::of_table(table, self.file.clone(), self.dir.clone())
    }

    /// A copy of the model scenario (for the simulator's per-run changes).
    pub fn model(&self) -> models::Scenario {
        self.def.scenario.clone()
    }
}

#[pymethods]
impl Scenario {
    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.def.scenario.name
    }

    /// The one-line description.
    #[getter]
    fn description(&self) -> &str {
        &self.def.scenario.description
    }

    /// Where it came from: `builtin:<name>`, a path, or `<dict>`.
    #[getter]
    fn source(&self) -> &str {
        &self.def.source
    }

    /// Target positions, `(K, 2)` (m).
    #[getter]
    fn targets(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let t = &self.def.scenario.targets;
        matrix(py, t.len(), 2, t.iter().flat_map(|p| [p.x, p.y]).collect())
    }

    /// Start of both vehicles `[x, y]` (m).
    #[getter]
    fn start(&self) -> [f64; 2] {
        let s = self.def.scenario.start;
        [s.x, s.y]
    }

    /// End of both vehicles `[x, y]` (m).
    #[getter]
    fn end(&self) -> [f64; 2] {
        let e = self.def.scenario.end;
        [e.x, e.y]
    }

    /// Every parameter (the `[params]` table resolved), as a dict.
    #[getter]
    fn params(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.def.scenario.params)
    }

    /// The table the scenario was loaded from (`extends` unresolved), in the file's shape.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.table).map_err(bad_input)
    }

    /// A copy with keys of one table changed (`params`, `truth`, `planner`, ...), loaded and
    /// checked as a file with those keys would be.
    fn with_table(&self, table: &str, keys: &Bound<'_, PyDict>) -> PyResult<Scenario> {
        self.changed(table, keys)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, {} targets, {} obstacles)",
            self.def.scenario.name,
            self.def.scenario.targets.len(),
            self.def.scenario.obstacles.len()
        )
    }
}

/// The built-in scenarios' names.
#[pyfunction]
#[pyo3(name = "scenarios")]
pub fn builtin_scenarios() -> Vec<&'static str> {
    ::scenarios::builtin_names()
}

/// A built-in scenario.
#[pyfunction]
pub fn load_builtin(name: &str) -> PyResult<Scenario> {
    let def = ::scenarios::builtin(name).map_err(bad_input)?;
    let text = ::scenarios::builtin::builtin_text(name).unwrap_or_default();
    let table: toml::Table = toml::from_str(text).map_err(bad_input)?;
    Ok(Scenario {
        def,
        table,
        file: format!("builtin:{name}"),
        dir: PathBuf::from("."),
    })
}

/// A scenario file (TOML); `extends` paths are relative to its folder.
#[pyfunction]
pub fn load_file(path: PathBuf) -> PyResult<Scenario> {
    let def = ::scenarios::load_file(&path).map_err(bad_input)?;
    let text = std::fs::read_to_string(&path).map_err(bad_input)?;
    let table: toml::Table = toml::from_str(&text).map_err(bad_input)?;
    let dir = path
        .parent()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."));
    Ok(Scenario {
        def,
        table,
        file: path.display().to_string(),
        dir,
    })
}

/// A scenario from a dict in the file's shape; `extends` paths are relative to `dir`.
#[pyfunction]
pub fn load_dict(d: &Bound<'_, PyDict>, dir: PathBuf) -> PyResult<Scenario> {
    let table = dict_to_table(d, "")?;
    Scenario::of_table(table, "<dict>".into(), dir)
}
