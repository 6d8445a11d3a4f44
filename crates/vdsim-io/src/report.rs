//! `report.html`: one self-contained page a person reads, with the
//! vehicle, the settings, the criteria table and the figures inlined as SVG
//! (no external files, no scripts).

use crate::atomic_file::{WriteError, write_atomic};
use std::path::Path;

/// A report's content.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// The page's title, e.g. `FMVSS 126 sine with dwell`.
    pub title: String,
    /// One line under the title: the verdict and the model.
    pub summary: String,
    /// Headed lists of (name, value): the vehicle, the settings.
    pub sections: Vec<(String, Vec<(String, String)>)>,
    /// The criteria table's header.
    pub header: Vec<String>,
    /// Its rows; a last cell of `pass` or `fail` is coloured.
    pub rows: Vec<Vec<String>>,
    /// Figures, (caption, SVG text).
    pub figures: Vec<(String, String)>,
}

/// `text` with `&`, `<`, `>` and `"` escaped for HTML.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

const STYLE: &str = "body{font-family:sans-serif;margin:2em;max-width:1300px;color:#222}\
table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:0.25em 0.6em;text-align:right}\
th{background:#eee}td:first-child,th:first-child{text-align:left}.pass{color:#176317;font-weight:bold}\
.fail{color:#b00;font-weight:bold}figure{margin:1em 0}figure svg{max-width:100%;height:auto}";

impl Report {
    /// The page as HTML.
    pub fn to_html(&self) -> String {
        let mut h = format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>\n<h1>{}</h1>\n<p>{}</p>\n",
            escape(&self.title),
            escape(&self.title),
            escape(&self.summary)
        );
        for (heading, items) in &self.sections {
            h.push_str(&format!("<h2>{}</h2>\n<table>\n", escape(heading)));
            for (k, v) in items {
                h.push_str(&format!("<tr><td>{}</td><td>{}</td></tr>\n", escape(k), escape(v)));
            }
            h.push_str("</table>\n");
        }
        h.push_str("<h2>Criteria</h2>\n<table>\n<tr>");
        for c in &self.header {
            h.push_str(&format!("<th>{}</th>", escape(c)));
        }
        h.push_str("</tr>\n");
        for row in &self.rows {
            h.push_str("<tr>");
            for cell in row {
                let class = match cell.as_str() {
                    "pass" => " class=\"pass\"",
                    "fail" => " class=\"fail\"",
                    _ => "",
                };
                h.push_str(&format!("<td{class}>{}</td>", escape(cell)));
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table>\n");
        for (caption, svg) in &self.figures {
            // The SVG's own XML declaration is not allowed inside HTML.
            let body = svg
                .trim_start()
                .strip_prefix("<?xml")
                .map_or(svg.as_str(), |rest| rest.split_once("?>").map_or(rest, |(_, r)| r));
            h.push_str(&format!("<figure>{body}<figcaption>{}</figcaption></figure>\n", escape(caption)));
        }
        h.push_str("</body></html>\n");
        h
    }

    /// Writes the page to `path` (atomically).
    pub fn write(&self, path: &Path) -> Result<(), WriteError> {
        let html = self.to_html();
        write_atomic(path, |w| w.write_all(html.as_bytes()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_is_self_contained_and_escaped() {
        let r = Report {
            title: "A < B".into(),
            summary: "pass".into(),
            sections: vec![("Vehicle".into(), vec![("m".into(), "1737 kg".into())])],
            header: vec!["run".into(), "result".into()],
            rows: vec![vec!["1".into(), "pass".into()], vec!["2".into(), "fail".into()]],
            figures: vec![(
                "r".into(),
                "<?xml version=\"1.0\"?><svg xmlns=\"http://www.w3.org/2000/svg\"></svg>".into(),
            )],
        };
        let html = r.to_html();
        assert!(html.contains("<h1>A &lt; B</h1>"));
        assert!(html.contains("<td class=\"fail\">fail</td>"));
        assert!(html.contains("<figure><svg"), "{html}");
        assert!(!html.contains("<?xml") && !html.contains("<script") && !html.contains("src="));
    }
}
