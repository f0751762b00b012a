//! The blocks of README.md and docs/ that a command writes from what it measured: each block
//! is a result (`OUT/blocks/NAME.md`), and only `--write-docs` copies it into the documents
//! (`tests/docs_blocks.rs` fails when a committed document differs from its committed block).
use std::path::Path;

use crate::experiments::error::{read_text, write_text, ExperimentError};

/// Replaces the text between the lines `<!-- NAME:begin ... -->` and `<!-- NAME:end -->` of the
/// Markdown file `path` with `content` (atomically), so that figures in documents are written by
/// the command that measures them. An error names the file and the missing marker.
pub fn replace_marked_block(path: &Path, name: &str, content: &str) -> Result<(), ExperimentError> {
    let text = read_text(path)?;
    let (body, stop) = block_range(&text, name).map_err(|message| ExperimentError::DocBlock {
        path: path.to_path_buf(),
        block: name.into(),
        message,
    })?;
    let new = format!("{}{}{}", &text[..body], content, &text[stop..]);
    if new != text {
        write_text(path, &new)?;
    }
    Ok(())
}

/// A block of a document written by the command that measures it: `<!-- NAME:begin ... -->`
/// to `<!-- NAME:end -->` in each of `docs` (paths from the repository's root).
#[derive(Debug, Clone)]
pub struct DocBlock {
    /// The block's marker name.
    pub name: &'static str,
    /// The documents that hold it (e.g. `README.md`, `docs/results.md`).
    pub docs: &'static [&'static str],
    /// Its text.
    pub text: String,
}

/// Writes each block to `out/blocks/NAME.md` (a result like any other, so that the documents can
/// be checked against the committed results) and, with `root` (a command's `--write-docs`), into
/// the documents under `root` that hold it. Nothing outside `out` is written without `root`.
pub fn write_doc_blocks(out: &Path, blocks: &[DocBlock], root: Option<&Path>) -> Result<(), ExperimentError> {
    for b in blocks {
        write_text(&out.join("blocks").join(format!("{}.md", b.name)), &b.text)?;
        if let Some(root) = root {
            for doc in b.docs {
                replace_marked_block(&root.join(doc), b.name, &b.text)?;
            }
        }
    }
    Ok(())
}

/// The text of the marked block `name` of the Markdown `text` (between its `begin` line and its
/// `end` marker), if it has one.
pub fn marked_block<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    block_range(text, name).ok().map(|(body, stop)| &text[body..stop])
}

/// Where the marked block `name` of `text` is: from after its `begin` line to its `end` marker
/// (byte offsets); an error names the missing marker.
fn block_range(text: &str, name: &str) -> Result<(usize, usize), String> {
    let begin = format!("<!-- {name}:begin");
    let end = format!("<!-- {name}:end -->");
    let start = text.find(&begin).ok_or_else(|| format!("no line starting `{begin}`"))?;
    let body = start + text[start..].find('\n').ok_or_else(|| format!("`{begin}` ends the file"))? + 1;
    let stop = body + text[body..].find(&end).ok_or_else(|| format!("no `{end}` after `{begin}`"))?;
    Ok((body, stop))
}

/// Where a command's `--write-docs` writes: the repository's root, when the command's `out` is the
/// repository's own results folder `results` (relative to `root`); none without the flag; an
/// error naming the flag when `out` is another folder (the documents quote the committed results).
pub fn docs_root<'a>(
    write_docs: bool,
    out: &Path,
    results: &str,
    root: &'a Path,
) -> Result<Option<&'a Path>, ExperimentError> {
    if !write_docs {
        return Ok(None);
    }
    if out.canonicalize().ok() != root.join(results).canonicalize().ok() {
        return Err(ExperimentError::flag(
            "--write-docs",
            format!(
                "writes README.md and docs/ from the repository's own {results}/ only, not from --out {}",
                out.display()
            ),
        ));
    }
    Ok(Some(root))
}
