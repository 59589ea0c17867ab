//! The self-contained HTML report (`report.html`): a page of sections with tables and inline
//! SVG plots ([`plot`]), with no scripts, fonts or other external resources.
//!
//! This module knows no study: each study builds its [`ReportSection`]s from the files of its
//! results folder (read back, so `flexaero report DIR` re-creates the page) and renders them
//! with [`Report::to_html`].

pub mod plot;

use std::fmt::Write as _;

use crate::FlexaeroError;
pub use crate::markup::escape as escape_html;

/// One part of a report: a heading and an HTML fragment (tables, inline `<svg>` plots).
pub trait ReportSection {
    /// The section heading.
    fn title(&self) -> String;
    /// The section body as an HTML fragment; no external resources.
    fn render(&self) -> Result<String, FlexaeroError>;
}

/// A report: a page title and its sections, in order.
pub struct Report<'a> {
    /// Page title.
    pub title: String,
    /// One line under the title (e.g. the case description).
    pub subtitle: String,
    /// The sections.
    pub sections: Vec<Box<dyn ReportSection + 'a>>,
}

/// A two-column HTML table of (quantity, value) rows.
pub fn key_value_table(rows: &[(String, String)]) -> String {
    let mut out = String::from("<table class=\"summary\">\n");
    for (k, v) in rows {
        let _ = writeln!(
            out,
            "<tr><th>{}</th><td>{}</td></tr>",
            escape_html(k),
            escape_html(v)
        );
    }
    out.push_str("</table>\n");
    out
}

/// Plots side by side (a grid that wraps on narrow pages).
pub fn plot_row(svgs: &[String]) -> String {
    format!("<div class=\"plots\">\n{}</div>\n", svgs.concat())
}

/// A number for people: fixed notation with 6 significant digits between 1e-3 and 1e6,
/// scientific otherwise; non-finite values as "—".
pub fn format_number(v: f64) -> String {
    if !v.is_finite() {
        return "—".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).clamp(0, 8) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.5e}")
    }
}

const STYLE: &str = "body{font-family:sans-serif;margin:2em auto;max-width:1100px;color:#222;\
padding:0 1em}h1{font-size:1.6em;margin-bottom:0.2em}h2{font-size:1.25em;border-bottom:1px solid \
#ccc;padding-bottom:0.2em;margin-top:1.6em}.subtitle{color:#555;margin-top:0}table.summary{\
border-collapse:collapse;font-size:0.95em}table.summary th,table.summary td{border:1px solid #ddd;\
padding:0.25em 0.7em;text-align:left}table.summary td{font-family:monospace}table.data{\
border-collapse:collapse;font-size:0.85em}table.data th,table.data td{border:1px solid #ddd;\
padding:0.2em 0.5em;text-align:right;font-family:monospace}svg{max-width:100%;height:auto;\
display:block;margin:0.6em 0}.plots{display:grid;grid-template-columns:repeat(auto-fit,\
minmax(440px,1fr));gap:0.5em}.note{color:#555;font-size:0.9em}.wide{overflow-x:auto}";

impl Report<'_> {
    /// The whole page: `<!DOCTYPE html>`, inline CSS, one `<section>` per report section.
    pub fn to_html(&self) -> Result<String, FlexaeroError> {
        let mut out = String::new();
        let _ = write!(
            out,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n\
             <p class=\"subtitle\">{}</p>\n",
            escape_html(&self.title),
            escape_html(&self.title),
            escape_html(&self.subtitle)
        );
        for (k, section) in self.sections.iter().enumerate() {
            let body = section.render()?;
            let _ = write!(
                out,
                "<section id=\"s{k}\">\n<h2>{}</h2>\n{body}\n</section>\n",
                escape_html(&section.title())
            );
        }
        out.push_str(
            "<p class=\"note\">Written by flexaero; re-create with <code>flexaero report \
             DIR</code>.</p>\n</body>\n</html>\n",
        );
        Ok(out)
    }
}

/// A CSV table read by header name: `columns[name][row]` as numbers (NaN where a cell is
/// empty or not a number) and the raw text cells.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CsvTable {
    /// Header names, in order.
    pub header: Vec<String>,
    /// Rows of raw cells.
    pub rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// Parses simple CSV (no quoted commas), as the flexaero writers produce.
    pub fn parse(text: &str, file: &str) -> Result<Self, FlexaeroError> {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| FlexaeroError::Parse {
                file: file.into(),
                message: "empty file: no header line".into(),
            })?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let mut rows = Vec::new();
        for (n, line) in lines.enumerate() {
            let row: Vec<String> = line.split(',').map(|s| s.trim().to_string()).collect();
            if row.len() != header.len() {
                return Err(FlexaeroError::Parse {
                    file: file.into(),
                    message: format!(
                        "line {}: {} cells, the header has {}",
                        n + 2,
                        row.len(),
                        header.len()
                    ),
                });
            }
            rows.push(row);
        }
        Ok(Self { header, rows })
    }

    /// Index of column `name`.
    pub fn column_index(&self, name: &str, file: &str) -> Result<usize, FlexaeroError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| FlexaeroError::Parse {
                file: file.into(),
                message: format!("no column '{name}'"),
            })
    }

    /// Column `name` as numbers (NaN for empty or non-numeric cells).
    pub fn numbers(&self, name: &str, file: &str) -> Result<Vec<f64>, FlexaeroError> {
        let c = self.column_index(name, file)?;
        Ok(self
            .rows
            .iter()
            .map(|r| r[c].parse::<f64>().unwrap_or(f64::NAN))
            .collect())
    }
}
