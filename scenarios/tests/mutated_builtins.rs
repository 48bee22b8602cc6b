//! Mutated built-in files: loading returns (a `Definition` or an error), never panics, and every
//! error is one non-empty line.
//!
//! Each case takes one built-in file and applies one to four mutations: drop, duplicate or swap
//! lines; put a weird value (NaN, infinities, 1e308, -0, 5e-324, huge and negative integers) or a
//! value of the wrong type (string, boolean, array, table, date) in place of a value, of a number
//! inside an array, or as a known key of a table; truncate; insert, overwrite or delete bytes
//! (which may leave invalid UTF-8: read back lossily, as text). The cases are the same on every
//! run (a fixed seed; `PROPTEST_RNG_SEED` and `PROPTEST_CASES` choose others), and the run
//! checks that the mutants reach every stage of loading: TOML errors, serde errors, range
//! errors, and files that still load.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use scenarios::LoadError;
use std::path::Path;

/// Cases of one run: 1.6 s in the dev profile on a 2-core machine with a build running beside it
/// (load average 7); at most 15 s for 30 000 cases there, the worst measured.
const CASES: u32 = 20_000;

/// The built-in files, as the loader sees them.
fn files() -> Vec<(&'static str, &'static str)> {
    scenarios::builtin_names()
        .into_iter()
        .map(|n| {
            (
                n,
                scenarios::builtin::builtin_text(n).expect("a built-in's text"),
            )
        })
        .collect()
}

/// Values at the edges of TOML's numbers and of the model's ranges, and of the wrong type.
const WEIRD: &[&str] = &[
    "nan",
    "-nan",
    "+nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "5e-324",
    "-0.0",
    "-0",
    "0",
    "0.0",
    "1",
    "-1",
    "64",
    "65",
    "10000.0",
    "10001",
    "1e12",
    "1e-12",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "0x7fffffffffffffff",
    "1_000_000",
    "\"text\"",
    "\"\"",
    "\"planar\"",
    "\"horizontal\"",
    "\"k32.toml\"",
    "true",
    "[]",
    "[1.0]",
    "[1.0, 2.0, 3.0]",
    "[nan, inf]",
    "[1e308, -1e308]",
    "[[0.0, 0.0]]",
    "[\"a\", \"b\"]",
    "{}",
    "{ x = 2, y = 2 }",
    "{ planar = { x = 9223372036854775807, y = 2 } }",
    "1979-05-27",
    "1979-05-27T07:32:00Z",
    "'literal'",
];

/// The format's tables and their keys (`""`: the top level).
const KEYS: &[(&str, &[&str])] = &[
    ("", &["name", "description", "extends", "start", "end"]),
    (
        "params",
        &[
            "altitude",
            "antennas",
            "array",
            "antennas_x",
            "antennas_y",
            "slot",
            "scan_rounds",
            "pulse",
            "beta_dbm",
            "noise_sense_dbm",
            "v_uav_max",
            "v_usv_max",
            "p_sense",
            "p_max",
            "epsilon",
            "gamma_s_total_db",
            "gamma_s_db",
            "gamma_c",
            "z_max",
            "obstacle_radius",
            "u_tip",
        ],
    ),
    ("current", &["kind", "vw_max"]),
    (
        "targets",
        &[
            "kind",
            "positions",
            "count",
            "center",
            "sigma",
            "min",
            "max",
            "seed",
        ],
    ),
    (
        "truth",
        &[
            "scale",
            "shift",
            "gust_amplitude",
            "gust_period",
            "noise",
            "seed",
            "fading",
            "rician_k_db",
            "fading_correlation",
            "coherence_time",
            "channel_state",
            "csi_nmse_db",
            "outage_probability",
        ],
    ),
    (
        "monte_carlo",
        &[
            "current_scale_error",
            "position_noise",
            "rician_k_db",
            "fading_correlation",
            "coherence_time",
            "outage_probability",
            "thrust_fraction_min",
        ],
    ),
    (
        "planner",
        &[
            "probed_hover_lengths",
            "hover_power_headroom",
            "hover_link_reserve_db",
        ],
    ),
];

