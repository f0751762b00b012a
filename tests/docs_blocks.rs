//! The documents quote the results: every marked block of README.md and docs/*.md
//! (`<!-- NAME:begin ... -->` to `<!-- NAME:end -->`) is, character for character, the block the
//! command that measures it wrote under results/ (`results/**/blocks/NAME.md`,
//! `psm::experiments::doc_blocks::write_doc_blocks`). A figure typed into a document, or a document not rewritten
//! after its results changed (`--write-docs`), fails here.
use std::path::{Path, PathBuf};

use psm::experiments::doc_blocks::{docs_root, marked_block};

/// The names of the marked blocks of a Markdown text, in order.
fn block_names(text: &str) -> Vec<String> {
    text.match_indices("<!-- ")
        .filter_map(|(i, _)| {
            let rest = &text[i + 5..];
            let name = rest.split(":begin").next()?;
            (rest.starts_with(&format!("{name}:begin")) && !name.contains(' ')).then(|| name.to_string())
        })
        .collect()
}

/// Every `blocks/NAME.md` under `dir`.
fn committed_blocks(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() {
            committed_blocks(&p, out);
        } else if p.parent().and_then(|d| d.file_name()).is_some_and(|d| d == "blocks") {
            out.push(p);
        }
    }
}

/// What differs between the blocks of the document `doc` (its text) and the committed blocks
/// `blocks` (name, text): one line per block.
fn differences(doc: &str, text: &str, blocks: &[(String, String)]) -> Vec<String> {
    let mut out = Vec::new();
    for name in block_names(text) {
        let shown = marked_block(text, &name).unwrap_or_default();
        match blocks.iter().find(|(n, _)| *n == name) {
            None => out.push(format!("{doc}: block `{name}` has no results/**/blocks/{name}.md")),
            Some((_, committed)) if committed != shown => out.push(format!(
                "{doc}: block `{name}` differs from the committed results/**/blocks/{name}.md (rerun its command with --write-docs)"
            )),
            Some(_) => {}
        }
    }
    out
}

fn blocks() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    committed_blocks(&root.join("results"), &mut files);
    files
        .iter()
        .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), std::fs::read_to_string(p).unwrap()))
        .collect()
}

#[test]
fn every_block_of_the_documents_is_the_committed_result() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let blocks = blocks();
    let mut docs = vec![root.join("README.md")];
    docs.extend(
        std::fs::read_dir(root.join("docs"))
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "md")),
    );
    let (mut wrong, mut seen) = (Vec::new(), 0);
    for doc in &docs {
        let text = std::fs::read_to_string(doc).unwrap();
        seen += block_names(&text).len();
        wrong.extend(differences(&doc.display().to_string(), &text, &blocks));
    }
    assert!(seen >= 12, "only {seen} marked blocks found: is the scan broken?");
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn a_changed_figure_or_a_missing_block_is_found() {
    let blocks = vec![("table".to_string(), "| a | 1.0 |\n".to_string())];
    let doc =
        |body: &str| format!("intro\n<!-- table:begin (written by a command) -->\n{body}<!-- table:end -->\nend\n");
    assert!(differences("d.md", &doc("| a | 1.0 |\n"), &blocks).is_empty());
    assert_eq!(differences("d.md", &doc("| a | 1.1 |\n"), &blocks).len(), 1);
    let other = "<!-- other:begin -->\nx\n<!-- other:end -->\n";
    assert!(differences("d.md", other, &blocks)[0].contains("no results/**/blocks/other.md"));
}

#[test]
fn write_docs_only_from_the_repositorys_own_results() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let elsewhere = std::env::temp_dir();
    assert_eq!(docs_root(false, &elsewhere, "results", root).unwrap(), None);
    assert_eq!(docs_root(true, &root.join("results"), "results", root).unwrap(), Some(root));
    let e = docs_root(true, &elsewhere, "results", root).unwrap_err().to_string();
    assert!(e.contains("--write-docs") && e.contains(&elsewhere.display().to_string()), "{e}");
}
