//! `sim sweep`: the parameter studies of the paper's Section VI, one CSV and one SVG each.
//!
//! | study | paper figure | what changes | plotted |
//! |---|---|---|---|
//! | `sigma` | Fig. (WeKfangcha) | target spread σ (m), several layout seeds per value | mean energy, min-max band |
//! | `z-gamma-s` | Fig. (WeKfangcha1) | Z, for Γ_s ∈ {1, 3, 5} dB | energy, one line per Γ_s |
//! | `gamma-c` | Fig. (tongxinbianhua) | Γ_c (bit/s/Hz), for several Γ_s^total | energy, one line per Γ_s^total |
//! | `power` | Fig. (SCa), (SCc) | p_max ∈ {20, 15} W | per-slot radiated S&C power |
//! | `wave` | Fig. (WeV) | v_max^w ∈ {+3, −3} m/s | top views |
//! | `k` | Fig. (WeK_sum) | K ∈ {32, 56} | top views |
//!
//! Every study starts from one base scenario (`paper-default` unless `--scenario` says otherwise)
//! and changes one or two things per point; each point is planned with the proposed method
//! (`planner::plan`) and checked with `planner::verify`, whose recomputed energy is what the CSV
//! holds. A point whose scenario is invalid or whose planning fails is a row with its `error`
//! filled in, and the plot leaves it out. Points run in parallel; rows are sorted by point, and the
//! CSV holds no timings (those go to `<study>-timings.csv`), so the CSV does not depend on
//! `--jobs` or on which point finished first.
//!
//! The plotted values are computed from the rows alone ([`figure`]), both when the sweep plots
//! and when [`read_csv`] reads a CSV back, so a CSV re-plots to the same figure.
//!
//! The files by role: `study` (the study's definition: [`Study`], [`Values`], [`points`]),
//! `run` (its execution: [`plan_point`], [`sweep`]), `rows` (`<study>.csv`), `figure` (what a
//! study plots), `draw` (`<study>.svg`), `table` (the terminal table) and `error`.

mod draw;
mod error;
mod figure;
mod rows;
mod run;
mod study;
mod table;

pub use draw::draw_lines;
pub use error::SweepError;
pub use figure::{Figure, PlotPoint, Series, figure};
pub use rows::{HEADER, Row, csv_text, read_csv, rows_of_csv};
pub use run::{Outcome, StudyResult, SweepOptions, plan_point, run_point, sweep};
pub use study::{Point, Study, Values, points};
pub use table::table;
