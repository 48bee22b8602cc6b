//! `sim findings`: every row that holds in the committed small table (`docs/findings-quick.json`,
//! written by `sim findings --quick --out <dir>`: the default layout, each sweep at its ends)
//! holds again, for each array. The direction is pinned, not the digits. The full table
//! (`docs/findings.json`, five and three layouts) takes minutes in release and is not re-run
//! here; its rows that hold on the means but not on the default layout alone are checked by the
//! last test. After a planner change, regenerate both tables (`docs/studies.md`, "Findings under
//! four arrays", has the commands) and these tests pin whatever holds then.

use sim::findings::{ArrayCase, Config, Finding, holding_rows, measure, table};
mod common;
use common::sim;

/// The rows that hold per array in the committed small table.
fn pinned(array: &str) -> Vec<Finding> {
    let json = include_str!("../../docs/findings-quick.json");
    let all = holding_rows(json).expect("docs/findings-quick.json reads");
    all.get(array)
        .cloned()
        .unwrap_or_else(|| panic!("docs/findings-quick.json has no column `{array}`"))
}

/// Measures the pinned rows of one array in the quick configuration and checks each holds.
fn reproduce(array: &str) {
    let rows = pinned(array);
    assert!(!rows.is_empty(), "{array}: nothing pinned");
    let mut config = Config::quick();
    config.arrays = vec![ArrayCase::by_name(array).unwrap()];
    config.findings = rows;
    let base = scenarios::builtin("paper-default").unwrap();
    let m = measure(&base, &config, 2, false).unwrap();
    let t = table(&m, "paper-default");
    let broken: Vec<String> = t
        .rows
        .iter()
        .filter(|r| !r.arrays[array].holds)
        .map(|r| format!("{}: {}", r.id, r.arrays[array].ours))
        .collect();
    assert!(
        broken.is_empty(),
        "{array}: rows of docs/findings-quick.json that no longer hold: {broken:?}"
    );
}

#[test]
fn the_vertical_arrays_findings_hold() {
    reproduce("vertical");
}

#[test]
fn the_horizontal_arrays_findings_hold() {
    reproduce("horizontal");
}

#[test]
fn the_planar_2x2_arrays_findings_hold() {
    reproduce("planar-2x2");
}

#[test]
fn the_planar_4x4_arrays_findings_hold() {
    reproduce("planar-4x4");
}

/// The rows that hold in the full table (`docs/findings.json`, on the means over five and three
/// layouts) but not in the small one, per array: measured again in the full configuration, for
/// those rows and that array only, they hold again.
#[test]
fn the_rows_that_hold_on_the_means_alone_hold_again() {
    let full =
        holding_rows(include_str!("../../docs/findings.json")).expect("docs/findings.json reads");
    let quick = holding_rows(include_str!("../../docs/findings-quick.json"))
        .expect("docs/findings-quick.json reads");
    let base = scenarios::builtin("paper-default").unwrap();
    let mut checked = 0;
    let mut broken = Vec::new();
    for (array, rows) in &full {
        let rows: Vec<Finding> = rows
            .iter()
            .filter(|r| !quick.get(array).is_some_and(|q| q.contains(r)))
            .copied()
            .collect();
        if rows.is_empty() {
            continue;
        }
        let mut config = Config::full();
        config.arrays = vec![ArrayCase::by_name(array).unwrap()];
        config.findings = rows;
        let m = measure(&base, &config, 2, false).unwrap();
        let t = table(&m, "paper-default");
        for r in &t.rows {
            checked += 1;
            if !r.arrays[array.as_str()].holds {
                broken.push(format!(
                    "{array} {}: {}",
                    r.id,
                    r.arrays[array.as_str()].ours
                ));
            }
        }
    }
    // Two such rows (planar 2x2 `proposed-cheapest` and `k-time`) at the findings runs of
    // 90ecd34 and c7525e6 (`docs/results.md`).
    assert!(
        checked >= 2,
        "only {checked} rows of the full table checked"
    );
    assert!(
        broken.is_empty(),
        "rows of docs/findings.json that no longer hold: {broken:?}"
    );
}

#[test]
fn an_unknown_array_is_exit_code_2() {
    let out = sim(&["findings", "--arrays", "vertical,round"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("round") && err.contains("planar-4x4"), "{err}");
}
