//! The README's scenario key table against the keys the loader accepts.
//!
//! The keys come from the loader's own types, not from a list kept by hand: [`trace`] runs the
//! derived `Deserialize` of [`RawScenario`] against a deserializer that answers every request
//! with a placeholder and writes down each struct field and enum variant it is asked for. A
//! field added to `RawScenario`, `models::Params`, `models::Truth`, `models::PlannerChoices`,
//! [`crate::MonteCarloSpec`] or a new table is found without touching this test, and the test
//! fails until the README's table (between the `scenario-keys` markers) has a row for it.
//!
//! Three more checks keep the table honest: every row names a key the loader accepts; the row
//! of an enum-valued key names each of its values; and where the code has a default (the
//! `Default` of the tables that have one), the row's default cell is that value as TOML writes
//! it, so a changed default fails here too.

use super::RawScenario;
use serde::Deserialize;
use serde::de::value::{Error, StrDeserializer};
use serde::de::{
    self, DeserializeSeed, Deserializer, EnumAccess, IntoDeserializer, MapAccess, SeqAccess,
    VariantAccess, Visitor,
};
use std::cell::RefCell;
use std::collections::BTreeMap;

/// Keys the loader reads before deserializing (`planar_array` rewrites them into
/// `params.array = { planar = { x, y } }`), so no type of the file format names them.
const REWRITTEN_KEYS: [&str; 2] = ["params.antennas_x", "params.antennas_y"];

/// Values of the fields that deserialize through `deserialize_any` (internally tagged enums),
/// which a trace cannot answer: one TOML sample per variant, written by the type's own
/// `Serialize`. The first sample answers the trace; the keys of all are the table's keys, and
/// the values of their `kind` are the key's allowed values.
fn samples() -> BTreeMap<&'static str, Vec<toml::Value>> {
    let value = |c: models::Current| toml::Value::try_from(c).expect("Current serializes");
    BTreeMap::from([(
        "current",
        vec![
            value(models::Current::Wave { vw_max: 1.0 }),
            value(models::Current::None),
        ],
    )])
}

/// The tables whose defaults the code defines: the README's default cell must be this value.
fn defaults() -> BTreeMap<String, String> {
    let tables = [
        ("params", toml::Value::try_from(models::Params::default())),
        ("truth", toml::Value::try_from(models::Truth::default())),
        (
            "planner",
            toml::Value::try_from(models::PlannerChoices::default()),
        ),
        (
            "monte_carlo",
            toml::Value::try_from(crate::MonteCarloSpec::default()),
        ),
    ];
    /// Each leaf of `t` under `path` (a sub-table such as `planner.search` is not a key).
    fn leaves(path: &str, t: toml::Table, out: &mut BTreeMap<String, String>) {
        for (key, v) in t {
            match v {
                toml::Value::Table(sub) => leaves(&format!("{path}.{key}"), sub, out),
                v => {
                    out.insert(format!("{path}.{key}"), format!("`{v}`"));
                }
            }
        }
    }
    let mut out = BTreeMap::new();
    for (table, value) in tables {
        let toml::Value::Table(t) = value.expect("defaults serialize") else {
            panic!("{table}: the default does not serialize to a table");
        };
        leaves(table, t, &mut out);
    }
    out
}

/// What the trace found: each key's path (`params.altitude`, `obstacles.center`), with the
/// values it allows when it is an enum (empty otherwise).
type Schema = BTreeMap<String, Vec<String>>;

struct Tracer<'a> {
    path: String,
    schema: &'a RefCell<Schema>,
    samples: &'a BTreeMap<&'static str, Vec<toml::Value>>,
}

impl<'a> Tracer<'a> {
    fn child(&self, field: &str) -> Tracer<'a> {
        let path = if self.path.is_empty() {
            field.to_string()
        } else {
            format!("{}.{field}", self.path)
        };
        self.schema.borrow_mut().entry(path.clone()).or_default();
        Tracer {
            path,
            schema: self.schema,
            samples: self.samples,
        }
    }

    fn same(&self) -> Tracer<'a> {
        Tracer {
            path: self.path.clone(),
            schema: self.schema,
            samples: self.samples,
        }
    }
}

/// A sequence of `len` traced elements (one for a `Vec`, the length of a tuple or array).
struct Seq<'a> {
    left: usize,
    element: Tracer<'a>,
}

impl<'de> SeqAccess<'de> for Seq<'_> {
    type Error = Error;
    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, Error> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(self.element.same()).map(Some)
    }
}

