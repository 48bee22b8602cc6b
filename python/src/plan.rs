//! Plans: the planner's methods, a plan's tables as numpy arrays, its verification and its JSON.

use crate::convert::{bad_input, matrix, plan_error, to_py};
use crate::scenario::Scenario;
use models::CVector;
use models::channel::{at_altitude, comm_channel};
use models::signal::{flying_snr, hovering_comm_sinr, rate, sensing_sinr_mrc};
use num_complex::Complex64;
use numpy::{PyArray1, PyArrayMethods};
use planner::plan::Mode;
use planner::{Method, Mission, VerifyReport};
use pyo3::prelude::*;

/// A plan of a scenario, with its mission's stages and the verifier's report.
#[pyclass(frozen, module = "isac_uav_usv._native")]
pub struct Plan {
    pub mission: Mission,
    pub verify: VerifyReport,
    pub scenario: models::Scenario,
}

impl Plan {
    fn plan(&self) -> &planner::Plan {
        &self.mission.plan
    }
}

#[pymethods]
impl Plan {
    /// The method that planned it: `proposed`, `sequential-access` or `leader-follower`.
    #[getter]
    fn method(&self) -> &'static str {
        self.plan().method.name()
    }

    /// The scenario's name.
    #[getter]
    fn scenario_name(&self) -> &str {
        &self.plan().scenario
    }

    /// Energy totals (kJ): `uav_propulsion`, `uav_radio`, `usv`, `total`.
    #[getter]
    fn energy_kj(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.plan().energy_kj)
    }

    /// Hover points in visiting order, `(H, 2)` (m).
    #[getter]
    fn hover_points(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let h = &self.plan().hover_points;
        let flat = h
            .iter()
            .flat_map(|r| [r.position.x, r.position.y])
            .collect();
        matrix(py, h.len(), 2, flat)
    }

    /// The hover points' details (position, targets, slots, stand-off, ...), as in `plan.json`.
    #[getter]
    fn hover_records(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.plan().hover_points)
    }

    /// The visiting order of the Bi-TSPN's nodes (start, hover points, end), as in `plan.json`.
    #[getter]
    fn order(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(PyArray1::from_vec(
            py,
            self.plan()
                .order
                .sequence
                .iter()
                .map(|&i| i as i64)
                .collect(),
        )
        .into_any()
        .unbind())
    }

    /// Number of slots.
    #[getter]
    fn slots(&self) -> usize {
        self.plan().slots.len()
    }

    /// Whether each slot hovers (senses), `(N,)` bool.
    #[getter]
    fn hovering(&self, py: Python<'_>) -> Py<PyAny> {
        let v: Vec<bool> = self
            .plan()
            .slots
            .iter()
            .map(|s| s.mode == Mode::Hovering)
            .collect();
        PyArray1::from_vec(py, v).into_any().unbind()
    }

    /// Each slot's stage index, `(N,)` int64.
    #[getter]
    fn stage(&self, py: Python<'_>) -> Py<PyAny> {
        let v: Vec<i64> = self.plan().slots.iter().map(|s| s.stage as i64).collect();
        PyArray1::from_vec(py, v).into_any().unbind()
    }

    /// UAV position at the end of each slot, `(N, 3)` (m).
    #[getter]
    fn uav(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.plan().slots;
        matrix(
            py,
            s.len(),
            3,
            s.iter().flat_map(|x| [x.uav.x, x.uav.y, x.uav.z]).collect(),
        )
    }

    /// USV position at the end of each slot, `(N, 2)` (m).
    #[getter]
    fn usv(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.plan().slots;
        matrix(
            py,
            s.len(),
            2,
            s.iter().flat_map(|x| [x.usv.x, x.usv.y]).collect(),
        )
    }

    /// Each slot's energy (J), `(N, 3)`: UAV propulsion, UAV radio, USV.
    #[getter]
    fn energy_j(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.plan().slots;
        let flat = s
            .iter()
            .flat_map(|x| {
                [
                    x.energy_j.uav_propulsion,
                    x.energy_j.uav_radio,
                    x.energy_j.usv,
                ]
            })
            .collect();
        matrix(py, s.len(), 3, flat)
    }

    /// Communication beams `w[n]`, `(N, M)` complex128.
    #[getter]
    fn w(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.plan().slots;
        let m = self.plan().params.antennas;
        let flat: Vec<Complex64> = s.iter().flat_map(|x| x.w.0.iter().copied()).collect();
        Ok(PyArray1::from_vec(py, flat)
            .reshape([s.len(), m])?
            .into_any()
            .unbind())
    }

    /// Sensing beams `v_k[n]`, `(N, K, M)` complex128 (zero where target k is not sensed).
    #[getter]
    fn v(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.plan().slots;
        let m = self.plan().params.antennas;
        let k = self.scenario.targets.len();
        let mut flat = vec![Complex64::new(0.0, 0.0); s.len() * k * m];
        for (n, slot) in s.iter().enumerate() {
            for (&t, b) in &slot.v {
                for (i, x) in b.0.iter().enumerate() {
                    flat[(n * k + t) * m + i] = *x;
                }
            }
        }
        Ok(PyArray1::from_vec(py, flat)
            .reshape([s.len(), k, m])?
            .into_any()
            .unbind())
    }

    /// Each slot's communication SNR (linear; the SINR with sensing interference in a hover)
    /// at the planned positions without fading.
    #[getter]
    fn comm_snr(&self, py: Python<'_>) -> Py<PyAny> {
        PyArray1::from_vec(py, self.snrs()).into_any().unbind()
    }

    /// Each slot's rate (bit/s/Hz), `log2(1 + comm_snr)`.
    #[getter]
    fn rate(&self, py: Python<'_>) -> Py<PyAny> {
        let v: Vec<f64> = self.snrs().into_iter().map(rate).collect();
        PyArray1::from_vec(py, v).into_any().unbind()
    }

    /// Each slot's sensing SINR of each target, `(N, K)` (linear; 0 where not sensed).
    #[getter]
    fn sensing_snr(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let s = &self.plan().slots;
        let p = &self.scenario.params;
        let k = self.scenario.targets.len();
        let mut flat = vec![0.0; s.len() * k];
        for (n, slot) in s.iter().enumerate() {
            for (&t, b) in &slot.v {
                let others: Vec<&CVector> = slot
                    .v
                    .iter()
                    .filter(|(j, _)| **j != t)
                    .map(|(_, b)| &b.0)
                    .collect();
                flat[n * k + t] =
                    sensing_sinr_mrc(p, &slot.uav, &self.scenario.targets[t], &b.0, &others);
            }
        }
        matrix(py, s.len(), k, flat)
    }

    /// The verifier's report: `ok` and every constraint's worst margin.
    fn verify(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let d = pyo3::types::PyDict::new(py);
        d.set_item("ok", self.verify.ok())?;
        d.set_item("margins", to_py(py, &self.verify.margins)?)?;
        d.set_item("energy_kj", to_py(py, &self.verify.energy_kj)?)?;
        Ok(d.into_any().unbind())
    }

    /// `plan.json`'s text, as `sim plan` writes it.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(self.plan()).map_err(bad_input)
    }

    /// `plan.json` as a dict.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, self.plan())
    }

    /// The mission's stages (time, energy and solver report of each), as in `summary.json`.
    #[getter]
    fn stages(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.mission.stages)
    }

    fn __repr__(&self) -> String {
        let p = self.plan();
        format!(
            "Plan({:?}, {}, {} hover points, {} slots, {:.2} kJ)",
            p.scenario,
            p.method.name(),
            p.hover_points.len(),
            p.slots.len(),
            p.energy_kj.total
        )
    }
}

