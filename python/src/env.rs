//! The Gymnasium environment's core (`sim::env::Env`): the Python class
//! `isac_uav_usv.InspectionEnv` holds one and adds the spaces and Gymnasium's seeding.

use crate::convert::{bad_input, dict_to_table, plan_error, to_py};
use crate::scenario::Scenario;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sim::env::{Env, EnvOptions};
use std::sync::Mutex;

/// Gymnasium's step: `(observation, reward, terminated, truncated, info)`.
type StepResult = (Py<PyAny>, f64, bool, bool, Py<PyAny>);

/// One episode of the co-simulator, stepped slot by slot.
#[pyclass(frozen, module = "isac_uav_usv._native")]
pub struct NativeEnv {
    env: Mutex<Env>,
    plan: Py<crate::plan::Plan>,
}

impl NativeEnv {
    fn with<R>(&self, f: impl FnOnce(&mut Env) -> R) -> R {
        let mut g = self.env.lock().unwrap_or_else(|p| p.into_inner());
        f(&mut g)
    }
}

fn observation(py: Python<'_>, o: Vec<f32>) -> Py<PyAny> {
    PyArray1::from_vec(py, o).into_any().unbind()
}

#[pymethods]
impl NativeEnv {
    /// An environment of `scenario` with `options` (the keys of `sim::env::EnvOptions`),
    /// which plans the scenario with the paper's method for the reference policy.
    #[new]
    #[pyo3(signature = (scenario, options = None))]
    fn new(
        py: Python<'_>,
        scenario: &Scenario,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let options: EnvOptions = match options {
            None => EnvOptions::default(),
            Some(d) => toml::Value::Table(dict_to_table(d, "")?)
                .try_into()
                .map_err(|e: toml::de::Error| bad_input(e.message().replace('\n', " ")))?,
        };
        let s = scenario.model();
        options.validate(&s).map_err(bad_input)?;
        let (env, mission, verify) = py
            .detach(|| {
                crate::in_own_pool(|| {
                    let mission = planner::plan(&s)?;
                    let verify = planner::verify(&s, &mission.plan);
                    let env = Env::with_plan(&s, mission.plan.clone(), options);
                    Ok::<_, planner::PlanError>((env, mission, verify))
                })
            })
            .map_err(plan_error)?;
        let env = env.map_err(bad_input)?;
        let plan = Py::new(
            py,
            crate::plan::Plan {
                mission,
                verify,
                scenario: s,
            },
        )?;
        Ok(NativeEnv {
            env: Mutex::new(env),
            plan,
        })
    }

    /// Starts an episode; `seed` replaces the scenario's `[truth] seed`. Returns the observation.
    #[pyo3(signature = (seed = None))]
    fn reset(&self, py: Python<'_>, seed: Option<u64>) -> Py<PyAny> {
        let o = py.detach(|| self.with(|e| e.reset(seed)));
        observation(py, o)
    }

    /// Steps one slot: `(observation, reward, terminated, truncated, info)`.
    fn step(&self, py: Python<'_>, action: Vec<f64>) -> PyResult<StepResult> {
        let s = py
            .detach(|| self.with(|e| e.step(&action)))
            .map_err(bad_input)?;
        Ok((
            observation(py, s.observation),
            s.reward,
            s.terminated,
            s.truncated,
            to_py(py, &s.info)?,
        ))
    }

    /// The reference policy's action for the coming slot (the in-loop replanner).
    fn reference_action(&self, py: Python<'_>) -> Vec<f64> {
        py.detach(|| self.with(|e| e.reference_action().to_vec()))
    }

    /// The current observation.
    fn observation(&self, py: Python<'_>) -> Py<PyAny> {
        let o = self.with(|e| e.observation());
        observation(py, o)
    }

    /// Length of the observation.
    #[getter]
    fn observation_len(&self) -> usize {
        self.with(|e| e.observation_len())
    }

    /// Slots after which an episode is truncated.
    #[getter]
    fn max_slots(&self) -> usize {
        self.with(|e| e.max_slots())
    }

    /// Slots stepped in this episode.
    #[getter]
    fn slot(&self) -> usize {
        self.with(|e| e.slot())
    }

    /// The options, resolved.
    #[getter]
    fn options(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let o = self.with(|e| e.options().clone());
        to_py(py, &o)
    }

    /// Both vehicles' state: positions and velocities (m, m/s).
    #[getter]
    fn state(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let st = self.with(|e| e.state());
        let d = PyDict::new(py);
        d.set_item("uav", [st.uav.x, st.uav.y, st.uav_z])?;
        d.set_item("uav_velocity", [st.uav_velocity.x, st.uav_velocity.y])?;
        d.set_item("usv", [st.usv.x, st.usv.y])?;
        d.set_item("usv_velocity", [st.usv_velocity.x, st.usv_velocity.y])?;
        d.set_item("usv_heading", st.usv_heading)?;
        Ok(d.into_any().unbind())
    }

    /// Each target's cumulative realized sensing SNR so far (linear).
    #[getter]
    fn sensed(&self, py: Python<'_>) -> Py<PyAny> {
        let v = self.with(|e| e.sensed().to_vec());
        PyArray1::from_vec(py, v).into_any().unbind()
    }

    /// The paper's plan the reference policy flies.
    #[getter]
    fn plan(&self, py: Python<'_>) -> Py<crate::plan::Plan> {
        self.plan.clone_ref(py)
    }
}