/// A struct's fields as a map: each field name, then a tracer one level down.
struct Fields<'a> {
    fields: &'static [&'static str],
    next: usize,
    parent: Tracer<'a>,
}

impl<'de> MapAccess<'de> for Fields<'_> {
    type Error = Error;
    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Error> {
        match self.fields.get(self.next) {
            None => Ok(None),
            Some(field) => {
                let key: StrDeserializer<'_, Error> = field.into_deserializer();
                seed.deserialize(key).map(Some)
            }
        }
    }
    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, Error> {
        let field = self.fields[self.next];
        self.next += 1;
        seed.deserialize(self.parent.child(field))
    }
}

/// An empty map (a map-typed field: its keys are the user's, not the format's).
struct NoEntries;

impl<'de> MapAccess<'de> for NoEntries {
    type Error = Error;
    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, _: K) -> Result<Option<K::Value>, Error> {
        Ok(None)
    }
    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, _: V) -> Result<V::Value, Error> {
        Err(de::Error::custom("no entries"))
    }
}

/// An enum answered with its first variant.
struct FirstVariant<'a> {
    variant: &'static str,
    tracer: Tracer<'a>,
}

impl<'de, 'a> EnumAccess<'de> for FirstVariant<'a> {
    type Error = Error;
    type Variant = Tracer<'a>;
    fn variant_seed<V: DeserializeSeed<'de>>(
        self,
        seed: V,
    ) -> Result<(V::Value, Tracer<'a>), Error> {
        let name: StrDeserializer<'_, Error> = self.variant.into_deserializer();
        Ok((seed.deserialize(name)?, self.tracer))
    }
}

impl<'de> VariantAccess<'de> for Tracer<'_> {
    type Error = Error;
    fn unit_variant(self) -> Result<(), Error> {
        Ok(())
    }
    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value, Error> {
        seed.deserialize(self)
    }
    fn tuple_variant<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_seq(Seq {
            left: len,
            element: self,
        })
    }
    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Error> {
        self.deserialize_struct("", fields, visitor)
    }
}

impl<'de> Deserializer<'de> for Tracer<'_> {
    type Error = Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        let Some(samples) = self.samples.get(self.path.as_str()) else {
            return Err(de::Error::custom(format!(
                "`{}` deserializes through deserialize_any (an internally tagged or untagged \
                 enum?): add TOML samples of it to samples() in scenarios/src/file/keys.rs",
                self.path
            )));
        };
        let mut kinds = Vec::new();
        for sample in samples {
            if let toml::Value::Table(t) = sample {
                for (key, value) in t {
                    self.child(key);
                    if key == "kind"
                        && let toml::Value::String(kind) = value
                    {
                        kinds.push(kind.clone());
                    }
                }
            }
        }
        if !kinds.is_empty() {
            self.child("kind");
            self.schema
                .borrow_mut()
                .insert(format!("{}.kind", self.path), kinds);
        }
        samples[0]
            .clone()
            .deserialize_any(visitor)
            .map_err(de::Error::custom)
    }
    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_bool(false)
    }
    fn deserialize_i8<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_i64(1)
    }
    fn deserialize_i16<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_i64(1)
    }
    fn deserialize_i32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_i64(1)
    }
    fn deserialize_i64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_i64(1)
    }
    fn deserialize_u8<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_u64(1)
    }
    fn deserialize_u16<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_u64(1)
    }
    fn deserialize_u32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_u64(1)
    }
    fn deserialize_u64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_u64(1)
    }
    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_f64(1.0)
    }
    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_f64(1.0)
    }
    fn deserialize_char<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_char('x')
    }
    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_str("x")
    }
    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_str("x")
    }
    fn deserialize_bytes<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_bytes(b"x")
    }
    fn deserialize_byte_buf<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_bytes(b"x")
    }
    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_some(self)
    }
    fn deserialize_unit<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_unit()
    }
    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, Error> {
        visitor.visit_unit()
    }
    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, Error> {
        visitor.visit_newtype_struct(self)
    }
    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_seq(Seq {
            left: 1,
            element: self,
        })
    }
    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_seq(Seq {
            left: len,
            element: self,
        })
    }
    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, Error> {
        self.deserialize_tuple(len, visitor)
    }
    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_map(NoEntries)
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Error> {
        for field in fields {
            self.child(field);
        }
        visitor.visit_map(Fields {
            fields,
            next: 0,
            parent: self,
        })
    }
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Error> {
        self.schema.borrow_mut().insert(
            self.path.clone(),
            variants.iter().map(|v| v.to_string()).collect(),
        );
        visitor.visit_enum(FirstVariant {
            variant: variants[0],
            tracer: self,
        })
    }
    fn deserialize_identifier<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_str("x")
    }
    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_unit()
    }
}

