//! `report.html`: one self-contained page for an output directory of `run`, `sweep` or
//! `compare` — the summary tables, every figure inlined as a base64 PNG, and the scenario that
//! produced them — so a result can be shared or archived as one file.
//!
//! The page loads nothing from elsewhere. A small inline script marks on `<body>` how many
//! figures decoded (`data-figures`, `data-figures-ok`), which the browser test reads.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine as _;

/// Tables longer than this are cut, with a note (the CSV next to the page has them all).
pub const MAX_TABLE_ROWS: usize = 500;

/// What a report is made of, read from an output directory.
#[derive(Debug, Default)]
pub struct ReportInput {
    pub title: String,
    /// (heading, header, rows)
    pub tables: Vec<(String, Vec<String>, Vec<Vec<String>>)>,
    /// (name, PNG bytes)
    pub figures: Vec<(String, Vec<u8>)>,
    /// (file name, text)
    pub scenario: Option<(String, String)>,
}

fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&#39;"),
            _ => s.push(c),
        }
    }
    s
}

fn flatten_json(prefix: &str, v: &serde_json::Value, out: &mut Vec<Vec<String>>) {
    use serde_json::Value;
    match v {
        Value::Object(map) => {
            for (k, item) in map {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten_json(&name, item, out);
            }
        }
        Value::Array(items) if items.iter().all(|i| !i.is_object() && !i.is_array()) => {
            let cells: Vec<String> = items.iter().map(cell).collect();
            out.push(vec![prefix.to_string(), cells.join(", ")]);
        }
        Value::Array(items) => {
            for (k, item) in items.iter().enumerate() {
                flatten_json(&format!("{prefix}[{k}]"), item, out);
            }
        }
        other => out.push(vec![prefix.to_string(), cell(other)]),
    }
}

fn cell(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Null => "—".into(),
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) => format!("{x:.4e}"),
            Some(x) if x.fract() != 0.0 => format!("{x:.6}").trim_end_matches('0').to_string(),
            _ => n.to_string(),
        },
        other => other.to_string(),
    }
}

fn read_csv(path: &Path) -> Option<(Vec<String>, Vec<Vec<String>>)> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut lines = text.lines().filter(|l| !l.is_empty());
    let header = crate::sweep::split_csv_line(lines.next()?);
    let rows = lines.map(crate::sweep::split_csv_line).collect();
    Some((header, rows))
}

fn pngs_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension().is_some_and(|x| x == "png")
                        && !p
                            .file_name()
                            .is_some_and(|n| n.to_string_lossy().starts_with('.'))
                })
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

