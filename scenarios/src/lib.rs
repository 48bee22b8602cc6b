//! Scenario files for the UAV-USV planner and simulator: a TOML format a user can write by hand
//! ([`file`](mod@file)), seeded target-layout generators ([`layout`]), the ten built-in
//! scenarios of the paper's Section VI ([`builtin()`]), the model's range that every scenario
//! must lie in ([`bounds`]), and errors that name the file, the field and what is allowed
//! ([`LoadError`]).
//!
//! # Example
//!
//! A built-in, and a file's text that extends it; a value out of range is an error that names
//! the key:
//!
//! ```
//! use std::path::Path;
//!
//! let base = scenarios::builtin("paper-default")?;
//! assert_eq!(base.scenario.targets.len(), 15);
//!
//! let text = "name = \"strong-current\"\nextends = \"paper-default\"\n\
//!             [current]\nkind = \"wave\"\nvw_max = 3.0\n";
//! let def = scenarios::load_str(text, "strong-current.toml", Path::new("."))?;
//! assert_eq!(def.scenario.name, "strong-current");
//! assert_eq!(def.scenario.targets, base.scenario.targets);
//!
//! let bad = "name = \"bad\"\nextends = \"paper-default\"\n[params]\np_max = -1.0\n";
//! let err = scenarios::load_str(bad, "bad.toml", Path::new(".")).unwrap_err();
//! assert!(err.to_string().contains("p_max"), "{err}");
//! # Ok::<(), scenarios::LoadError>(())
//! ```

pub mod bounds;
pub mod builtin;
pub mod error;
pub mod file;
pub mod layout;
pub mod monte_carlo;
mod texts;

pub use builtin::{all_builtin, builtin, builtin_names};
pub use error::LoadError;
pub use file::{Definition, load_dir, load_file, load_str};
pub use layout::TargetLayout;
pub use monte_carlo::{FaultKind, FaultRanges, MonteCarloSpec};