/// Every key a scenario file may set, with its enum values: the leaves of the traced
/// [`RawScenario`] (a table such as `params` is not itself a key), plus [`REWRITTEN_KEYS`].
fn trace() -> Schema {
    let schema = RefCell::new(Schema::new());
    let samples = samples();
    RawScenario::deserialize(Tracer {
        path: String::new(),
        schema: &schema,
        samples: &samples,
    })
    .expect("the trace answers every request of the scenario format");
    let all = schema.into_inner();
    let mut leaves: Schema = all
        .iter()
        .filter(|(key, _)| {
            let prefix = format!("{key}.");
            !all.keys().any(|other| other.starts_with(&prefix))
        })
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    for key in REWRITTEN_KEYS {
        leaves.insert(key.to_string(), Vec::new());
    }
    leaves
}

/// The README's key table: each row's key (the first cell, in backticks) and its cells.
fn readme_table() -> BTreeMap<String, Vec<String>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md");
    let text = std::fs::read_to_string(path).expect("README.md is readable");
    let begin = text
        .find("<!-- scenario-keys:begin -->")
        .expect("README.md has a <!-- scenario-keys:begin --> marker");
    let end = text
        .find("<!-- scenario-keys:end -->")
        .expect("README.md has a <!-- scenario-keys:end --> marker");
    let mut rows = BTreeMap::new();
    for line in text[begin..end].lines() {
        // `\|` is a literal bar inside a cell (as in `\|vw_max\|`).
        let cells: Vec<String> = line
            .trim()
            .replace("\\|", "\u{0}")
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().replace('\u{0}', "|"))
            .collect();
        let Some(key) = cells
            .first()
            .and_then(|c| c.strip_prefix('`'))
            .and_then(|c| c.strip_suffix('`'))
        else {
            continue;
        };
        let previous = rows.insert(key.to_string(), cells.clone());
        assert!(previous.is_none(), "README.md: two rows for `{key}`");
    }
    rows
}

#[test]
fn the_trace_finds_the_format_s_keys() {
    let schema = trace();
    for key in [
        "name",
        "start",
        "params.altitude",
        "params.array",
        "current.kind",
        "current.vw_max",
        "targets.sigma",
        "obstacles.radius",
        "truth.channel_state",
        "planner.probed_hover_lengths",
        "planner.search.screen_margin",
        "planner.replanner.relaxed_outages",
        "monte_carlo.thrust_fraction_min",
    ] {
        assert!(schema.contains_key(key), "{key} not traced: {schema:?}");
    }
    assert!(!schema.contains_key("params"), "a table is not a key");
    assert!(
        !schema.contains_key("planner.search"),
        "a sub-table is not a key"
    );
    assert_eq!(schema["params.array"], ["vertical", "horizontal", "planar"]);
    assert_eq!(schema["current.kind"], ["wave", "none"]);
}

#[test]
fn every_scenario_key_has_a_row_in_the_readme_s_key_table() {
    let schema = trace();
    let defaults = defaults();
    let rows = readme_table();
    let mut problems = Vec::new();
    for (key, values) in &schema {
        let Some(cells) = rows.get(key) else {
            let default = defaults.get(key).map_or("", String::as_str);
            problems.push(format!(
                "`{key}` is a scenario key but has no row in README.md's key table; add \
                 | `{key}` | unit | {default} | range | what it does |"
            ));
            continue;
        };
        let row = cells.join(" | ");
        for value in values {
            if !row.contains(value.as_str()) {
                problems.push(format!(
                    "`{key}`: its row does not name the value `{value}`"
                ));
            }
        }
        if let Some(default) = defaults.get(key)
            && cells.get(2) != Some(default)
        {
            problems.push(format!(
                "`{key}`: the default cell is {:?}, the code's default is {default}",
                cells.get(2).map_or("", String::as_str)
            ));
        }
    }
    for key in rows.keys() {
        if !schema.contains_key(key) {
            problems.push(format!(
                "README.md's key table has a row for `{key}`, which no scenario file may set"
            ));
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}
