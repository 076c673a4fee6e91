//! Located config errors: a byte offset in the text becomes file, line, column and field path.

use std::fmt;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// A config that cannot be used, located in its file.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// The config file.
    pub file: PathBuf,
    /// 1-based line and column, where the problem has a place in the file.
    pub line: Option<(usize, usize)>,
    /// The field, as a path (`series[2].density`); empty when the whole file is at fault.
    pub field: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((line, col)) = self.line {
            write!(f, ":{line}:{col}")?;
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": {}: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for ConfigError {}

/// The text of a config and where it came from, for locating errors.
pub struct ConfigText<'a> {
    /// The file, for messages.
    pub path: &'a Path,
    /// Its text.
    pub text: &'a str,
}

impl ConfigText<'_> {
    /// An error at byte `offset` (or nowhere in particular).
    pub fn error(
        &self,
        offset: Option<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> ConfigError {
        ConfigError {
            file: self.path.to_path_buf(),
            line: offset.map(|o| line_col(self.text, o)),
            field: field.into(),
            message: message.into(),
        }
    }

    /// An error at the start of a spanned value.
    pub fn at<T>(
        &self,
        v: &Spanned<T>,
        field: impl Into<String>,
        msg: impl Into<String>,
    ) -> ConfigError {
        self.error(Some(v.span().start), field, msg)
    }

    /// 1-based line of byte `offset`.
    pub fn line(&self, offset: usize) -> usize {
        line_col(self.text, offset).0
    }

    /// A `toml` parse error, located and in plain words.
    pub fn parse_error(&self, e: &toml::de::Error) -> ConfigError {
        let offset = e.span().map(|s| s.start);
        let field = offset.map(|o| field_at(self.text, o)).unwrap_or_default();
        self.error(offset, field, plain_types(e.message().trim()))
    }
}

/// 1-based line and column of byte `offset`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// The field at byte `offset` as a path like `series[2].density`, read off the text: the
/// innermost table header above it and the key on its line.
fn field_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    // Every line up to and including the one holding `offset`.
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let upto = &text[..line_end];
    let mut table = String::new();
    let mut counts: Vec<(String, usize)> = Vec::new();
    let mut current = "";
    for line in upto.lines() {
        current = line;
        let t = line.trim();
        if let Some(name) = t.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            let n = match counts.iter_mut().find(|(k, _)| *k == name) {
                Some((_, n)) => {
                    *n += 1;
                    *n
                }
                None => {
                    counts.push((name.clone(), 0));
                    0
                }
            };
            table = format!("{name}[{n}]");
        } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.split(']').next()) {
            table = name.trim().to_string();
        }
    }
    let key = current
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['))
        .unwrap_or_default();
    match (table.is_empty(), key.is_empty()) {
        (true, _) => key,
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    }
}

/// serde's type names in plain words.
fn plain_types(message: &str) -> String {
    message
        .replace("expected u64", "expected a whole number >= 0")
        .replace("expected f64", "expected a number")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_paths_are_read_off_the_text() {
        let t = "[figure]\nid = \"a\"\n[[series]]\ndensity = 0.1\n[[series]]\ndensity = 2\n";
        let o = t.rfind('2').unwrap();
        assert_eq!(field_at(t, o), "series[1].density");
        assert_eq!(line_col(t, o), (6, 11));
        assert_eq!(field_at(t, t.find("\"a\"").unwrap()), "figure.id");
        assert_eq!(field_at(t, 0), "figure");
        assert_eq!(field_at(t, t.rfind("[[").unwrap()), "series[1]");
    }
}
