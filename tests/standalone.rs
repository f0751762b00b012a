//! The repository stands alone: its recordings are the ones its manifest lists, and no file
//! outside `data/` refers to a folder beside the clone.
use std::path::{Path, PathBuf};

use psm::demo::corpus::{repo_root, verify_manifest, ManifestProblem, UI_PRMD_MANIFEST, UI_PRMD_VICON};

/// A fresh folder per call (tests run in parallel).
fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("psm-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_recording_matches_the_manifest() {
    let n = verify_manifest(&repo_root().join(UI_PRMD_MANIFEST), &repo_root().join(UI_PRMD_VICON)).unwrap_or_else(
        |problems| {
            panic!(
                "data/ui-prmd does not match its manifest:\n{}",
                problems.iter().map(|p| p.to_string()).collect::<Vec<_>>().join("\n")
            )
        },
    );
    assert_eq!(n, 50, "the manifest lists {n} recordings; the repository ships 50");
}

#[test]
fn a_damaged_missing_or_unlisted_copy_is_found_by_name() {
    let src = repo_root().join(UI_PRMD_VICON);
    let root = tmpdir("manifest");
    let dir = root.join("vicon");
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["m10_s01_e01_positions.txt.gz", "m10_s01_e02_positions.txt.gz", "m07_s01_e01_positions.txt.gz"] {
        std::fs::copy(src.join(name), dir.join(name)).unwrap();
    }
    let manifest: String = std::fs::read_to_string(repo_root().join(UI_PRMD_MANIFEST))
        .unwrap()
        .lines()
        .filter(|l| {
            l.ends_with("m10_s01_e01_positions.txt.gz")
                || l.ends_with("m10_s01_e02_positions.txt.gz")
                || l.ends_with("m09_s01_e01_positions.txt.gz")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let manifest_path = root.join("SHA256SUMS");
    std::fs::write(&manifest_path, &manifest).unwrap();
    // One flipped byte in the middle of a listed file.
    let damaged = dir.join("m10_s01_e02_positions.txt.gz");
    let mut bytes = std::fs::read(&damaged).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x01;
    std::fs::write(&damaged, bytes).unwrap();
    let problems = verify_manifest(&manifest_path, &dir).unwrap_err();
    assert!(
        problems
            .iter()
            .any(|p| matches!(p, ManifestProblem::Damaged { file, .. } if file == "m10_s01_e02_positions.txt.gz")),
        "{problems:?}"
    );
    assert!(
        problems
            .iter()
            .any(|p| matches!(p, ManifestProblem::Missing { file, .. } if file == "m09_s01_e01_positions.txt.gz")),
        "{problems:?}"
    );
    assert!(
        problems
            .iter()
            .any(|p| matches!(p, ManifestProblem::Unlisted { file } if file == "m07_s01_e01_positions.txt.gz")),
        "{problems:?}"
    );
    // The intact file raises nothing, and every message names its file.
    assert!(!problems.iter().any(|p| p.to_string().contains("m10_s01_e01")), "{problems:?}");
    assert_eq!(problems.len(), 3, "{problems:?}");
    for p in &problems {
        let named = match p {
            ManifestProblem::Damaged { file, .. }
            | ManifestProblem::Missing { file, .. }
            | ManifestProblem::Unlisted { file } => file.clone(),
            ManifestProblem::BadLine { .. } => unreachable!("{p}"),
        };
        assert!(p.to_string().contains(&named), "{p}");
    }
    std::fs::write(&manifest_path, "not a sum  file\n").unwrap();
    let problems = verify_manifest(&manifest_path, &dir).unwrap_err();
    assert!(problems.iter().any(|p| matches!(p, ManifestProblem::BadLine { line: 1, .. })), "{problems:?}");
}

/// The files the repository holds: git's list where this is a checkout, else the tree without
/// what .gitignore leaves out.
fn repository_files(root: &Path) -> Vec<PathBuf> {
    if let Ok(out) = std::process::Command::new("git").arg("-C").arg(root).args(["ls-files", "-z"]).output() {
        if out.status.success() && !out.stdout.is_empty() {
            return out
                .stdout
                .split(|&b| b == 0)
                .filter(|s| !s.is_empty())
                .map(|s| root.join(String::from_utf8_lossy(s).as_ref()))
                .collect();
        }
    }
    let ignored = ["target", ".mujoco", ".mujoco.partial", ".git", "results/trajectories", "results/mcap"];
    let mut files = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            let path = entry.path();
            let rel = path.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
            if ignored.iter().any(|i| rel == *i) || rel.ends_with("/cases") {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else {
                files.push(path);
            }
        }
    }
    files
}

#[test]
fn no_file_outside_data_refers_beside_the_clone() {
    let root = repo_root();
    // Built at run time so that this file does not name it.
    let needle = format!("{}/{}", "..", "shared");
    let mut offenders = Vec::new();
    let files = repository_files(root);
    assert!(files.len() > 50, "found only {} files under {}", files.len(), root.display());
    for path in files {
        let rel = path.strip_prefix(root).unwrap_or(&path).to_string_lossy().replace('\\', "/");
        if rel.starts_with("data/") {
            continue;
        }
        let Ok(bytes) = std::fs::read(&path) else { continue };
        let text = String::from_utf8_lossy(&bytes);
        for (k, line) in text.lines().enumerate() {
            if line.contains(&needle) {
                offenders.push(format!("{rel}:{}: {}", k + 1, line.trim()));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "files refer to {needle} (the repository must stand alone; use data/ or cite the source):\n{}",
        offenders.join("\n")
    );
}

/// The declared split: the part column of data/ui-prmd/README.md's file table is what
/// `demo::corpus::part_of` says of every file, and the tuning part is the 23 scaption recordings
/// of subjects s01-s04.
#[test]
fn the_readme_split_is_the_code_split() {
    use psm::demo::corpus::{part_of, vicon_files, Part};
    let readme = std::fs::read_to_string(psm::demo::corpus::repo_root().join("data/ui-prmd/README.md")).unwrap();
    let files = vicon_files(None).unwrap();
    let mut tuning = 0;
    for f in &files {
        let name = f.file_name().unwrap().to_str().unwrap();
        let row = readme
            .lines()
            .find(|l| l.starts_with(&format!("| `{name}` |")))
            .unwrap_or_else(|| panic!("{name}: no row in the README's table"));
        let part = row.trim_end_matches('|').rsplit('|').next().unwrap().trim();
        assert_eq!(part, part_of(name).to_string(), "{name}: the README says {part}");
        tuning += usize::from(part_of(name) == Part::Tuning);
    }
    assert_eq!((tuning, files.len()), (23, 50));
    // A researcher's own file, and a derived recording of a tuning file, by name.
    assert_eq!(part_of("my_recording.csv"), Part::Evaluation);
    assert_eq!(part_of("data/ui-prmd/vicon/m10_s02_e01_positions.txt.gz~cut10"), Part::Tuning);
    assert_eq!(part_of("m10_s05_e01_positions.txt.gz"), Part::Evaluation);
}

/// A recording's movement and subject come from its UI-PRMD name, a derived one's too; any other
/// name is its own subject of an unnamed movement.
#[test]
fn movement_and_subject_by_name() {
    use psm::demo::corpus::{movement_of, subject_of};
    assert_eq!(movement_of("data/ui-prmd/vicon/m07_s10_e03_positions_inc.txt.gz"), "abduction");
    assert_eq!(subject_of("data/ui-prmd/vicon/m07_s10_e03_positions_inc.txt.gz"), "s10");
    assert_eq!(movement_of("m10_s02_e01_positions.txt.gz~cut10"), "scaption");
    assert_eq!(movement_of("m09_s01_e01_positions.txt.gz"), "rotation");
    assert_eq!((movement_of("m10_take2.csv"), subject_of("m10_take2.csv")), ("recording", "m10_take2.csv".into()));
}