impl Plan {
    fn snrs(&self) -> Vec<f64> {
        let p = &self.scenario.params;
        self.plan()
            .slots
            .iter()
            .map(|s| {
                let q = at_altitude(p, &nalgebra::Vector2::new(s.uav.x, s.uav.y));
                let h = comm_channel(p, &q, &s.usv, Complex64::new(1.0, 0.0));
                match s.mode {
                    Mode::Flying => flying_snr(p, &h, &s.w.0),
                    Mode::Hovering => {
                        let beams: Vec<&CVector> = s.v.values().map(|b| &b.0).collect();
                        hovering_comm_sinr(p, &h, &s.w.0, &beams)
                    }
                }
            })
            .collect()
    }
}

/// Plans `scenario` with `method` (`proposed`, `sequential-access`, `leader-follower`) and
/// verifies the plan, without the GIL.
#[pyfunction]
#[pyo3(signature = (scenario, method = "proposed"))]
pub fn plan(py: Python<'_>, scenario: &Scenario, method: &str) -> PyResult<Plan> {
    let method = match method {
        "proposed" => Method::Proposed,
        "sequential-access" => Method::SequentialAccess,
        "leader-follower" => Method::LeaderFollower,
        other => {
            return Err(bad_input(format!(
                "method = {other:?}: allowed \"proposed\", \"sequential-access\", \
                 \"leader-follower\""
            )));
        }
    };
    let s = scenario.model();
    py.detach(|| {
        crate::in_own_pool(|| {
            let mission = planner::plan_method(&s, method).map_err(|e| e.to_string())?;
            let verify = planner::verify(&s, &mission.plan);
            Ok::<_, String>(Plan {
                mission,
                verify,
                scenario: s,
            })
        })
    })
    .map_err(plan_error)
}