/// Reads what a report shows from `dir`: `summary.json` (a run), `compare.csv`, `sweep.csv`,
/// the PNGs in `dir` and `dir/figures`, and `scenario.yaml` (or `.json`).
pub fn collect(dir: &Path) -> Result<ReportInput, String> {
    if !dir.is_dir() {
        return Err(format!("{} is not a directory", dir.display()));
    }
    let mut input = ReportInput {
        title: dir
            .file_name()
            .map_or("mrimp report".into(), |n| n.to_string_lossy().into_owned()),
        ..ReportInput::default()
    };
    if let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) {
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| format!("{}: {e}", dir.join("summary.json").display()))?;
        let mut rows = Vec::new();
        flatten_json("", &v, &mut rows);
        input.tables.push((
            "Run summary".into(),
            vec!["figure".into(), "value".into()],
            rows,
        ));
    }
    for (file, heading) in [
        ("compare.csv", "Controller comparison"),
        ("sweep.csv", "Sweep: one row per run"),
    ] {
        if let Some((header, rows)) = read_csv(&dir.join(file)) {
            input.tables.push((heading.into(), header, rows));
        }
    }
    for sub in [dir.to_path_buf(), dir.join("figures")] {
        for p in pngs_in(&sub) {
            let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            let name = p
                .strip_prefix(dir)
                .unwrap_or(&p)
                .to_string_lossy()
                .into_owned();
            input.figures.push((name, bytes));
        }
    }
    for name in ["scenario.yaml", "scenario.json"] {
        if let Ok(text) = std::fs::read_to_string(dir.join(name)) {
            input.scenario = Some((name.into(), text));
            break;
        }
    }
    if input.tables.is_empty() && input.figures.is_empty() {
        return Err(format!(
            "{} holds no summary.json, compare.csv, sweep.csv or figures: not an output directory of mrimp?",
            dir.display()
        ));
    }
    Ok(input)
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1200px;\
padding:0 1em;color:#222}table{border-collapse:collapse;font-size:13px;margin:1em 0}\
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#f3f3f3}\
td:first-child,th:first-child{text-align:left}.scroll{overflow-x:auto}\
figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}\
pre{background:#f7f7f7;padding:1em;overflow-x:auto;font-size:12px}";

const SCRIPT: &str = "window.addEventListener('load',function(){var i=document.images,ok=0;\
for(var k=0;k<i.length;k++){if(i[k].complete&&i[k].naturalWidth>0)ok++;}\
document.body.setAttribute('data-figures',String(i.length));\
document.body.setAttribute('data-figures-ok',String(ok));});";

/// The page.
pub fn render(input: &ReportInput) -> String {
    let mut h = String::new();
    let title = escape(&input.title);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{title} — mrimp report</title><style>{STYLE}</style>\
         <script>{SCRIPT}</script></head><body>\n<h1>{title}</h1>\n\
         <p>Generated by mrimp {}. Figures: {}; tables: {}.</p>\n",
        env!("CARGO_PKG_VERSION"),
        input.figures.len(),
        input.tables.len()
    );
    for (heading, header, rows) in &input.tables {
        let _ = write!(
            h,
            "<h2>{}</h2>\n<div class=\"scroll\"><table><tr>",
            escape(heading)
        );
        for c in header {
            let _ = write!(h, "<th>{}</th>", escape(c));
        }
        h.push_str("</tr>\n");
        for r in rows.iter().take(MAX_TABLE_ROWS) {
            h.push_str("<tr>");
            for c in r {
                let _ = write!(h, "<td>{}</td>", escape(c));
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table></div>\n");
        if rows.len() > MAX_TABLE_ROWS {
            let _ = writeln!(
                h,
                "<p>First {MAX_TABLE_ROWS} of {} rows; the CSV file has them all.</p>",
                rows.len()
            );
        }
    }
    if !input.figures.is_empty() {
        h.push_str("<h2>Figures</h2>\n");
    }
    let engine = base64::engine::general_purpose::STANDARD;
    for (name, bytes) in &input.figures {
        let name = escape(name);
        let _ = writeln!(
            h,
            "<figure><img alt=\"{name}\" src=\"data:image/png;base64,{}\">\
             <figcaption>{name}</figcaption></figure>",
            engine.encode(bytes)
        );
    }
    if let Some((name, text)) = &input.scenario {
        let _ = writeln!(
            h,
            "<h2>Scenario ({})</h2>\n<pre>{}</pre>",
            escape(name),
            escape(text)
        );
    }
    h.push_str("</body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_figures_are_inlined() {
        let input = ReportInput {
            title: "a<b".into(),
            tables: vec![("T".into(), vec!["x".into()], vec![vec!["<script>".into()]])],
            figures: vec![("f.png".into(), vec![0x89, b'P', b'N', b'G'])],
            scenario: Some(("scenario.yaml".into(), "name: \"x\" & y".into())),
        };
        let page = render(&input);
        assert!(page.contains("a&lt;b"));
        assert!(page.contains("<td>&lt;script&gt;</td>"));
        assert!(page.contains("data:image/png;base64,iVBORw=="));
        assert!(page.contains("name: &quot;x&quot; &amp; y"));
        assert!(!page.contains("http://") && !page.contains("https://"));
    }
}
