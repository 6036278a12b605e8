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
        // number and per comma cost about as much again as the formatting itself. A
        // fixed-length row with a write position: no capacity test or growth path per number.
        //
        // Many values repeat the one above them (a constant axis, a force that is zero out of
        // contact, a step disturbance): the previous row's text stays in `last` with each
        // column's span, and a value with the same bits as the one above it is copied from
        // there instead of formatted again (the same bytes: the text is a function of the bits).
        let len = kept.len() * (MAX_NUMBER_LEN + 1) + 1;
        let (mut line, mut last) = (vec![0u8; len], vec![0u8; len]);
        let (mut spans, mut last_spans) = (vec![(0, 0); kept.len()], vec![(0, 0); kept.len()]);
        let Some(mut above) = self.data.chunks(w.max(1)).next() else {
            return Ok(());
        };
        // The first row's texts go to `last` beforehand, so that every row, the first
        // included, has a row above it there (no test for a first row per number).
        let mut end = 0;
        for (&c, span) in kept.iter().zip(&mut last_spans) {
            let text = number_text(&mut buf, above[c]).as_bytes();
            last[end..end + text.len()].copy_from_slice(text);
            *span = (end, end + text.len());
            end += text.len() + 1;
        }
        for row in self.data.chunks(w.max(1)) {
            let mut end = 0;
            for ((&c, span), &(from, to)) in kept.iter().zip(&mut spans).zip(&last_spans) {
                let v = row[c];
                let stop = if above[c].to_bits() == v.to_bits() {
                    put_again(&mut line, end, &last, from, to)
                } else {
                    put(&mut line, end, number_text(&mut buf, v).as_bytes())
                };
                *span = (end, stop);
                line[stop] = b',';
                end = stop + 1;
            }
            // the last comma becomes the line's end (an empty selection writes an empty line)
            if end == 0 {
                end = 1;
            }
            line[end - 1] = b'\n';
            out.write_all(&line[..end])?;
            std::mem::swap(&mut line, &mut last);
            std::mem::swap(&mut spans, &mut last_spans);
            above = row;
        }
        Ok(())
    }
}

/// Copies `text` to `line` at `at` and returns the end. A text of 4 to [`MAX_NUMBER_LEN`]
/// bytes (all but `0.0`, `NaN`, `inf`) goes as two overlapping copies of a fixed length, which
/// the compiler writes as two loads and two stores each, instead of a call of `memcpy` with a
/// variable length, which costs about as much again. Every row keeps [`MAX_NUMBER_LEN`] bytes
/// of room after each value's position.
#[inline(always)]
fn put(line: &mut [u8], at: usize, text: &[u8]) -> usize {
    let n = text.len();
    if let Some(dst) = line.get_mut(at..at + MAX_NUMBER_LEN) {
        if (16..=MAX_NUMBER_LEN).contains(&n) {
            dst[..16].copy_from_slice(&text[..16]);
            dst[n - 16..n].copy_from_slice(&text[n - 16..]);
            return at + n;
        } else if (8..16).contains(&n) {
            dst[..8].copy_from_slice(&text[..8]);
            dst[n - 8..n].copy_from_slice(&text[n - 8..]);
            return at + n;
        } else if (4..8).contains(&n) {
            dst[..4].copy_from_slice(&text[..4]);
            dst[n - 4..n].copy_from_slice(&text[n - 4..]);
            return at + n;
        }
    }
    line[at..at + n].copy_from_slice(text);
    at + n
}

