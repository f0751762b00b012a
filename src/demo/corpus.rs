//! The recordings shipped with the repository (`data/ui-prmd/`), found from the repository root
//! whatever the working directory, checked against their SHA-256 manifest, and named relative
//! to the repository in every output file (so that every clone writes the same bytes).
use std::path::{Path, PathBuf};

use crate::error::DemoError;
use sha2::{Digest, Sha256};

/// The repository's root folder (where `Cargo.toml` is).
pub fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The UI-PRMD Vicon recordings, relative to the repository root.
pub const UI_PRMD_VICON: &str = "data/ui-prmd/vicon";

/// The manifest of the recordings (`sha256sum` format: hex digest, two spaces, file name),
/// relative to the repository root.
pub const UI_PRMD_MANIFEST: &str = "data/ui-prmd/SHA256SUMS";

/// The recording the paper's experiments use by default: scaption, subject 1, episode 1.
pub const DEFAULT_SCAPTION: &str = "m10_s01_e01_positions.txt.gz";

/// The folder of the shipped UI-PRMD recordings (absolute).
pub fn vicon_dir() -> PathBuf {
    repo_root().join(UI_PRMD_VICON)
}

/// One shipped UI-PRMD recording by file name (absolute path).
pub fn vicon(name: &str) -> PathBuf {
    vicon_dir().join(name)
}

/// The shipped recordings of one movement (`"m10"` = scaption, `"m07"`, `"m09"`), sorted by
/// name; `None` for all of them. An error names the folder when it cannot be listed.
pub fn vicon_files(movement: Option<&str>) -> Result<Vec<PathBuf>, DemoError> {
    let dir = vicon_dir();
    let io = |source| DemoError::Io { path: dir.clone(), source };
    let entries = std::fs::read_dir(&dir).map_err(io)?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry.map_err(io)?.path();
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else { continue };
        if name.ends_with(".txt.gz") && movement.is_none_or(|m| name.starts_with(&format!("{m}_"))) {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// `path` relative to the repository root when it names an existing file inside the repository
/// (what output files record, so that every clone writes the same bytes), otherwise as given
/// (a file elsewhere, or a synthetic motion's name).
pub fn relative_to_repo(path: &Path) -> PathBuf {
    let (Ok(file), Ok(root)) = (path.canonicalize(), repo_root().canonicalize()) else { return path.to_path_buf() };
    match file.strip_prefix(&root) {
        Ok(rel) => rel.to_path_buf(),
        Err(_) => path.to_path_buf(),
    }
}

/// One entry of a manifest that does not hold.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ManifestProblem {
    /// A listed file is not there (or cannot be read).
    Missing {
        /// The file name.
        file: String,
        /// What the OS said.
        reason: String,
    },
    /// A listed file's content differs from the manifest.
    Damaged {
        /// The file name.
        file: String,
        /// The SHA-256 in the manifest.
        expected: String,
        /// The SHA-256 of the file.
        actual: String,
    },
    /// A file in the folder that the manifest does not list.
    Unlisted {
        /// The file name.
        file: String,
    },
    /// A manifest line that is not `<64 hex digits>  <name>`.
    BadLine {
        /// The line number (1-based).
        line: usize,
        /// The line.
        text: String,
    },
}

impl std::fmt::Display for ManifestProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Missing { file, reason } => write!(f, "{file}: listed in the manifest but cannot be read ({reason}); restore it from git (`git checkout -- data/`)"),
            Self::Damaged { file, expected, actual } => write!(f, "{file}: damaged copy, SHA-256 {actual} where the manifest has {expected}; restore it from git (`git checkout -- data/`)"),
            Self::Unlisted { file } => write!(f, "{file}: in the folder but not in the manifest; add its sum (`sha256sum`) or remove it"),
            Self::BadLine { line, text } => write!(f, "manifest line {line} is not `<sha256>  <file>`: {text:?}"),
        }
    }
}

