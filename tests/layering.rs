//! The crate's folders are the pipeline's stages, and imports point one way: a stage uses only
//! earlier stages (and `error`, `io`), never a later one or one beside it. Read from the source
//! (`crate::stage` paths), so that a new import against the flow fails here with its file and line.
use std::path::Path;

/// Each stage and the stages it may use (besides itself).
const STAGES: [(&str, &[&str]); 11] = [
    ("error", &[]),
    ("io", &[]),
    ("robot", &["error"]),
    ("mujoco", &["error", "robot"]),
    ("demo", &["error", "io", "robot"]),
    ("correspondence", &["error", "robot", "demo"]),
    ("phase_space", &["error", "robot", "demo"]),
    ("dmp", &["error", "demo"]),
    ("closed_loop", &["error", "robot", "mujoco", "phase_space", "dmp"]),
    ("experiments", &["error", "io", "robot", "mujoco", "demo", "correspondence", "phase_space", "dmp", "closed_loop"]),
    ("sweep", &["error", "io", "demo", "phase_space", "closed_loop", "experiments"]),
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// Every `crate::<stage>` path in `text`, with its line number.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let tail = &rest[i + 7..];
            let name: String = tail.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            let after = &tail[name.len()..];
            let sub: String = after
                .strip_prefix("::")
                .map(|s| s.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect())
                .unwrap_or_default();
            found.push((k + 1, if sub.is_empty() { name } else { format!("{name}::{sub}") }));
            rest = tail;
        }
    }
    found
}

#[test]
fn imports_point_from_later_stages_to_earlier_ones() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut wrong = Vec::new();
    let mut checked = 0;
    for file in files {
        let rel = file.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
        if rel.starts_with("bin/") || rel == "lib.rs" {
            continue;
        }
        let stage = rel.split(['/', '.']).next().unwrap().to_string();
        let allowed = STAGES
            .iter()
            .find(|(s, _)| *s == stage)
            .unwrap_or_else(|| panic!("{rel}: stage `{stage}` is not in the table of this test"))
            .1;
        let text = std::fs::read_to_string(&file).unwrap();
        for (line, path) in crate_paths(&text) {
            checked += 1;
            let target = path.split("::").next().unwrap();
            if target == stage {
                // Inside phase_space, executing a policy needs no fitting code.
                if rel.starts_with("phase_space/policy/") && path == "phase_space::fit" {
                    wrong.push(format!("src/{rel}:{line}: the policy uses the fit (crate::{path})"));
                }
                continue;
            }
            if !allowed.contains(&target) {
                wrong.push(format!("src/{rel}:{line}: stage `{stage}` uses `crate::{path}`, which it may not (it may use: {allowed:?})"));
            }
            // Closed-loop execution runs policies; it never fits one.
            if stage == "closed_loop" && path == "phase_space::fit" {
                wrong.push(format!("src/{rel}:{line}: the closed loop uses the fit (crate::{path})"));
            }
        }
    }
    assert!(checked > 100, "only {checked} crate paths found: is the scan broken?");
    assert!(wrong.is_empty(), "imports against the pipeline's flow:\n{}", wrong.join("\n"));
}

#[test]
fn the_scan_finds_a_backward_import() {
    let text = "use crate::robot::Model;\nuse crate::experiments::Case; // late\n// crate::sweep in a comment\n";
    let paths: Vec<String> = crate_paths(text).into_iter().map(|(_, p)| p).collect();
    assert_eq!(paths, ["robot::Model", "experiments::Case"]);
}
