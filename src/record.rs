//! The recorded time series of a run: named columns with units, row-major, filled without
//! reallocation during the run (capacity reserved up front).

/// Time series table. Row r, column c is `data[r * columns.len() + c]`.
#[derive(Clone, Debug, Default)]
pub struct Record {
    pub columns: Vec<String>,
    pub units: Vec<String>,
    pub data: Vec<f64>,
}

impl Record {
    pub fn new(columns: Vec<(String, String)>, rows_capacity: usize) -> Self {
        let width = columns.len();
        let (columns, units) = columns.into_iter().unzip();
        Self {
            columns,
            units,
            data: Vec::with_capacity(width * rows_capacity),
        }
    }

    pub fn width(&self) -> usize {
        self.columns.len()
    }

    pub fn rows(&self) -> usize {
        self.data.len().checked_div(self.width()).unwrap_or(0)
    }

    /// Index of a column by name.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The values of one column (allocates; for plots and summaries, not the hot loop).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.column_index(name)?;
        let w = self.width();
        Some(self.data.iter().skip(c).step_by(w).copied().collect())
    }

    /// Columns whose names start with `prefix[` (a vector signal), in index order.
    pub fn vector_columns(&self, prefix: &str) -> Vec<String> {
        let head = format!("{prefix}[");
        self.columns
            .iter()
            .filter(|c| c.starts_with(&head))
            .cloned()
            .collect()
    }

    /// Writes the table as CSV with a header `name [unit]`.
    pub fn write_csv(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        self.write_csv_where(out, |_| true)
    }

    /// Writes the columns whose names pass `keep`, in their order, as CSV with a header
    /// `name [unit]`.
    pub fn write_csv_where(
        &self,
        out: &mut impl std::io::Write,
        keep: impl Fn(&str) -> bool,
    ) -> std::io::Result<()> {
        let kept: Vec<usize> = (0..self.width())
            .filter(|&c| keep(&self.columns[c]))
            .collect();
        let header: Vec<String> = kept
            .iter()
            .map(|&c| (&self.columns[c], &self.units[c]))
            .map(|(c, u)| {
                if u.is_empty() {
                    c.clone()
                } else {
                    format!("{c} [{u}]")
                }
            })
            .collect();
        writeln!(out, "{}", header.join(","))?;
        let w = self.width();
        let mut buf = zmij::Buffer::new();
        // One row is assembled in `line` and handed to `out` in one call: a `write_all` per
        // number and per comma cost about as much again as the formatting itself.
        // A fixed-length row with a write position: each number then costs one copy, without
        // the capacity test and growth path of `Vec::extend_from_slice`.
        let mut line = vec![0u8; kept.len() * (MAX_NUMBER_LEN + 1) + 1];
        for row in self.data.chunks(w.max(1)) {
            let mut end = 0;
            for &c in &kept {
                let text = number_text(&mut buf, row[c]).as_bytes();
                line[end..end + text.len()].copy_from_slice(text);
                line[end + text.len()] = b',';
                end += text.len() + 1;
            }
            // the last comma becomes the line's end (an empty selection writes an empty line)
            if end == 0 {
                end = 1;
            }
            line[end - 1] = b'\n';
            out.write_all(&line[..end])?;
        }
        Ok(())
    }
}

/// Longest text [`number_text`] writes: a sign, 17 significant digits, a point and an
/// exponent `e-308` fit in 24 bytes.
const MAX_NUMBER_LEN: usize = 24;

/// The CSV text of one value: the shortest text that reads back as the same `f64` (zmij), and
/// `NaN`, `inf`, `-inf` as `f64`'s `Display` writes them.
#[inline]
fn number_text(buf: &mut zmij::Buffer, v: f64) -> &str {
    if v.is_finite() {
        buf.format_finite(v)
    } else if v.is_nan() {
        "NaN"
    } else if v > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

/// Whether `name` is one fuzzy parameter ψ̂_i,l (`psi_<i>[<l>]`), written to
/// `timeseries.csv` only with the scenario's `record_fuzzy_rules`.
pub fn is_fuzzy_rule_column(name: &str) -> bool {
    name.strip_prefix("psi_")
        .and_then(|rest| rest.split_once('['))
        .is_some_and(|(joint, _)| !joint.is_empty() && joint.bytes().all(|b| b.is_ascii_digit()))
}

/// The `timeseries.csv` column filter of a scenario.
pub fn csv_column_filter(record_fuzzy_rules: bool) -> impl Fn(&str) -> bool {
    move |name| record_fuzzy_rules || !is_fuzzy_rule_column(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The non-finite texts are those of `f64`'s `Display`, the finite ones zmij's shortest
    /// round trip.
    #[test]
    fn number_texts_match_display_and_round_trip() {
        let mut buf = zmij::Buffer::new();
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(number_text(&mut buf, v), v.to_string());
        }
        for v in [
            0.0,
            -0.0,
            1.3,
            -40.0,
            3.564023485582877e-7,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            let text = number_text(&mut buf, v).to_string();
            assert!(text.len() <= MAX_NUMBER_LEN, "{text}");
            assert_eq!(
                text.parse::<f64>().map(f64::to_bits),
                Ok(v.to_bits()),
                "{text}"
            );
        }
        assert_eq!(number_text(&mut buf, -0.0), "-0.0");
        assert_eq!(number_text(&mut buf, 40.0), "40.0");
    }

    #[test]
    fn fuzzy_rule_columns_are_recognised() {
        assert!(is_fuzzy_rule_column("psi_0[0]"));
        assert!(is_fuzzy_rule_column("psi_12[26]"));
        assert!(!is_fuzzy_rule_column("psi_norm[0]"));
        assert!(!is_fuzzy_rule_column("psi_[0]"));
        assert!(!is_fuzzy_rule_column("P_hat[0]"));
    }

    #[test]
    fn filtered_csv_keeps_the_order_and_values_of_the_kept_columns() {
        let mut r = Record::new(
            vec![
                ("t".into(), "s".into()),
                ("psi_0[0]".into(), "V".into()),
                ("psi_norm[0]".into(), "V".into()),
            ],
            2,
        );
        r.data
            .extend_from_slice(&[0.0, 1.5, 2.5, 0.1, -1.0, f64::NAN]);
        let mut out = Vec::new();
        r.write_csv_where(&mut out, csv_column_filter(false))
            .expect("write");
        assert_eq!(
            String::from_utf8(out).expect("utf8"),
            "t [s],psi_norm[0] [V]\n0.0,2.5\n0.1,NaN\n"
        );
        let mut all = Vec::new();
        r.write_csv_where(&mut all, csv_column_filter(true))
            .expect("write");
        assert!(String::from_utf8(all)
            .expect("utf8")
            .starts_with("t [s],psi_0[0] [V],psi_norm[0] [V]\n0.0,1.5,2.5\n"));
    }
}
