//! Each claim judged again by its own rule on other figures. On the method as printed: the ablation's runs
//! (`ablation`: every scaption recording at 1 kg, the method as printed and with each repair
//! added alone, beside the DMP) turned into Table III rows with the same paired bootstrap, then
//! the rule. The verdicts with each repair added alone say which repairs a verdict depends on.
//! Claims whose studies run our method only are not tested for the method as printed. The same
//! rules on Table III's evaluation rows judge each claim on the held-out recordings.
use super::{rules, Inputs, Judgement, Verdict, T3};
use crate::closed_loop::Metrics;
use crate::experiments::studies::ablation::{variants, AblationRun};
use crate::experiments::studies::table3::{bootstrap_ci, row_seed, METRICS};
use rand::SeedableRng;

/// The ablation's variant name of the method as printed, and of ours.
const PRINTED: &str = "as printed";
const OURS: &str = "ours (all)";

/// Table III rows (scaption, every subject) of `variant` among `runs`: its PSM against the DMP
/// on the same recordings, every metric of the table.
fn rows_of(runs: &[AblationRun], variant: &str) -> Vec<T3> {
    let pairs: Vec<(&Metrics, &Metrics)> = runs
        .iter()
        .filter(|r| r.variant == variant)
        .filter_map(|r| Some((r.psm.metrics.as_ref()?, r.dmp.metrics.as_ref()?)))
        .collect();
    let payload_kg = runs.iter().find(|r| r.variant == variant).map_or(f64::NAN, |r| r.psm.payload_kg);
    METRICS
        .iter()
        .filter_map(|(metric, _, value)| {
            let (p, d): (Vec<f64>, Vec<f64>) = pairs.iter().filter_map(|(p, d)| Some((value(p)?, value(d)?))).unzip();
            t3_row(metric, payload_kg, &p, &d, variant)
        })
        .collect()
}

/// The Table III row (scaption, every subject) of `metric` at `payload_kg` from paired values,
/// one PSM and one DMP value per recording, with the paired bootstrap on the row's own stream
/// (Table III's seed mixed with `stream` and the row's key: no row's interval moves when another
/// is added); none without values.
pub(super) fn t3_row(metric: &str, payload_kg: f64, p: &[f64], d: &[f64], stream: &str) -> Option<T3> {
    if p.is_empty() {
        return None;
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(row_seed("scaption", payload_kg, metric, stream));
    let (ci_low, ci_high) = bootstrap_ci(p, d, &mut rng);
    let (pm, dm) = (p.iter().sum::<f64>() / p.len() as f64, d.iter().sum::<f64>() / d.len() as f64);
    Some(T3 {
        motion: "scaption".into(),
        payload_kg,
        metric: metric.to_string(),
        subject: "all".into(),
        n: p.len(),
        psm_mean: pm,
        dmp_mean: dm,
        rel_diff: pm / dm - 1.0,
        ci_low,
        ci_high,
    })
}

/// The rule of the claim `id` on Table III rows `table3` alone; none for a claim whose rule
/// reads other studies.
pub(super) fn verdict_on(id: &str, table3: &[T3]) -> Option<(Verdict, String)> {
    let i = Inputs { table3, ..Inputs::empty() };
    let c = match id {
        "imitation-accuracy" => rules::imitation_accuracy(&i),
        "torque-equal-imitating" => rules::torque_equal_imitating(&i),
        _ => return None,
    };
    Some((c.verdict, c.finding))
}

/// Claim `id` judged on the method as printed.
pub(super) fn as_printed(id: &str, runs: &[AblationRun]) -> Judgement {
    let Some((verdict, finding)) = verdict_on(id, &rows_of(runs, PRINTED)) else {
        return Judgement {
            verdict: Verdict::NotTested,
            finding: "the study behind this claim runs our method only".into(),
        };
    };
    if runs.iter().all(|r| r.variant != PRINTED) {
        return Judgement { verdict: Verdict::NotTested, finding: "no ablation run".into() };
    }
    let printed = runs.iter().filter(|r| r.variant == PRINTED);
    let (n, reached, clamped) = printed.fold((0, 0, 0), |(n, g, c), r| {
        let m = r.psm.metrics.as_ref();
        (
            n + 1,
            g + usize::from(m.is_some_and(|m| m.time_to_goal_s.is_some())),
            c + usize::from(m.is_some_and(|m| m.saturations > 0)),
        )
    });
    let repairs = variants()
        .iter()
        .filter(|(v, _, _)| *v != PRINTED && *v != OURS)
        .filter_map(|(v, _, _)| {
            verdict_on(id, &rows_of(runs, v)).map(|(verdict, _)| format!("{v}: {}", verdict.word()))
        })
        .collect::<Vec<_>>()
        .join(", ");
    Judgement {
        verdict,
        finding: format!(
            "{finding} (at 1 kg only; the PSM reaches its goal in {reached} of {n} runs, {clamped} with motor clamps). With each repair added alone: {repairs}"
        ),
    }
}

/// Claim `id` judged on the evaluation recordings of the declared split: its rule on Table III's
/// `evaluation` rows (scaption of the subjects not tuned on); not tested for a claim whose study
/// runs the default recordings only.
pub(super) fn on_evaluation(id: &str, table3: &[T3]) -> Judgement {
    on_group(id, table3, "evaluation", "no evaluation rows in corpus/table3.csv")
}

/// Claim `id` judged on the derived recordings (cut, time-scaled, resampled, noisier, mirrored;
/// `demo::derive`) of the evaluation recordings: its rule on `table3_derived`'s
/// `evaluation-derived` rows, each (recording, kind) one unit of the bootstrap; not tested
/// without them or for a claim whose study runs the default recordings only.
pub(super) fn on_derived(id: &str, table3_derived: &[T3]) -> Judgement {
    let missing = "no evaluation-derived rows (run `validate --corpus data/ui-prmd/vicon --derive all --out results/corpus-derived`)";
    let mut j = on_group(id, table3_derived, "evaluation-derived", missing);
    if j.verdict != Verdict::NotTested {
        j.finding.push_str(" (corpus-derived/table3_derived.csv: the 'recordings' are each evaluation recording derived by each kind, one unit of the bootstrap each)");
    }
    j
}

/// Claim `id` judged by its rule on the rows of `group` among `table3` (read as every
/// recording's); `missing` says why when there are none.
fn on_group(id: &str, table3: &[T3], group: &str, missing: &str) -> Judgement {
    let rows: Vec<T3> =
        table3.iter().filter(|r| r.subject == group).map(|r| T3 { subject: "all".into(), ..r.clone() }).collect();
    match verdict_on(id, &rows) {
        Some(_) if rows.is_empty() => Judgement { verdict: Verdict::NotTested, finding: missing.into() },
        Some((verdict, finding)) => Judgement { verdict, finding },
        None => Judgement {
            verdict: Verdict::NotTested,
            finding: "the study behind this claim runs the repository's default recordings only".into(),
        },
    }
}