/// The SHA-256 of a file's bytes, as lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Checks every file of `dir` against `manifest` (`sha256sum` format, names relative to `dir`):
/// every listed file present with its sum, no file unlisted. Returns the number of files checked,
/// or every problem found; an unreadable manifest is an error naming it.
pub fn verify_manifest(manifest: &Path, dir: &Path) -> Result<usize, Vec<ManifestProblem>> {
    let text = std::fs::read_to_string(manifest)
        .map_err(|e| vec![ManifestProblem::Missing { file: manifest.display().to_string(), reason: e.to_string() }])?;
    let mut problems = Vec::new();
    let mut listed = std::collections::BTreeSet::new();
    for (k, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let parsed = line
            .split_once("  ")
            .filter(|(sum, name)| sum.len() == 64 && sum.bytes().all(|b| b.is_ascii_hexdigit()) && !name.is_empty());
        let Some((expected, file)) = parsed else {
            problems.push(ManifestProblem::BadLine { line: k + 1, text: line.to_string() });
            continue;
        };
        listed.insert(file.to_string());
        match std::fs::read(dir.join(file)) {
            Err(e) => problems.push(ManifestProblem::Missing { file: file.to_string(), reason: e.to_string() }),
            Ok(bytes) => {
                let actual = sha256_hex(&bytes);
                if actual != expected.to_ascii_lowercase() {
                    problems.push(ManifestProblem::Damaged {
                        file: file.to_string(),
                        expected: expected.to_string(),
                        actual,
                    });
                }
            }
        }
    }
    match std::fs::read_dir(dir) {
        Err(e) => problems.push(ManifestProblem::Missing { file: dir.display().to_string(), reason: e.to_string() }),
        Ok(entries) => {
            let mut names: Vec<String> = entries
                .filter_map(|e| e.ok())
                .filter(|e| e.path().is_file())
                .filter_map(|e| e.file_name().to_str().map(str::to_string))
                .collect();
            names.sort();
            problems.extend(
                names.into_iter().filter(|n| !listed.contains(n)).map(|file| ManifestProblem::Unlisted { file }),
            );
        }
    }
    if problems.is_empty() {
        Ok(listed.len())
    } else {
        Err(problems)
    }
}

/// A UI-PRMD file name's parts (`m10_s04_e02_positions_inc.txt.gz`: movement `m10`, subject
/// `s04`, episode `e02`, performed incorrectly); `None` for a name not of that form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UiPrmdName {
    /// Movement (`m07`, `m09`, `m10`, ...).
    pub movement: String,
    /// Subject (`s01`, ...).
    pub subject: String,
    /// Episode (`e01`, ...).
    pub episode: String,
    /// The `_inc` files: the exercise performed incorrectly on purpose.
    pub incorrect: bool,
}

impl UiPrmdName {
    /// Parses a file name (a path's last component, or a derived recording's `name~kind`).
    pub fn parse(name: &str) -> Option<UiPrmdName> {
        let file = name.rsplit('/').next()?.split('~').next()?;
        let mut parts = file.split('_');
        let (m, s, e) = (parts.next()?, parts.next()?, parts.next()?);
        let ok = |p: &str, c: char| p.len() == 3 && p.starts_with(c) && p[1..].chars().all(|d| d.is_ascii_digit());
        if !(ok(m, 'm') && ok(s, 's') && ok(e, 'e')) {
            return None;
        }
        Some(UiPrmdName { movement: m.into(), subject: s.into(), episode: e.into(), incorrect: file.contains("_inc") })
    }
}

/// A recording's name in tables and rows: its file name (`m10_s01_e01_positions.txt.gz`, a
/// derived one's with its kind, `...~cut10`), or `?` when the path has none.
pub fn recording_name(path: &std::path::Path) -> String {
    path.file_name().and_then(|n| n.to_str()).unwrap_or("?").to_string()
}

/// The subject of a UI-PRMD file name (`m10_s04_e02_...` -> `s04`), or the whole name.
pub fn subject_of(recording: &str) -> String {
    UiPrmdName::parse(recording).map_or_else(|| recording.to_string(), |n| n.subject)
}

/// The movement of a UI-PRMD file name (`m10_...` -> `scaption`, `m07` -> `abduction`, `m09` ->
/// `rotation`), else `recording` (any other name, or a movement we have no name for).
pub fn movement_of(recording: &str) -> &'static str {
    match UiPrmdName::parse(recording).as_ref().map(|n| n.movement.as_str()) {
        Some("m10") => "scaption",
        Some("m07") => "abduction",
        Some("m09") => "rotation",
        _ => "recording",
    }
}

/// Which part of the declared split a recording is in (`data/ui-prmd/README.md`, "Tuning and
/// evaluation"): the method's defaults are chosen on the tuning part only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Part {
    /// Scaption (m10) of subjects s01-s04, correct and incorrect.
    Tuning,
    /// Everything else: scaption of s05, s06 and s10 (the left arm), the other movements, and any
    /// recording not named as UI-PRMD (a researcher's own).
    Evaluation,
}

impl std::fmt::Display for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Part::Tuning => "tuning",
            Part::Evaluation => "evaluation",
        })
    }
}

/// The subjects whose scaption recordings are the tuning part.
pub const TUNING_SUBJECTS: [&str; 4] = ["s01", "s02", "s03", "s04"];
/// The movement of the tuning part (scaption).
pub const TUNING_MOVEMENT: &str = "m10";

/// The part of the split the recording named `name` is in (see [`Part`]).
pub fn part_of(name: &str) -> Part {
    match UiPrmdName::parse(name) {
        Some(n) if n.movement == TUNING_MOVEMENT && TUNING_SUBJECTS.contains(&n.subject.as_str()) => Part::Tuning,
        _ => Part::Evaluation,
    }
}
