//! How the studies' CSV files (`runs.csv`, `timings.csv`, `<study>.csv`) are read and written:
//! through the `csv` crate, a serde struct per file whose field names are the columns (in both
//! directions: a reader finds a column by its name, wherever it is), and these cell formats.
//!
//! The files keep the bytes they have always had, so that a study written before resumes and
//! merges into the same files, and so that scripts reading them by position still work: numbers
//! in the file's fixed format (serde's own would be the shortest form), and the free-text
//! `error` cell always quoted, empty or not, with `"` written as `'` and newlines as spaces.
//! Every other cell is a number or a word of the program's own (a channel state, a mode, a
//! series label, a scenario name with `,` and `"` replaced), which never needs quoting; so the
//! writer writes cells as given ([`csv::QuoteStyle::Never`]) and the error cell quotes itself.
//! The reader is a standard CSV reader.

use serde::{Deserialize, Deserializer, Serializer};

/// A writer of one of the files: cells as the serializers below give them.
pub(crate) fn writer<W: std::io::Write>(w: W, header: bool) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .quote_style(csv::QuoteStyle::Never)
        .has_headers(header)
        .from_writer(w)
}

/// A reader of one of the files, whose first line names the columns.
pub(crate) fn reader(text: &str) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes())
}

/// The serialized rows of `rows` with the header (`header`) or without, as text.
pub(crate) fn to_text<T: serde::Serialize>(rows: &[T], header: bool) -> Result<String, String> {
    let mut w = writer(Vec::new(), header);
    for r in rows {
        w.serialize(r).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// The column names of a row type, as its header line gives them.
pub(crate) fn header_of<T: serde::Serialize>(example: &T) -> Result<Vec<String>, String> {
    let text = to_text(std::slice::from_ref(example), true)?;
    let line = text.lines().next().unwrap_or_default();
    Ok(line.split(',').map(String::from).collect())
}

/// The free-text cell: always quoted, `"` written as `'`, a newline as a space.
pub(crate) fn quoted<S: Serializer>(text: &str, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!(
        "\"{}\"",
        text.replace('"', "'").replace(['\n', '\r'], " ")
    ))
}

/// A number with six decimals (`NaN` for not-a-number).
pub(crate) fn fixed6<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{x:.6}"))
}

/// A number with three decimals.
pub(crate) fn fixed3<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{x:.3}"))
}

/// A number in the shortest exponent form that reads back exactly (`1e-4`).
pub(crate) fn exponent<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{x:e}"))
}

/// A number in the shortest form that reads back exactly; an empty cell for NaN ("not
/// applicable").
pub(crate) fn shortest_or_empty<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_nan() {
        s.serialize_str("")
    } else {
        s.serialize_str(&format!("{x}"))
    }
}

/// Reads a number cell: an empty cell is NaN; otherwise any form Rust reads (`NaN`, `1e-4`).
pub(crate) fn number<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let text = String::deserialize(d)?;
    if text.is_empty() {
        return Ok(f64::NAN);
    }
    text.parse()
        .map_err(|_| serde::de::Error::custom(format!("`{text}` is not a number")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Line {
        n: usize,
        #[serde(serialize_with = "fixed6", deserialize_with = "number")]
        x: f64,
        #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
        y: f64,
        #[serde(serialize_with = "exponent", deserialize_with = "number")]
        p: f64,
        #[serde(serialize_with = "quoted")]
        error: String,
    }

    #[test]
    fn cells_keep_their_format_and_read_back_by_name() {
        let rows = [
            Line {
                n: 1,
                x: 0.25,
                y: f64::NAN,
                p: 1e-4,
                error: String::new(),
            },
            Line {
                n: 2,
                x: f64::NAN,
                y: 0.1 + 0.2,
                p: 0.5,
                error: "P3 failed, \"badly\"\nat 3".into(),
            },
        ];
        let text = to_text(&rows, true).unwrap();
        assert_eq!(
            text,
            "n,x,y,p,error\n1,0.250000,,1e-4,\"\"\n2,NaN,0.30000000000000004,5e-1,\"P3 failed, 'badly' at 3\"\n"
        );
        // Columns by name: a file with its columns in another order reads the same.
        let shuffled = "error,p,y,x,n\n\"\",1e-4,,0.250000,1\n";
        let back: Vec<Line> = reader(shuffled)
            .deserialize()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(back[0].n, 1);
        assert_eq!(back[0].x, 0.25);
        assert!(back[0].y.is_nan());
        assert_eq!(back[0].p, 1e-4);
        let back: Vec<Line> = reader(&text)
            .deserialize()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(back[1].error, "P3 failed, 'badly' at 3");
        assert_eq!(back[1].y.to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(
            to_text(&back, true).unwrap(),
            text,
            "read and written again: the same bytes"
        );
        assert_eq!(header_of(&rows[0]).unwrap(), ["n", "x", "y", "p", "error"]);
    }
}