/// Copies the previous row's text `last[from..to]` to `line` at `at` and returns the end: the
/// whole room of [`MAX_NUMBER_LEN`] bytes at once (both rows have it after each value; what
/// follows the text is overwritten by the next one or left out of the line).
#[inline(always)]
fn put_again(line: &mut [u8], at: usize, last: &[u8], from: usize, to: usize) -> usize {
    let n = to - from;
    match (
        line.get_mut(at..at + MAX_NUMBER_LEN),
        last.get(from..from + MAX_NUMBER_LEN),
    ) {
        (Some(dst), Some(src)) if n <= MAX_NUMBER_LEN => dst.copy_from_slice(src),
        _ => line[at..at + n].copy_from_slice(&last[from..to]),
    }
    at + n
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
    /// Every value reads back bit for bit from the CSV, and each line is the values' texts
    /// formatted afresh: through runs of repeated values (copied from the row above), values
    /// that differ from the one above only in the sign of zero or in a NaN payload, non-finite
    /// values, and after a filtered-out column changed.
    #[test]
    fn csv_round_trips_every_value_and_repeats_write_the_same_text() {
        let columns = ["t", "a", "psi_0[0]", "b", "c"];
        let mut r = Record::new(
            columns
                .iter()
                .map(|c| (c.to_string(), String::new()))
                .collect(),
            64,
        );
        let quiet_nan = f64::NAN;
        let other_nan = f64::from_bits(f64::NAN.to_bits() | 1);
        let specials = [
            0.0,
            -0.0,
            1.3,
            -40.0,
            3.564023485582877e-7,
            7.302804940034768e-5,
            f64::MAX,
            -f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            quiet_nan,
            other_nan,
        ];
        for k in 0..60usize {
            let t = k as f64 * 1e-3;
            // a: runs of two equal values; psi: changes on every row (filtered out);
            // b: the special values in turn, each held for three rows; c: alternating signed zeros
            let a = (k / 2) as f64 * 0.1 + 1e-17 * (k / 2) as f64;
            let psi = k as f64 * 0.37;
            let b = specials[(k / 3) % specials.len()];
            let c = if k % 2 == 0 { 0.0 } else { -0.0 };
            r.data.extend_from_slice(&[t, a, psi, b, c]);
        }
        let mut out = Vec::new();
        r.write_csv_where(&mut out, csv_column_filter(false))
            .expect("write");
        let text = String::from_utf8(out).expect("utf8");
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("t,a,b,c"));
        let mut buf = zmij::Buffer::new();
        let mut rows = 0;
        for (line, row) in lines.zip(r.data.chunks(5)) {
            let kept = [row[0], row[1], row[3], row[4]];
            let expected: Vec<String> = kept
                .iter()
                .map(|&v| number_text(&mut buf, v).to_string())
                .collect();
            assert_eq!(line, expected.join(","));
            for (cell, v) in line.split(',').zip(kept) {
                let back: f64 = cell.parse().expect("number");
                if v.is_nan() {
                    assert!(back.is_nan(), "{cell}");
                } else {
                    assert_eq!(back.to_bits(), v.to_bits(), "{cell}");
                }
            }
            rows += 1;
        }
        assert_eq!(rows, 60);
    }

    /// `put` and `put_again` write exactly the text at the position, for every length up to
    /// `MAX_NUMBER_LEN` (and beyond, without the room), leaving what is before it alone.
    #[test]
    fn texts_of_every_length_are_copied_exactly() {
        let source: Vec<u8> = (b'a'..=b'z').chain(b'A'..=b'Z').collect();
        for n in 0..=source.len() {
            let text = &source[..n];
            for at in [0, 1, 7, 30] {
                let mut line = vec![b'#'; at + n.max(MAX_NUMBER_LEN) + 1];
                assert_eq!(put(&mut line, at, text), at + n);
                assert_eq!(&line[at..at + n], text, "{n} at {at}");
                assert!(line[..at].iter().all(|&b| b == b'#'));
                // without room after it
                let mut tight = vec![b'#'; at + n];
                assert_eq!(put(&mut tight, at, text), at + n);
                assert_eq!(&tight[at..], text, "{n} at {at}");
                // the same text as a previous row's, with room after it there
                let mut last = vec![b'*'; 5 + n.max(MAX_NUMBER_LEN)];
                last[5..5 + n].copy_from_slice(text);
                let mut again = vec![b'#'; at + n.max(MAX_NUMBER_LEN) + 1];
                assert_eq!(put_again(&mut again, at, &last, 5, 5 + n), at + n);
                assert_eq!(&again[at..at + n], text, "{n} at {at}");
                assert!(again[..at].iter().all(|&b| b == b'#'));
            }
        }
    }

    #[test]
    fn csv_of_an_empty_table_is_its_header() {
        let r = Record::new(vec![("t".into(), "s".into())], 0);
        let mut out = Vec::new();
        r.write_csv(&mut out).expect("write");
        assert_eq!(out, b"t [s]\n");
    }
}
