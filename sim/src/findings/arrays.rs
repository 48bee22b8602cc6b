//! The array geometries the findings are measured under: the paper's vertical ULA and the
//! arrays that resolve azimuth (`docs/model.md` §3, §6), each a name, a geometry and its
//! antenna count, applied to a scenario.

use models::{ArrayGeometry, Scenario};
use serde::Serialize;

/// An array geometry of the study, with its antenna count `M`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ArrayCase {
    /// Name in the tables and on the command line (`vertical`, `horizontal`, `planar-2x2`, ...).
    pub name: &'static str,
    /// The geometry.
    pub geometry: ArrayGeometry,
    /// `M`, the number of elements.
    pub antennas: usize,
}

/// The arrays of the study: the paper's vertical ULA, the horizontal ULA and a planar array of
/// the same four elements, and a bigger planar array of sixteen. The channel gains stay those of
/// the base scenario, so the 4x4 array's sensing reach `D_s ∝ √M` doubles (`docs/model.md` §6).
pub const ARRAYS: [ArrayCase; 4] = [
    ArrayCase {
        name: "vertical",
        geometry: ArrayGeometry::Vertical,
        antennas: 4,
    },
    ArrayCase {
        name: "horizontal",
        geometry: ArrayGeometry::Horizontal,
        antennas: 4,
    },
    ArrayCase {
        name: "planar-2x2",
        geometry: ArrayGeometry::Planar { x: 2, y: 2 },
        antennas: 4,
    },
    ArrayCase {
        name: "planar-4x4",
        geometry: ArrayGeometry::Planar { x: 4, y: 4 },
        antennas: 16,
    },
];

impl ArrayCase {
    /// The array of [`ARRAYS`] with this name.
    pub fn by_name(name: &str) -> Option<ArrayCase> {
        ARRAYS.iter().copied().find(|a| a.name == name)
    }

    /// The scenario with this array.
    pub fn apply(&self, scenario: &mut Scenario) {
        scenario.params.array = self.geometry;
        scenario.params.antennas = self.antennas;
    }

    /// The label in tables: `vertical`, `planar 2x2`, ...
    pub fn label(&self) -> String {
        self.geometry.label()
    }
}
