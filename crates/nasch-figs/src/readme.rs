//! Generated blocks of Markdown files: the text between `<!-- NAME:start -->` and
//! `<!-- NAME:end -->` is replaced by a command's output (tables and samples in the README and
//! the `docs/` pages). A block's name is unique across those files, so a command finds its
//! block wherever the docs keep it.

use nasch_panels::output::write_atomic;
use nasch_panels::Error;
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

/// Replaces block `name` in whichever of the repository's README.md and `docs/*.md` holds it
/// (exactly one must).
pub fn update_block(root: &Path, name: &str, body: &str) -> Result<(), Error> {
    let start = format!("<!-- {name}:start -->");
    let docs = root.join("docs");
    let mut files = vec![root.join("README.md")];
    let mut pages: Vec<_> = std::fs::read_dir(&docs)
        .map_err(|e| Error::io(&docs, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    pages.sort();
    files.extend(pages);
    let mut holders = Vec::new();
    for path in files {
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        if text.contains(&start) {
            holders.push(path);
        }
    }
    match holders.as_slice() {
        [path] => replace_block(path, name, body),
        [] => Err(Error::io(
            root.join("README.md"),
            format!("no {start} block in README.md or docs/*.md to update"),
        )),
        [first, ..] => Err(Error::io(
            first,
            format!(
                "{start} is in {} files; a block must be in one",
                holders.len()
            ),
        )),
    }
}
