//! The `[params]` array keys: `array = "planar"` with `antennas_x` and `antennas_y`, and the
//! one-line errors for every wrong combination.

use models::ArrayGeometry;
use scenarios::{LoadError, load_str};
use std::path::Path;

const BASE: &str = r#"
name = "mine"
start = [0.0, 0.0]
end = [300.0, 300.0]
[params]
beta_dbm = 11.79
[targets]
positions = [[50.0, 60.0], [120.0, 140.0]]
"#;

fn load(params: &str) -> Result<scenarios::Definition, LoadError> {
    let text = BASE.replace("beta_dbm = 11.79", &format!("beta_dbm = 11.79\n{params}"));
    load_str(&text, "array.toml", Path::new("."))
}

/// Expects an error of one line that names the file and mentions every needle.
fn rejects(params: &str, needles: &[&str]) {
    let err = load(params).expect_err("should be rejected").to_string();
    assert!(!err.contains('\n'), "not one line: {err}");
    assert!(err.starts_with("array.toml"), "no file name: {err}");
    for n in needles {
        assert!(err.contains(n), "{err:?} does not mention {n:?}");
    }
}

#[test]
fn a_planar_array_sets_the_antenna_count() {
    let def = load("array = \"planar\"\nantennas_x = 4\nantennas_y = 2").unwrap();
    let p = &def.scenario.params;
    assert_eq!(p.array, ArrayGeometry::Planar { x: 4, y: 2 });
    assert_eq!(p.antennas, 8);
    // Giving the product as `antennas` as well is allowed.
    let def = load("array = \"planar\"\nantennas_x = 2\nantennas_y = 2\nantennas = 4").unwrap();
    assert_eq!(
        def.scenario.params.array,
        ArrayGeometry::Planar { x: 2, y: 2 }
    );
    // The other arrays are unchanged, and the default is the paper's.
    assert_eq!(
        load("").unwrap().scenario.params.array,
        ArrayGeometry::Vertical
    );
    let def = load("array = \"horizontal\"\nantennas = 6").unwrap();
    assert_eq!(def.scenario.params.array, ArrayGeometry::Horizontal);
    assert_eq!(def.scenario.params.antennas, 6);
}

#[test]
fn a_planar_array_extends_a_builtin() {
    let text = "name = \"p\"\nextends = \"paper-default\"\n[params]\narray = \"planar\"\nantennas_x = 4\nantennas_y = 4\n";
    let def = load_str(text, "p.toml", Path::new(".")).unwrap();
    let p = &def.scenario.params;
    assert_eq!(p.array, ArrayGeometry::Planar { x: 4, y: 4 });
    assert_eq!(p.antennas, 16);
    assert_eq!(p.beta_dbm, 11.79, "the parent's calibration is kept");
    assert_eq!(def.scenario.targets.len(), 15);
}

#[test]
fn wrong_planar_keys_are_rejected_naming_the_field() {
    rejects(
        "array = \"planar\"\nantennas_x = 2",
        &["antennas_y", "missing", "planar"],
    );
    rejects(
        "array = \"planar\"\nantennas_y = 2",
        &["antennas_x", "missing"],
    );
    rejects(
        "array = \"planar\"\nantennas_x = 0\nantennas_y = 2",
        &["antennas_x = 0", "1..=64"],
    );
    rejects(
        "array = \"planar\"\nantennas_x = 2.5\nantennas_y = 2",
        &["antennas_x", "integer"],
    );
    rejects(
        "array = \"planar\"\nantennas_x = 2\nantennas_y = 3\nantennas = 4",
        &["antennas = 4", "2 * 3 = 6"],
    );
    // More than 64 elements in all: the antenna count's own range.
    rejects(
        "array = \"planar\"\nantennas_x = 16\nantennas_y = 16",
        &["antennas", "1..=64"],
    );
    rejects(
        "antennas_x = 2\nantennas_y = 2",
        &["antennas_x", "only used with array = \"planar\""],
    );
    rejects(
        "array = \"horizontal\"\nantennas_y = 2",
        &["antennas_y", "\"horizontal\""],
    );
    rejects("array = \"round\"", &["array", "round"]);
}
