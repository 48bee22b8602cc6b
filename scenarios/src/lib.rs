//! Scenario files for the UAV-USV planner and simulator: a TOML format a user can write by hand
//! ([`file`](mod@file)), seeded target-layout generators ([`layout`]), the ten built-in
//! scenarios of the paper's Section VI ([`builtin()`]), the model's range that every scenario
//! must lie in ([`bounds`]), and errors that name the file, the field and what is allowed
//! ([`LoadError`]).

pub mod bounds;
pub mod builtin;
pub mod error;
pub mod file;
pub mod layout;
pub mod monte_carlo;

pub use builtin::{all_builtin, builtin, builtin_names};
pub use error::LoadError;
pub use file::{Definition, load_dir, load_file, load_str};
pub use layout::TargetLayout;
pub use monte_carlo::MonteCarloSpec;
