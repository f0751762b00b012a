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
    ("closed_loop", &["error", "robot", "mujoco", "demo", "phase_space", "dmp"]),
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

/// The module of a source file (`experiments/case.rs` -> `experiments::case`, `sweep/mod.rs` ->
/// `sweep`).
fn module_of(rel: &str) -> Vec<String> {
    let mut parts: Vec<String> = rel.trim_end_matches(".rs").split('/').map(String::from).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The code of `text` without its comments (line comments; a `//` inside a string ends the line
/// early, which at worst hides a path, never invents one).
fn code_of(text: &str) -> String {
    text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
}

/// Every path of `use` trees in `code`, expanded (`use a::{b, c::{d}}` -> `a::b`, `a::c::d`), with
/// its line, and whether it is a `pub use`.
fn use_paths(code: &str) -> Vec<(usize, String, bool)> {
    fn expand(prefix: &str, tree: &str, out: &mut Vec<String>) {
        let tree = tree.trim();
        if let Some(open) = tree.find('{') {
            let head = tree[..open].trim().trim_end_matches("::");
            let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
            let base = if head.is_empty() { prefix.to_string() } else { join(prefix, head) };
            let (mut depth, mut start) = (0, 0);
            for (i, ch) in inner.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        expand(&base, &inner[start..i], out);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            expand(&base, &inner[start..], out);
        } else if !tree.is_empty() {
            let item = tree.split(" as ").next().unwrap_or(tree).trim();
            out.push(if item == "self" { prefix.to_string() } else { join(prefix, item) });
        }
    }
    fn join(a: &str, b: &str) -> String {
        if a.is_empty() {
            b.to_string()
        } else {
            format!("{a}::{b}")
        }
    }
    let mut found = Vec::new();
    let mut at = 0;
    while let Some(i) = code[at..].find("use ") {
        let start = at + i;
        let before = code[..start].chars().next_back();
        at = start + 4;
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        let Some(end) = code[at..].find(';') else { break };
        let line = code[..start].matches('\n').count() + 1;
        let public = code[..start].trim_end().ends_with("pub") || code[..start].trim_end().ends_with(')');
        let mut paths = Vec::new();
        expand("", &code[at..at + end], &mut paths);
        found.extend(paths.into_iter().map(|p| (line, p, public)));
        at += end;
    }
    found
}

/// Every `crate::`/`super::` path written in code outside `use` (`super::plots::joints(...)`),
/// with its line.
fn inline_paths(code: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (k, line) in code.lines().enumerate() {
        if line.trim_start().starts_with("use ") || line.trim_start().starts_with("pub use ") {
            continue;
        }
        let mut rest = line;
        while let Some(i) = rest.find("crate::").into_iter().chain(rest.find("super::")).min() {
            let before = rest[..i].chars().next_back();
            let tail = &rest[i..];
            let path: String =
                tail.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':').collect();
            if !before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':') {
                found.push((k + 1, path.trim_end_matches(':').to_string()));
            }
            rest = &tail[path.len().max(1)..];
        }
    }
    found
}

