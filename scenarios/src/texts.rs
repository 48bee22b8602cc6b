//! The built-in scenarios' file texts: the files under `scenarios/data/`, compiled into the
//! crate. What `extends = "<name>"` and the built-in loader read.

/// `(name, file contents)` of every built-in scenario, in listing order.
const BUILTIN: &[(&str, &str)] = &[
    ("paper-default", include_str!("../data/paper-default.toml")),
    ("wave3", include_str!("../data/wave3.toml")),
    ("wave-3", include_str!("../data/wave-3.toml")),
    ("k32", include_str!("../data/k32.toml")),
    ("k56", include_str!("../data/k56.toml")),
    ("sigma30", include_str!("../data/sigma30.toml")),
    ("sigma50", include_str!("../data/sigma50.toml")),
    ("gs1", include_str!("../data/gs1.toml")),
    ("gs5", include_str!("../data/gs5.toml")),
    ("pmax15", include_str!("../data/pmax15.toml")),
];

/// Names of the built-in scenarios, in listing order.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// The file text of a built-in scenario.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}