#[derive(Debug, Clone)]
enum Mutation {
    DropLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    /// The value of a `key = value` line.
    ReplaceValue(usize, usize),
    /// One number of a line (inside an array too).
    ReplaceNumber(usize, usize, usize),
    /// `key = value` for a known key, under its table's header (added when absent).
    SetKey(usize, usize, usize),
    Truncate(usize),
    InsertBytes(usize, Vec<u8>),
    OverwriteBytes(usize, Vec<u8>),
    DeleteBytes(usize, u8),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let bytes = prop::collection::vec(any::<u8>(), 1..8);
    prop_oneof![
        1 => any::<usize>().prop_map(Mutation::DropLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(l, w)| Mutation::ReplaceValue(l, w)),
        1 => (any::<usize>(), any::<usize>(), any::<usize>())
            .prop_map(|(l, n, w)| Mutation::ReplaceNumber(l, n, w)),
        // Twice as likely: the deepest checks are reached through known keys.
        2 => (any::<usize>(), any::<usize>(), any::<usize>())
            .prop_map(|(t, k, w)| Mutation::SetKey(t, k, w)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        1 => (any::<usize>(), bytes.clone()).prop_map(|(at, b)| Mutation::InsertBytes(at, b)),
        1 => (any::<usize>(), bytes).prop_map(|(at, b)| Mutation::OverwriteBytes(at, b)),
        1 => (any::<usize>(), 1..16u8).prop_map(|(at, n)| Mutation::DeleteBytes(at, n)),
    ]
}

/// Byte ranges of the numbers of `line`: from a digit (or a sign before one) that does not end a
/// word, on over letters, digits, `.`, `_`, `+` and `-`.
fn numbers(line: &str) -> Vec<(usize, usize)> {
    let b = line.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'_') {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_alphanumeric() || b"._+-".contains(&b[j])) {
                j += 1;
            }
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut text = text.to_string();
    for m in mutations {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let n = lines.len().max(1);
        let mut bytes = text.clone().into_bytes();
        let at = |i: &usize, len: usize| i % (len + 1);
        match m {
            Mutation::DropLine(i) if !lines.is_empty() => {
                lines.remove(i % n);
            }
            Mutation::DuplicateLine(i) if !lines.is_empty() => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Mutation::SwapLines(a, b) if !lines.is_empty() => lines.swap(a % n, b % n),
            Mutation::ReplaceValue(l, w) if !lines.is_empty() => {
                let line = &mut lines[l % n];
                if let Some(eq) = line.find('=') {
                    *line = format!("{}= {}", &line[..eq], WEIRD[w % WEIRD.len()]);
                }
            }
            Mutation::ReplaceNumber(l, k, w) if !lines.is_empty() => {
                let line = &mut lines[l % n];
                let found = numbers(line);
                if !found.is_empty() {
                    let (s, e) = found[k % found.len()];
                    line.replace_range(s..e, WEIRD[w % WEIRD.len()]);
                }
            }
            Mutation::SetKey(t, k, w) => {
                let (table, keys) = KEYS[t % KEYS.len()];
                let set = format!("{} = {}", keys[k % keys.len()], WEIRD[w % WEIRD.len()]);
                let header = format!("[{table}]");
                if table.is_empty() {
                    lines.insert(0, set);
                } else if let Some(h) = lines.iter().position(|l| l.trim() == header) {
                    lines.insert(h + 1, set);
                } else {
                    lines.push(header);
                    lines.push(set);
                }
            }
            Mutation::Truncate(i) => bytes.truncate(at(i, bytes.len())),
            Mutation::InsertBytes(i, b) => {
                let p = at(i, bytes.len());
                bytes.splice(p..p, b.iter().copied());
            }
            Mutation::OverwriteBytes(i, b) => {
                let p = at(i, bytes.len());
                let e = (p + b.len()).min(bytes.len());
                bytes.splice(p..e, b.iter().copied());
            }
            Mutation::DeleteBytes(i, k) => {
                let p = at(i, bytes.len());
                let e = (p + *k as usize).min(bytes.len());
                bytes.drain(p..e);
            }
            // A line mutation of an empty file.
            _ => {}
        }
        text = match m {
            Mutation::Truncate(_)
            | Mutation::InsertBytes(..)
            | Mutation::OverwriteBytes(..)
            | Mutation::DeleteBytes(..) => String::from_utf8_lossy(&bytes).into_owned(),
            _ => lines.join("\n") + "\n",
        };
    }
    text
}

/// Where each case ended.
#[derive(Debug, Default)]
struct Outcomes {
    loaded: usize,
    parse: usize,
    invalid: usize,
    other: usize,
}

