//! The YAML reader of the whole project (sidecars here, scenarios in the `mrimp` package), kept
//! behind this one module so that it can be swapped.
//!
//! Everything else in the crate sees only [`from_str`] (serde deserialisation of one document),
//! [`YamlError`] (a rendered message with line, column and snippet) and `Located` (a value with
//! the position it was read from). The implementation is serde-saphyr.

use serde::{Deserialize, Deserializer};

use crate::error::TextPos;

/// A rendered YAML error: the message with line/column, followed by a source snippet.
#[derive(Debug, Clone)]
pub struct YamlError {
    pub message: String,
}

/// Deserialises one YAML document. `source` names the file in the snippet header.
pub fn from_str<T>(text: &str, source: &str) -> Result<T, YamlError>
where
    T: for<'de> Deserialize<'de>,
{
    serde_saphyr::from_str::<T>(text).map_err(|e| {
        let rendered = e.render_with_options(serde_saphyr::render_options! {
            source_name: Some(source),
        });
        // The renderer starts with a severity label; our error already says what it is.
        let message = rendered
            .strip_prefix("error: ")
            .map(str::to_owned)
            .unwrap_or(rendered);
        YamlError { message }
    })
}

/// A deserialised value with the position of the YAML node it came from (when the reader knows).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Located<T> {
    pub value: T,
    pub pos: Option<TextPos>,
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Located<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let spanned = serde_saphyr::Spanned::<T>::deserialize(deserializer)?;
        let loc = spanned.referenced;
        let pos = match (usize::try_from(loc.line()), usize::try_from(loc.column())) {
            (Ok(line), Ok(column)) if line > 0 => Some(TextPos { line, column }),
            _ => None,
        };
        Ok(Located {
            value: spanned.value,
            pos,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize)]
    struct Doc {
        a: Located<f64>,
    }

    #[test]
    fn located_values_carry_their_position() {
        let doc: Result<Doc, _> = from_str("# c\na:   2.5\n", "x.yaml");
        let doc = doc.map_err(|e| e.message);
        assert_eq!(
            doc.map(|d| (d.a.value, d.a.pos)),
            Ok((2.5, Some(TextPos { line: 2, column: 6 })))
        );
    }

    #[test]
    fn errors_carry_line_column_and_the_source_name() {
        let err = from_str::<Doc>("a: [1\n", "dir/x.yaml")
            .err()
            .map(|e| e.message);
        let msg = err.unwrap_or_default();
        assert!(msg.contains("line 1"), "{msg}");
        assert!(msg.contains("dir/x.yaml"), "{msg}");
        assert!(!msg.starts_with("error: "), "{msg}");
    }
}