/// The edges between modules of the sources `files` (path under `src/`, text): each import of
/// `crate::` or `super::` (or, in a `mod.rs`, of a child) resolved to the module that defines the
/// item (through a parent's `pub use` of a child), with the file and line. Edges between a module
/// and one of its ancestors are left out: a parent declares and re-exports its children.
fn module_edges(files: &[(String, String)]) -> Vec<(Vec<String>, Vec<String>, String)> {
    let modules: Vec<Vec<String>> = files.iter().map(|(rel, _)| module_of(rel)).collect();
    let is_module = |m: &[String]| modules.iter().any(|x| x.as_slice() == m);
    // A parent's re-exports: (parent, item) -> child module.
    let mut reexports: Vec<(Vec<String>, String, Vec<String>)> = Vec::new();
    for (rel, text) in files {
        if !rel.ends_with("mod.rs") {
            continue;
        }
        let parent = module_of(rel);
        for (_, path, public) in use_paths(&code_of(text)) {
            let segs: Vec<&str> = path.split("::").collect();
            if public && segs.len() >= 2 && !["crate", "super", "self"].contains(&segs[0]) {
                let child: Vec<String> = parent.iter().cloned().chain([segs[0].to_string()]).collect();
                reexports.push((parent.clone(), segs[segs.len() - 1].to_string(), child));
            }
        }
    }
    let resolve = |from: &[String], is_mod_rs: bool, path: &str| -> Option<Vec<String>> {
        let segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
        let mut base: Vec<String> = match segs.first() {
            Some(&"crate") => Vec::new(),
            Some(&"super") => {
                let mut b = from.to_vec();
                b.pop();
                b
            }
            Some(&"self") => from.to_vec(),
            // A child of a `mod.rs` named without a prefix.
            Some(first) if is_mod_rs && is_module(&[from, &[first.to_string()]].concat()) => from.to_vec(),
            _ => return None,
        };
        let mut rest = if matches!(segs.first(), Some(&"crate") | Some(&"super") | Some(&"self")) {
            &segs[1..]
        } else {
            &segs[..]
        };
        while let Some((&"super", tail)) = rest.split_first() {
            base.pop();
            rest = tail;
        }
        for s in rest {
            let next: Vec<String> = base.iter().cloned().chain([s.to_string()]).collect();
            if is_module(&next) {
                base = next;
            } else {
                if let Some((_, _, child)) = reexports.iter().find(|(p, item, _)| *p == base && item == s) {
                    base = child.clone();
                }
                break;
            }
        }
        Some(base)
    };
    let mut edges = Vec::new();
    for (rel, text) in files {
        let from = module_of(rel);
        let code = code_of(text);
        let paths = use_paths(&code).into_iter().map(|(l, p, _)| (l, p)).chain(inline_paths(&code));
        for (line, path) in paths {
            let Some(to) = resolve(&from, rel.ends_with("mod.rs"), &path) else { continue };
            if to.is_empty() || to.starts_with(&from) || from.starts_with(&to) {
                continue;
            }
            edges.push((from.clone(), to, format!("src/{rel}:{line}: {path}")));
        }
    }
    edges
}

/// Every import circle among the modules of `files`: each as the modules around it, with the
/// file and line of each edge.
fn import_circles(files: &[(String, String)]) -> Vec<String> {
    let edges = module_edges(files);
    let mut nodes: Vec<Vec<String>> = edges.iter().flat_map(|(a, b, _)| [a.clone(), b.clone()]).collect();
    nodes.sort();
    nodes.dedup();
    let id = |m: &Vec<String>| nodes.binary_search(m).unwrap();
    let mut next: Vec<Vec<(usize, &str)>> = vec![Vec::new(); nodes.len()];
    for (a, b, at) in &edges {
        if !next[id(a)].iter().any(|(t, _)| *t == id(b)) {
            next[id(a)].push((id(b), at));
        }
    }
    // A circle through each node, found by a breadth-first search back to it; each circle once.
    let mut circles: Vec<(Vec<usize>, String)> = Vec::new();
    for start in 0..nodes.len() {
        let mut came: Vec<Option<(usize, &str)>> = vec![None; nodes.len()];
        let mut queue = std::collections::VecDeque::from([start]);
        let mut closing = None;
        'search: while let Some(n) = queue.pop_front() {
            for &(t, at) in &next[n] {
                if t == start {
                    closing = Some((n, at));
                    break 'search;
                }
                if came[t].is_none() && t != start {
                    came[t] = Some((n, at));
                    queue.push_back(t);
                }
            }
        }
        let Some((mut n, at)) = closing else { continue };
        let mut ring = vec![(start, at.to_string())];
        while n != start {
            let (p, at) = came[n].unwrap();
            ring.push((n, at.to_string()));
            n = p;
        }
        ring.reverse();
        let mut key: Vec<usize> = ring.iter().map(|(n, _)| *n).collect();
        key.sort();
        if circles.iter().any(|(k, _)| *k == key) {
            continue;
        }
        // Each entry is a module and the import that leads into it from the one before.
        let text = ring
            .iter()
            .fold(nodes[start].join("::"), |text, (n, at)| format!("{text} -> {} [{at}]", nodes[*n].join("::")));
        circles.push((key, text));
    }
    circles.into_iter().map(|(_, t)| t).collect()
}

