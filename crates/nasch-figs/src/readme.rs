//! Generated blocks of Markdown files: the text between `<!-- NAME:start -->` and
//! `<!-- NAME:end -->` is replaced by a command's output (README tables, `docs/claims.md`).

use crate::output::write_atomic;
use crate::Error;
use std::path::Path;

/// Replaces block `name` of the Markdown file at `path`.
pub fn replace_block(path: &Path, name: &str, body: &str) -> Result<(), Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let (start, end) = (
        format!("<!-- {name}:start -->"),
        format!("<!-- {name}:end -->"),
    );
    let (Some(a), Some(b)) = (text.find(&start), text.find(&end)) else {
        return Err(Error::io(
            path,
            format!("no {start} … {end} block to update"),
        ));
    };
    let new = format!("{}{start}\n{body}{}", &text[..a], &text[b..]);
    write_atomic(path, new.as_bytes())
}

/// Replaces block `name` of the repository's README.md.
pub fn update_readme(root: &Path, name: &str, body: &str) -> Result<(), Error> {
    replace_block(&root.join("README.md"), name, body)
}
