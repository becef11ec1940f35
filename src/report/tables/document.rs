//! The document the report's tables are written as: a sequence of [`Block`]s (sections, text,
//! tables, figures) and a [`Table`] of cells, rendered as GitHub markdown (`| a | b |` rows
//! under a `|---|` rule) or as a booktabs LaTeX table (`\toprule`, `\midrule`, `\bottomrule`,
//! cells escaped by [`tex_escape`]) from the same cells.

/// A piece of the document.
pub(super) enum Block {
    Section(String),
    Subsection(String),
    Text(String),
    Table(Table),
    /// An image of `figures/<file>` (Markdown only).
    Figure {
        file: String,
        alt: String,
    },
}

/// A table as cells.
pub(super) struct Table {
    pub(super) caption: String,
    pub(super) label: String,
    pub(super) header: Vec<String>,
    pub(super) rows: Vec<Vec<String>>,
}

impl Table {
    pub(super) fn markdown(&self) -> String {
        let mut out = format!("{}\n\n", self.caption);
        let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
        out.push_str(&line(&self.header));
        let align: Vec<String> = self
            .header
            .iter()
            .enumerate()
            .map(|(i, _)| if i == 0 { ":--" } else { "--:" }.to_string())
            .collect();
        out.push_str(&line(&align));
        if self.rows.is_empty() {
            let mut empty = vec!["(none)".to_string()];
            empty.resize(self.header.len(), String::new());
            out.push_str(&line(&empty));
        }
        for row in &self.rows {
            out.push_str(&line(row));
        }
        out.push('\n');
        out
    }

    pub(super) fn latex(&self) -> String {
        let columns: String = std::iter::once('l')
            .chain(std::iter::repeat_n(
                'r',
                self.header.len().saturating_sub(1),
            ))
            .collect();
        let line = |cells: &[String]| {
            let escaped: Vec<String> = cells.iter().map(|c| tex_escape(c)).collect();
            format!("{} \\\\\n", escaped.join(" & "))
        };
        let mut out = String::from("\\begin{table}[htbp]\n\\centering\n\\scriptsize\n");
        out.push_str(&format!("\\caption{{{}}}\n", tex_escape(&self.caption)));
        out.push_str(&format!("\\label{{{}}}\n", self.label));
        out.push_str(&format!("\\begin{{tabular}}{{{columns}}}\n\\toprule\n"));
        out.push_str(&line(&self.header));
        out.push_str("\\midrule\n");
        for row in &self.rows {
            out.push_str(&line(row));
        }
        out.push_str("\\bottomrule\n\\end{tabular}\n\\end{table}\n\n");
        out
    }
}

/// Text made safe for LaTeX: its special characters escaped and the report's few Unicode symbols
/// written as math.
pub fn tex_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '\\' => out.push_str("\\textbackslash{}"),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(ch);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '`' => {}
            '°' => out.push_str("$^\\circ$"),
            '∞' => out.push_str("$\\infty$"),
            '≤' => out.push_str("$\\le$"),
            '–' => out.push_str("--"),
            '—' => out.push_str("---"),
            '<' => out.push_str("$<$"),
            '>' => out.push_str("$>$"),
            _ => out.push(ch),
        }
    }
    out
}
