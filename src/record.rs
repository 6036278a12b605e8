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
        let header: Vec<String> = self
            .columns
            .iter()
            .zip(&self.units)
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
        for row in self.data.chunks(w.max(1)) {
            for (k, v) in row.iter().enumerate() {
                if k > 0 {
                    out.write_all(b",")?;
                }
                if v.is_finite() {
                    out.write_all(buf.format(*v).as_bytes())?;
                } else {
                    write!(out, "{v}")?;
                }
            }
            out.write_all(b"\n")?;
        }
        Ok(())
    }
}