fn sources() -> Vec<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files
        .into_iter()
        .filter_map(|f| {
            let rel = f.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
            (!rel.starts_with("bin/") && rel != "lib.rs").then(|| (rel, std::fs::read_to_string(&f).unwrap()))
        })
        .collect()
}

#[test]
fn no_module_imports_itself_in_a_circle() {
    let files = sources();
    let edges = module_edges(&files);
    assert!(edges.len() > 200, "only {} module edges found: is the scan broken?", edges.len());
    let circles = import_circles(&files);
    assert!(circles.is_empty(), "import circles ({}):\n{}", circles.len(), circles.join("\n"));
}

#[test]
fn the_scan_finds_a_circle_through_super_and_a_re_export() {
    let file = |rel: &str, text: &str| (rel.to_string(), text.to_string());
    let files = [
        file("a/mod.rs", "pub mod b;\npub mod c;\npub use c::Thing;\n"),
        file("a/b.rs", "use super::{Thing, other};\n"),
        file("a/c.rs", "fn f() { super::b::g(); }\n"),
        file("a/other.rs", ""),
        file("d.rs", "use crate::a::b;\n"),
    ];
    let circles = import_circles(&files);
    assert_eq!(circles.len(), 1, "{circles:?}");
    assert!(circles[0].contains("a::b") && circles[0].contains("a::c"), "{circles:?}");
    assert!(circles[0].contains("src/a/c.rs:1") && circles[0].contains("src/a/b.rs:1"), "{circles:?}");
    // Without the edge back, no circle.
    let acyclic = [file("a/mod.rs", "pub mod b;\npub mod c;\n"), file("a/b.rs", "use super::c;\n"), file("a/c.rs", "")];
    assert!(import_circles(&acyclic).is_empty());
}

/// The longest a source file may be [lines]: a file longer than this holds more than one concept.
const MAX_FILE_LINES: usize = 450;
/// The longest a function may be [lines, its first line to its closing brace]: a longer one does
/// more than one thing.
const MAX_FN_LINES: usize = 80;

/// Every file of `files` longer than `max` lines, with its length.
fn long_files(files: &[(String, String)], max: usize) -> Vec<String> {
    files
        .iter()
        .map(|(rel, text)| (rel, text.lines().count()))
        .filter(|(_, n)| *n > max)
        .map(|(rel, n)| format!("src/{rel}: {n} lines"))
        .collect()
}

/// Every function of `files` longer than `max` lines: from its `fn` line to the first line after
/// it that is its indentation and `}` (rustfmt's layout), with its file, line and length.
fn long_functions(files: &[(String, String)], max: usize) -> Vec<String> {
    let mut out = Vec::new();
    for (rel, text) in files {
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let code = line.trim_start();
            let indent = &line[..line.len() - code.len()];
            let after_qualifiers = ["pub(crate) ", "pub(super) ", "pub ", "const ", "unsafe ", "async "]
                .iter()
                .fold(code, |c, q| c.strip_prefix(q).unwrap_or(c));
            let Some(rest) = after_qualifiers.strip_prefix("fn ") else { continue };
            let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            let close = format!("{indent}}}");
            // A declaration without a body (a trait's) ends at its `;` before any `{`.
            let body = lines[i..].iter().position(|l| l.contains('{') || l.trim_end().ends_with(';'));
            if body.is_none_or(|b| !lines[i + b].contains('{')) || line.trim_end().ends_with('}') {
                continue;
            }
            if let Some(end) = lines[i + 1..].iter().position(|l| *l == close) {
                let n = end + 2;
                if n > max {
                    out.push(format!("src/{rel}:{}: fn {name}, {n} lines", i + 1));
                }
            }
        }
    }
    out
}

