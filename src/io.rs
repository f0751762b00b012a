//! Writing results without ever leaving a half-written file: write a temporary file beside the
//! target, then rename it over the target (atomic on one file system).
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically, creating the parent folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// Writes `path` atomically with `write`, which gets a buffered temporary file beside it (writable
/// and seekable): the temporary file is renamed over `path` only after `write` returned and the
/// buffer is flushed, so a writer that fails or is killed midway never leaves a half-written file
/// under `path` (a failed one removes its temporary file; a killed one leaves a hidden
/// `.NAME.tmpPID`). No fsync: this guards against interrupted processes, not power loss.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)?;
        }
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    let written = std::fs::File::create(&tmp).and_then(|file| {
        let mut w = std::io::BufWriter::new(file);
        write(&mut w)?;
        w.flush()
    });
    written.and_then(|_| std::fs::rename(&tmp, path)).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// Replaces the text between the lines `<!-- NAME:begin ... -->` and `<!-- NAME:end -->` of the
/// Markdown file `path` with `content` (atomically), so that figures in documents are written by
/// the command that measures them. An error names the file and the missing marker.
pub fn replace_marked_block(path: &Path, name: &str, content: &str) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let (body, stop) = block_range(&text, name).map_err(|e| format!("{}: {e}", path.display()))?;
    let new = format!("{}{}{}", &text[..body], content, &text[stop..]);
    if new != text {
        write_atomic(path, new.as_bytes()).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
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
pub fn write_doc_blocks(out: &Path, blocks: &[DocBlock], root: Option<&Path>) -> Result<(), String> {
    for b in blocks {
        let path = out.join("blocks").join(format!("{}.md", b.name));
        write_atomic(&path, b.text.as_bytes()).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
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
pub fn docs_root<'a>(write_docs: bool, out: &Path, results: &str, root: &'a Path) -> Result<Option<&'a Path>, String> {
    if !write_docs {
        return Ok(None);
    }
    if out.canonicalize().ok() != root.join(results).canonicalize().ok() {
        return Err(format!(
            "--write-docs writes README.md and docs/ from the repository's own {results}/ only, not from --out {}",
            out.display()
        ));
    }
    Ok(Some(root))
}

/// A text cell of a CSV file: as it is, or quoted (quotes doubled) when it holds a comma, a quote
/// or a line break.
pub fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