#[test]
fn mutated_builtin_files_load_or_give_a_one_line_error_and_never_panic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let fixed = std::env::var_os("PROPTEST_RNG_SEED").is_none();
    let config = Config {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|c| c.parse().ok())
            .unwrap_or(CASES),
        rng_seed: if fixed {
            RngSeed::Fixed(36)
        } else {
            Config::default().rng_seed
        },
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let outcomes = std::cell::RefCell::new(Outcomes::default());
    let files = files();
    let strategy = (
        0..files.len(),
        prop::collection::vec(mutation(), 1..=4usize),
    );
    let t0 = std::time::Instant::now();
    let result = runner.run(&strategy, |(file, mutations)| {
        let (name, original) = files[file];
        let text = apply(original, &mutations);
        let loaded = std::panic::catch_unwind(|| scenarios::load_str(&text, "mutant.toml", &dir))
            .map_err(|_| {
            TestCaseError::fail(format!("load panicked on this mutant of {name}:\n{text}"))
        })?;
        let mut o = outcomes.borrow_mut();
        let message = match &loaded {
            Ok(def) => {
                o.loaded += 1;
                prop_assert!(
                    scenarios::bounds::check(&def.scenario).is_ok(),
                    "loaded out of range:\n{text}"
                );
                return Ok(());
            }
            Err(LoadError::Parse { message, .. }) => {
                o.parse += 1;
                message.clone()
            }
            Err(LoadError::Invalid { message, .. }) => {
                o.invalid += 1;
                message.clone()
            }
            Err(e) => {
                o.other += 1;
                e.to_string()
            }
        };
        let full = loaded.unwrap_err().to_string();
        prop_assert!(
            !message.trim().is_empty() && !full.contains('\n'),
            "error {full:?} is empty or not one line, for this mutant of {name}:\n{text}"
        );
        Ok(())
    });
    let o = outcomes.into_inner();
    eprintln!(
        "{} cases in {:.1} s: {o:?}",
        runner_cases(&o),
        t0.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    // The mutants reach every stage of loading (with the fixed seed; other seeds may differ a
    // little, but not to nothing).
    let total = runner_cases(&o);
    for (stage, n) in [
        ("loaded", o.loaded),
        ("TOML or serde errors", o.parse),
        ("range errors", o.invalid),
    ] {
        assert!(
            n * 50 >= total,
            "only {n} of {total} mutants ended as {stage}: {o:?}"
        );
    }
}

fn runner_cases(o: &Outcomes) -> usize {
    o.loaded + o.parse + o.invalid + o.other
}

#[test]
fn the_mutations_do_what_they_say() {
    let text = "a = 1\nb = [2.0, -3e2]\n[params]\nc = 4\n";
    let w = |s: &str| WEIRD.iter().position(|x| *x == s).unwrap();
    assert_eq!(
        apply(text, &[Mutation::DropLine(0)]),
        "b = [2.0, -3e2]\n[params]\nc = 4\n"
    );
    assert_eq!(
        apply(text, &[Mutation::SwapLines(0, 3)]),
        "c = 4\nb = [2.0, -3e2]\n[params]\na = 1\n"
    );
    assert_eq!(
        apply(text, &[Mutation::ReplaceValue(0, w("nan"))]),
        "a = nan\nb = [2.0, -3e2]\n[params]\nc = 4\n"
    );
    assert_eq!(numbers("b = [2.0, -3e2] x1"), vec![(5, 8), (10, 14)]);
    assert_eq!(
        apply(text, &[Mutation::ReplaceNumber(1, 1, w("-0"))]),
        "a = 1\nb = [2.0, -0]\n[params]\nc = 4\n"
    );
    let set = |table: &str, key: &str, value: &str| {
        let t = KEYS.iter().position(|(n, _)| *n == table).unwrap();
        let k = KEYS[t].1.iter().position(|n| *n == key).unwrap();
        apply(text, &[Mutation::SetKey(t, k, w(value))])
    };
    assert_eq!(
        set("params", "slot", "inf"),
        "a = 1\nb = [2.0, -3e2]\n[params]\nslot = inf\nc = 4\n"
    );
    assert_eq!(
        set("planner", "hover_power_headroom", "true"),
        "a = 1\nb = [2.0, -3e2]\n[params]\nc = 4\n[planner]\nhover_power_headroom = true\n"
    );
    assert_eq!(apply(text, &[Mutation::Truncate(3)]), "a =");
    assert_eq!(
        apply("ab", &[Mutation::InsertBytes(1, vec![0xff])]),
        "a\u{fffd}b"
    );
    assert_eq!(apply("abcd", &[Mutation::DeleteBytes(1, 2)]), "ad");
}
