//! `claims.json` and `claims.md`: the verdicts, their findings and figures as JSON and Markdown.
use super::{Claim, Judgement, Verdict};

/// `claims.json`.
pub fn claims_json(claims: &[Claim]) -> String {
    serde_json::to_string_pretty(&serde_json::json!({ "format": "psm-claims", "version": 1, "claims": claims }))
        .expect("serialisable")
}

/// The table of claims, verdicts and findings (claims.md's first table; docs/results.md).
pub fn claims_table(claims: &[Claim]) -> String {
    let mut s = String::from("| claim | paper | verdict | what we measured | on the evaluation recordings | under a plant the controller does not know | the method as printed |\n|---|---|---|---|---|---|---|\n");
    let cell = |j: &Option<Judgement>| j.as_ref().map_or("-".to_string(), bold);
    for c in claims {
        s.push_str(&format!(
            "| {} | {} | **{}** | {} | {} | {} | {} |\n",
            c.claim,
            c.paper,
            c.verdict.word(),
            c.finding,
            evaluation_cell(c),
            cell(&c.on_plant),
            cell(&c.as_printed)
        ));
    }
    s
}

/// The held-out cell: the evaluation recordings' verdict, and their derived recordings' where
/// they were measured.
fn evaluation_cell(c: &Claim) -> String {
    let mut s = c.on_evaluation.as_ref().map_or("-".to_string(), bold);
    if let Some(d) = c.on_derived.as_ref().filter(|d| d.verdict != Verdict::NotTested) {
        s.push_str(&format!(". Their derived recordings: {}", bold(d)));
    }
    s
}

/// A judgement in a table cell: the verdict in bold, then its figures.
fn bold(j: &Judgement) -> String {
    format!("**{}**: {}", j.verdict.word(), j.finding)
}

/// A judgement in words: the verdict and, in brackets, its figures.
fn judged(j: &Option<Judgement>) -> String {
    j.as_ref().map_or("-".to_string(), |p| format!("{} ({})", p.verdict.word(), p.finding))
}

/// `claims.md`.
pub fn claims_md(claims: &[Claim]) -> String {
    let mut s = String::from("# The paper's claims, measured (`cargo run --release --bin claims`)\n\nEach verdict follows from its rule on the figures named, which come from the files under `results/` (`validate` writes `summary.json`, `calibrated_limit.json` and `corpus/table3.csv`; `claims` the rest). Method and discussion: docs/results.md.\n\n");
    s.push_str(&claims_table(claims));
    s.push_str("\n## Rules and figures\n\n");
    for c in claims {
        s.push_str(&format!(
            "### {} (`{}`): {}\n\nRule: {}.\n\nOn the evaluation recordings: {}.\n\nOn their derived recordings: {}.\n\nUnder a plant the controller does not know: {}.\n\nThe method as printed: {}.\n\n| file | figure | value |\n|---|---|---|\n",
            c.claim,
            c.id,
            c.verdict.word(),
            c.rule,
            judged(&c.on_evaluation),
            judged(&c.on_derived),
            judged(&c.on_plant),
            judged(&c.as_printed)
        ));
        for e in &c.evidence {
            s.push_str(&format!("| `{}` | {} | {:.6} |\n", e.file, e.figure, e.value));
        }
        s.push('\n');
    }
    s
}
