//! What a findings run measures ([`Config`]): the arrays, the rows, the layout seeds and the
//! swept values of each study, with the paper's values (`full`) and the tests' small set
//! (`quick`).

use super::arrays::{ARRAYS, ArrayCase};
use super::rows::{Finding, GAMMA_S_LINES_DB, Need};
use crate::sweep::{Study, Values};
use std::collections::BTreeMap;

/// What to measure.
#[derive(Debug, Clone)]
pub struct Config {
    /// A name for the tables (`full`, `quick`).
    pub name: &'static str,
    /// The arrays.
    pub arrays: Vec<ArrayCase>,
    /// The rows.
    pub findings: Vec<Finding>,
    /// Layout seeds of the base scenario's generator for the comparison and the single-change
    /// rows (p_max, K, Γ_s, wave).
    pub layouts: Vec<u64>,
    /// Layout seeds for the line studies (σ, Z, Γ_c).
    pub line_layouts: Vec<u64>,
    /// The swept values of each study (x, and the lines of `z-gamma-s` and `gamma-c`).
    pub values: BTreeMap<Study, Values>,
}

impl Config {
    /// The configuration of `sim findings`: the paper's values, five layouts for the comparison
    /// and single-change rows, three for the line studies.
    pub fn full() -> Config {
        let v = |x: &[f64], lines: &[f64]| Values {
            x: x.to_vec(),
            lines: lines.to_vec(),
        };
        Config {
            name: "full",
            arrays: ARRAYS.to_vec(),
            findings: Finding::ALL.to_vec(),
            layouts: (1..=5).collect(),
            line_layouts: (1..=3).collect(),
            values: BTreeMap::from([
                (Study::Power, v(&[20.0, 15.0], &[])),
                (Study::K, v(&[15.0, 32.0, 56.0], &[])),
                (Study::Sigma, v(&[30.0, 40.0, 50.0, 60.0, 70.0, 80.0], &[])),
                (
                    Study::ZGammaS,
                    v(
                        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0],
                        &[GAMMA_S_LINES_DB[0], 3.0, GAMMA_S_LINES_DB[1]],
                    ),
                ),
                (
                    Study::GammaC,
                    v(&[10.0, 11.0, 12.0, 13.0], &[10.0, 12.0, 14.0]),
                ),
                (Study::Wave, v(&[3.0, -3.0], &[])),
            ]),
        }
    }

    /// The tests' configuration (`sim findings --quick`): the default layout only, and each
    /// sweep at its ends (K = 15 and 32, σ = 30 and 80 m, Z = 1, 4 and 8, Γ_c = 10 and 13,
    /// Γ_s^total = 10 and 14 dB).
    pub fn quick() -> Config {
        let mut c = Config::full();
        c.name = "quick";
        c.layouts = vec![1];
        c.line_layouts = vec![1];
        let v = |x: &[f64], lines: &[f64]| Values {
            x: x.to_vec(),
            lines: lines.to_vec(),
        };
        c.values.insert(Study::K, v(&[15.0, 32.0], &[]));
        c.values.insert(Study::Sigma, v(&[30.0, 80.0], &[]));
        c.values
            .insert(Study::ZGammaS, v(&[1.0, 4.0, 8.0], &GAMMA_S_LINES_DB));
        c.values
            .insert(Study::GammaC, v(&[10.0, 13.0], &[10.0, 14.0]));
        c
    }

    /// The layouts a row is measured on.
    pub fn layouts_of(&self, finding: Finding) -> &[u64] {
        match finding.need() {
            Need::Study(s) if s.is_line() => &self.line_layouts,
            _ => &self.layouts,
        }
    }

    /// The swept values of a study ([`Values::default_for`] where the configuration has none).
    pub fn values_of(&self, study: Study) -> Values {
        self.values
            .get(&study)
            .cloned()
            .unwrap_or_else(|| Values::default_for(study))
    }
}
