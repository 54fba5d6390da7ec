//! report.html: one page with the summary table, the authored layers and every figure. The
//! figures are referenced by relative path (PNG shown, SVG linked), so the folder can be moved
//! or zipped whole and still open offline.

use crate::summary::Row;
use fatigue_physiology::Provenance;
use std::fmt::Write;

pub struct PlotRef {
    pub title: String,
    pub png: String,
    pub svg: String,
    pub width_px: u32,
    pub height_px: u32,
}

pub struct Page<'a> {
    pub title: &'a str,
    pub summary: &'a [Row],
    pub provenance: &'a [(String, Provenance)],
    pub authored_layers: &'a [(String, u64)],
    pub warnings: &'a [String],
    pub plots: &'a [PlotRef],
}

const STYLE: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:2em auto;max-width:1640px;color:#222;padding:0 1em}\
table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border-bottom:1px solid #ddd;padding:4px 14px 4px 0;text-align:left;vertical-align:top}\
th{font-weight:600}figure{margin:1.5em 0}img{max-width:100%;height:auto;border:1px solid #eee}figcaption{font-size:0.9em;color:#555}\
.warnings li{color:#8a4b00}";

pub fn render(page: &Page<'_>) -> String {
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        escape(page.title),
        escape(page.title)
    );
    html.push_str("<h2>Summary</h2>\n<table>\n");
    for row in page.summary {
        let _ = writeln!(
            html,
            "<tr><th>{}</th><td>{}</td></tr>",
            escape(&row.label),
            escape(&row.value)
        );
    }
    html.push_str("</table>\n");

    if !page.provenance.is_empty() {
        html.push_str("<h2>Where each parameter came from</h2>\n<table>\n");
        for (name, provenance) in page.provenance {
            let word = match provenance {
                Provenance::Measured => "measured",
                Provenance::Estimated => "estimated",
                Provenance::Synthetic => "sine baseline",
            };
            let _ = writeln!(html, "<tr><th>{}</th><td>{word}</td></tr>", escape(name));
        }
        html.push_str("</table>\n");
    }

    if !page.authored_layers.is_empty() {
        html.push_str("<h2>Authored layers</h2>\n<table>\n<tr><th>layer</th><th>size</th></tr>\n");
        for (name, bytes) in page.authored_layers {
            let _ = writeln!(
                html,
                "<tr><td>{}</td><td>{:.1} kB</td></tr>",
                escape(name),
                *bytes as f64 / 1024.0
            );
        }
        html.push_str("</table>\n");
    }

    if !page.warnings.is_empty() {
        html.push_str("<h2>Warnings</h2>\n<ul class=\"warnings\">\n");
        for w in page.warnings {
            let _ = writeln!(html, "<li>{}</li>", escape(w));
        }
        html.push_str("</ul>\n");
    }

    html.push_str("<h2>Figures</h2>\n");
    for plot in page.plots {
        let _ = write!(
            html,
            "<figure>\n<a href=\"{svg}\"><img src=\"{png}\" width=\"{w}\" height=\"{h}\" alt=\"{title}\"></a>\n<figcaption>{title} (<a href=\"{svg}\">SVG</a>, <a href=\"{png}\">PNG</a>)</figcaption>\n</figure>\n",
            svg = escape(&plot.svg),
            png = escape(&plot.png),
            w = plot.width_px,
            h = plot.height_px,
            title = escape(&plot.title)
        );
    }
    html.push_str("</body>\n</html>\n");
    html
}

/// Text safe inside HTML elements and double-quoted attributes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::escape;

    #[test]
    fn markup_in_names_is_escaped() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
