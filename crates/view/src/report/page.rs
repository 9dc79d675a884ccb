//! An HTML page being built: inline CSS, sections, tables, figures.

use std::fmt::Write as _;

use msk_plot::{escape, Figure};

use crate::ViewError;

/// An HTML page being built.
pub(crate) struct Page {
    html: String,
}

const STYLE: &str = "body{font-family:sans-serif;margin:24px auto;max-width:980px;color:#222}\
h1{font-size:24px}h2{font-size:19px;border-bottom:1px solid #ccc;padding-bottom:4px;margin-top:32px}\
table{border-collapse:collapse;margin:8px 0 16px}td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px;text-align:right}\
td:first-child,th:first-child{text-align:left}th{background:#f3f3f3}\
figure{margin:8px 0}svg{max-width:100%;height:auto}pre.warnings{font-size:12px;background:#fff8e1;padding:8px;white-space:pre-wrap}";

impl Page {
    pub(crate) fn new(title: &str) -> Self {
        let t = escape(title);
        Self {
            html: format!(
                "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{t}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{t}</h1>\n"
            ),
        }
    }

    pub(crate) fn section(&mut self, id: &str, title: &str) {
        if self.html.contains("<section") {
            self.html.push_str("</section>\n");
        }
        let _ = writeln!(
            self.html,
            "<section id=\"{id}\">\n<h2>{}</h2>",
            escape(title)
        );
    }

    pub(crate) fn para(&mut self, text: &str) {
        let _ = writeln!(self.html, "<p>{}</p>", escape(text));
    }

    pub(crate) fn svg(&mut self, svg: &str) {
        let _ = writeln!(self.html, "<figure>\n{svg}</figure>");
    }

    pub(crate) fn figure(&mut self, f: &Figure) -> Result<(), ViewError> {
        let svg = f.to_svg().map_err(|e| ViewError::Compute(e.to_string()))?;
        self.svg(&svg);
        Ok(())
    }

    pub(crate) fn table(&mut self, header: &[&str], rows: &[Vec<String>]) {
        self.html.push_str("<table>\n<tr>");
        for h in header {
            let _ = write!(self.html, "<th>{}</th>", escape(h));
        }
        self.html.push_str("</tr>\n");
        for r in rows {
            self.html.push_str("<tr>");
            for c in r {
                let _ = write!(self.html, "<td>{}</td>", escape(c));
            }
            self.html.push_str("</tr>\n");
        }
        self.html.push_str("</table>\n");
    }

    pub(crate) fn details(&mut self, summary: &str, header: &[&str], rows: &[Vec<String>]) {
        let _ = writeln!(
            self.html,
            "<details>\n<summary>{}</summary>",
            escape(summary)
        );
        self.table(header, rows);
        self.html.push_str("</details>\n");
    }

    pub(crate) fn key_values(&mut self, rows: &[(String, String)]) {
        self.html.push_str("<table class=\"facts\">\n");
        for (k, v) in rows {
            let _ = writeln!(
                self.html,
                "<tr><th>{}</th><td>{}</td></tr>",
                escape(k),
                escape(v)
            );
        }
        self.html.push_str("</table>\n");
    }

    pub(crate) fn warnings(&mut self, lines: &[(String, String)]) {
        // Repeated lines once, with their count.
        let mut seen: Vec<(String, usize)> = Vec::new();
        for (file, line) in lines {
            let text = format!("{file}: {line}");
            match seen.iter_mut().find(|(t, _)| *t == text) {
                Some(s) => s.1 += 1,
                None => seen.push((text, 1)),
            }
        }
        let _ = writeln!(
            self.html,
            "<p>{} warning lines.</p>\n<pre class=\"warnings\">",
            lines.len()
        );
        for (text, n) in seen.iter().take(60) {
            let times = if *n > 1 {
                format!(" (x{n})")
            } else {
                String::new()
            };
            let _ = writeln!(self.html, "{}{times}", escape(text));
        }
        if seen.len() > 60 {
            let _ = writeln!(self.html, "... and {} more", seen.len() - 60);
        }
        self.html.push_str("</pre>\n");
    }

    pub(crate) fn finish(mut self) -> String {
        if self.html.contains("<section") {
            self.html.push_str("</section>\n");
        }
        self.html.push_str("</body>\n</html>\n");
        self.html
    }
}
