//! The ten built-in scenarios load, have unique names, and each variant changes one thing.

use scenarios::{all_builtin, builtin, builtin_names};

#[test]
fn ten_builtin_scenarios_with_unique_names() {
    let all = all_builtin().unwrap();
    assert_eq!(all.len(), 10);
    let names: Vec<_> = all.iter().map(|d| d.scenario.name.as_str()).collect();
    assert_eq!(names, builtin_names());
    for d in &all {
        assert!(
            !d.scenario.description.is_empty(),
            "{} has no description",
            d.scenario.name
        );
    }
}

#[test]
fn paper_default_is_table_one_with_the_calibrated_beta() {
    let d = builtin("paper-default").unwrap().scenario;
    assert_eq!(d.targets.len(), 15);
    assert_eq!(d.obstacles.len(), 2);
    assert_eq!(d.params.beta_dbm, 11.79);
    assert_eq!(d.params.p_max, 20.0);
    assert_eq!(d.params.z_max, 8);
    assert_eq!(d.current, models::Current::Wave { vw_max: 1.0 });
    assert_eq!((d.start.x, d.end.y), (0.0, 300.0));
}

#[test]
fn each_variant_changes_one_thing() {
    let base = builtin("paper-default").unwrap().scenario;
    let get = |n: &str| builtin(n).unwrap().scenario;
    assert_eq!(get("wave3").current, models::Current::Wave { vw_max: 3.0 });
    assert_eq!(
        get("wave-3").current,
        models::Current::Wave { vw_max: -3.0 }
    );
    assert_eq!(get("k32").targets.len(), 32);
    assert_eq!(get("k56").targets.len(), 56);
    assert_eq!(get("gs1").params.gamma_s_db, 1.0);
    assert_eq!(get("gs5").params.gamma_s_db, 5.0);
    assert_eq!(get("pmax15").params.p_max, 15.0);
    assert_eq!(get("sigma50").targets, base.targets);
    let s30 = scenarios::layout::spread(&get("sigma30").targets);
    let s50 = scenarios::layout::spread(&base.targets);
    assert!(s30 < s50, "sigma30 spread {s30} vs default {s50}");
    for n in ["wave3", "wave-3", "gs1", "gs5", "pmax15"] {
        let v = get(n);
        assert_eq!(v.targets, base.targets, "{n} keeps the layout");
        assert_eq!(v.obstacles, base.obstacles, "{n} keeps the obstacles");
    }
}