#[test]
fn no_source_file_is_longer_than_450_lines() {
    let long = long_files(&sources(), MAX_FILE_LINES);
    assert!(long.is_empty(), "files over {MAX_FILE_LINES} lines (split them by concept):\n{}", long.join("\n"));
}

#[test]
fn no_function_is_longer_than_80_lines() {
    let long = long_functions(&sources(), MAX_FN_LINES);
    assert!(long.is_empty(), "functions over {MAX_FN_LINES} lines (split them by step):\n{}", long.join("\n"));
}

/// The controls: a file one line over the bound and a function one line over it are found (with
/// where they are); at the bound, neither is.
#[test]
fn the_length_checks_find_what_is_too_long() {
    let file = |rel: &str, text: String| (rel.to_string(), text);
    let body = |n: usize| "    let x = 1;\n".repeat(n);
    // A function of 80 lines: its `fn` line, 78 lines of body and its brace.
    let at_bound = format!("/// Doc.\npub fn short() {{\n{}}}\n", body(MAX_FN_LINES - 2));
    let over = format!("impl A {{\n    pub(crate) fn long(&self) -> u8 {{\n{}    }}\n}}\n", body(MAX_FN_LINES - 1));
    let trait_decl = "trait T {\n    fn f(&self);\n}\n".to_string();
    let files = [file("a.rs", at_bound.clone()), file("b.rs", over), file("c.rs", trait_decl)];
    let found = long_functions(&files, MAX_FN_LINES);
    assert_eq!(found, vec![format!("src/b.rs:2: fn long, {} lines", MAX_FN_LINES + 1)]);
    let lines = |n: usize| "//\n".repeat(n);
    let files = [file("ok.rs", lines(MAX_FILE_LINES)), file("long.rs", lines(MAX_FILE_LINES + 1))];
    assert_eq!(long_files(&files, MAX_FILE_LINES), vec![format!("src/long.rs: {} lines", MAX_FILE_LINES + 1)]);
}

/// Inside `experiments/`, the roles in order: running a case, the studies (which run cases), the
/// outputs (which write what both leave). A role uses only the roles before it.
const ROLES: [&str; 3] = ["run", "studies", "outputs"];

/// Every edge of `edges` from an `experiments` role to a later one, with its file and line.
fn role_violations(edges: &[(Vec<String>, Vec<String>, String)]) -> Vec<String> {
    let role =
        |m: &[String]| (m.len() >= 2 && m[0] == "experiments").then(|| ROLES.iter().position(|r| *r == m[1])).flatten();
    edges
        .iter()
        .filter_map(|(from, to, at)| match (role(from), role(to)) {
            (Some(a), Some(b)) if b > a => {
                Some(format!("{at}: `{}` uses `{}`, a later role", from.join("::"), to.join("::")))
            }
            _ => None,
        })
        .collect()
}

#[test]
fn the_experiments_roles_import_one_way() {
    let wrong = role_violations(&module_edges(&sources()));
    assert!(wrong.is_empty(), "imports against the roles {ROLES:?}:\n{}", wrong.join("\n"));
    // The control: a study that writes a plot.
    let file = |rel: &str, text: &str| (rel.to_string(), text.to_string());
    let files = [
        file("experiments/mod.rs", "pub mod outputs;\npub mod studies;\n"),
        file("experiments/outputs/mod.rs", "pub mod plots;\n"),
        file("experiments/outputs/plots.rs", ""),
        file("experiments/studies/mod.rs", "pub mod limits;\n"),
        file("experiments/studies/limits.rs", "use crate::experiments::outputs::plots;\n"),
    ];
    let found = role_violations(&module_edges(&files));
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(found[0].contains("src/experiments/studies/limits.rs:1"), "{found:?}");
}
