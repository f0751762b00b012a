//! Table III at scale: over every recording of a corpus run, per movement and payload, PSM
//! against the DMP on the same file: the mean and median of each metric, and the paired relative
//! difference `rel_diff = mean(PSM) / mean(DMP) - 1` with a 95% percentile bootstrap interval
//! (the recordings resampled with replacement, PSM and DMP of a recording kept together;
//! [`BOOTSTRAP_RESAMPLES`], fixed seed [`BOOTSTRAP_SEED`], so a rerun gives the same figures),
//! per subject and over all subjects. `table3.csv` and `table3.md` (docs/results.md).
use std::collections::BTreeMap;

use rand::{Rng, SeedableRng};

use super::corpus_run::CorpusRow;
use super::stats::{mean, median};
use crate::closed_loop::metrics::peak;
use crate::closed_loop::Metrics;
use crate::demo::corpus::{movement_of as movement, subject_of as subject};
use crate::experiments::run::paper::PAPER_TABLE_III;
use crate::experiments::run::run_key::Controller;

/// Bootstrap resamples per interval.
pub const BOOTSTRAP_RESAMPLES: usize = 10_000;
/// Seed of the bootstrap's generators (ChaCha8), mixed with each row's key.
pub const BOOTSTRAP_SEED: u64 = 20_261_216;

/// A metric of the table: name, unit, value of a run.
pub type Metric = (&'static str, &'static str, fn(&Metrics) -> Option<f64>);

/// The metrics of the table: name (the CSV's `metric`), unit, and the value of a run (`None`:
/// the run has none, e.g. a goal never reached).
pub const METRICS: [Metric; 6] = [
    ("mean_sq_torque", "N^2 m^2", |m| Some(m.mean_sq_torque_norm)),
    ("peak_torque", "N m", |m| Some(peak(m))),
    ("path_error", "rad", |m| Some(m.path_error_mean_rad)),
    ("window_path_error", "rad", |m| Some(m.window_path_error_mean_rad)),
    ("tracking_by_time", "rad", |m| Some(m.tracking_rms_rad)),
    ("time_to_goal", "s", |m| m.time_to_goal_s),
];

/// One row of table3.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct Table3Row {
    /// The movement (`scaption`, or the UI-PRMD movement code of the file name).
    pub motion: String,
    /// Payload [kg].
    pub payload_kg: f64,
    /// The metric (one of [`METRICS`]).
    pub metric: &'static str,
    /// The subject (`s01`, ...), a part of the declared split (`tuning`, `evaluation`) or `all`.
    pub subject: String,
    /// Recordings with both runs and the metric.
    pub n: usize,
    /// Mean of the metric over the PSM runs.
    pub psm_mean: f64,
    /// Mean over the DMP runs.
    pub dmp_mean: f64,
    /// Medians of the same.
    pub psm_median: f64,
    /// See `psm_median`.
    pub dmp_median: f64,
    /// psm_mean / dmp_mean - 1.
    pub rel_diff: f64,
    /// 2.5% and 97.5% percentiles of rel_diff over the bootstrap resamples.
    pub ci_low: f64,
    /// See `ci_low`.
    pub ci_high: f64,
}

/// The paired bootstrap interval of mean(psm) / mean(dmp) - 1 (pairs resampled together).
pub fn bootstrap_ci(psm: &[f64], dmp: &[f64], rng: &mut rand_chacha::ChaCha8Rng) -> (f64, f64) {
    let n = psm.len();
    let mut stats: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| {
            let (mut a, mut b) = (0.0, 0.0);
            for _ in 0..n {
                let i = rng.gen_range(0..n);
                a += psm[i];
                b += dmp[i];
            }
            a / b - 1.0
        })
        .collect();
    stats.sort_by(f64::total_cmp);
    let at = |p: f64| stats[((p * (BOOTSTRAP_RESAMPLES - 1) as f64).round() as usize).min(BOOTSTRAP_RESAMPLES - 1)];
    (at(0.025), at(0.975))
}

/// The bootstrap seed of one row: [`BOOTSTRAP_SEED`] mixed with the FNV-1a hash of its key.
pub fn row_seed(motion: &str, payload_kg: f64, metric: &str, subject: &str) -> u64 {
    let key = format!("{motion}|{payload_kg:?}|{metric}|{subject}");
    let hash = key.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
    BOOTSTRAP_SEED ^ hash
}

/// A recording's PSM and DMP metrics.
type Pair<'a> = (Option<&'a Metrics>, Option<&'a Metrics>);
/// The units of one movement and payload: each unit's pair and the groups it counts in.
type Units<'a> = BTreeMap<String, (Pair<'a>, Vec<String>)>;

/// The rows: per movement, payload and metric, every subject then `all` (the recordings as
/// recorded among `rows`).
pub fn table3(rows: &[CorpusRow]) -> Vec<Table3Row> {
    let recorded: Vec<&CorpusRow> = rows.iter().filter(|r| r.derived.is_none()).collect();
    table3_by(&recorded, &|r| r.recording.clone(), &|r| {
        vec![subject(&r.recording), crate::demo::corpus::part_of(&r.recording).to_string(), "all".into()]
    })
}

/// The same over the derived recordings among `rows`: each (recording, kind) one unit of the
/// bootstrap, grouped by the part of the recording it was derived from (`tuning-derived`,
/// `evaluation-derived`) and all of them (`derived`).
pub fn table3_derived(rows: &[CorpusRow]) -> Vec<Table3Row> {
    let derived: Vec<&CorpusRow> = rows.iter().filter(|r| r.derived.is_some()).collect();
    table3_by(&derived, &|r| format!("{}~{}", r.recording, r.derived.as_deref().unwrap_or("")), &|r| {
        vec![format!("{}-derived", crate::demo::corpus::part_of(&r.recording)), "derived".into()]
    })
}

/// The pooled groups, in the order rows are written after the subjects'.
const POOLED: [&str; 6] = ["tuning", "evaluation", "all", "tuning-derived", "evaluation-derived", "derived"];

/// Table III over `rows`, each `unit` one pair of the bootstrap, counted in each of its `keys`.
fn table3_by(
    rows: &[&CorpusRow],
    unit: &dyn Fn(&CorpusRow) -> String,
    keys: &dyn Fn(&CorpusRow) -> Vec<String>,
) -> Vec<Table3Row> {
    // (movement, payload bits) -> unit -> ((psm, dmp), its keys)
    let mut groups: BTreeMap<(&'static str, u64), Units> = BTreeMap::new();
    for r in rows {
        let e = groups
            .entry((movement(&r.recording), r.run.payload_kg.to_bits()))
            .or_default()
            .entry(unit(r))
            .or_insert_with(|| (Pair::default(), keys(r)));
        match r.run.controller {
            Controller::Psm => e.0 .0 = r.run.metrics.as_ref(),
            Controller::Dmp => e.0 .1 = r.run.metrics.as_ref(),
            Controller::Reference => {}
        }
    }
    let mut out = Vec::new();
    for ((motion, kg), units) in &groups {
        let payload_kg = f64::from_bits(*kg);
        for (metric, _, value) in METRICS {
            let mut by_key: BTreeMap<String, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
            for ((p, d), unit_keys) in units.values() {
                if let (Some(p), Some(d)) = (p.and_then(value), d.and_then(value)) {
                    for key in unit_keys {
                        let e = by_key.entry(key.clone()).or_default();
                        e.0.push(p);
                        e.1.push(d);
                    }
                }
            }
            // Subjects, then the pooled groups.
            let mut order: Vec<String> = by_key.keys().filter(|k| !POOLED.contains(&k.as_str())).cloned().collect();
            order.extend(POOLED.iter().filter(|g| by_key.contains_key(**g)).map(|g| g.to_string()));
            for key in order {
                let Some((p, d)) = by_key.get(&key) else { continue };
                out.push(row(motion, payload_kg, metric, key, p, d));
            }
        }
    }
    out
}

/// One row over paired values `p`, `d`, with its bootstrap on its own stream (a row's interval
/// does not move when others are added).
fn row(motion: &str, payload_kg: f64, metric: &'static str, key: String, p: &[f64], d: &[f64]) -> Table3Row {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(row_seed(motion, payload_kg, metric, &key));
    let (ci_low, ci_high) = bootstrap_ci(p, d, &mut rng);
    let (pm, dm) = (mean(p), mean(d));
    Table3Row {
        motion: motion.to_string(),
        payload_kg,
        metric,
        subject: key,
        n: p.len(),
        psm_mean: pm,
        dmp_mean: dm,
        psm_median: median(p).unwrap_or(f64::NAN),
        dmp_median: median(d).unwrap_or(f64::NAN),
        rel_diff: pm / dm - 1.0,
        ci_low,
        ci_high,
    }
}

/// `table3.csv`: the comparison's columns first, then metric, subject and the medians.
pub fn table3_csv(rows: &[Table3Row]) -> String {
    let mut s = String::from(
        "motion,payload_kg,n,psm_mean,dmp_mean,rel_diff,ci_low,ci_high,metric,subject,psm_median,dmp_median\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{},{:?},{},{:?},{:?},{:?},{:?},{:?},{},{},{:?},{:?}\n",
            r.motion,
            r.payload_kg,
            r.n,
            r.psm_mean,
            r.dmp_mean,
            r.rel_diff,
            r.ci_low,
            r.ci_high,
            r.metric,
            r.subject,
            r.psm_median,
            r.dmp_median
        ));
    }
    s
}

fn pct(x: f64) -> String {
    format!("{:+.1}%", 100.0 * x)
}

/// The overall table (every movement, payload and metric over all subjects, the paper's Table III
/// beside the mean squared torque of scaption) and the per-subject table of the mean squared
/// torque: what `table3.md` holds and `validate` writes into docs/results.md.
pub fn table3_md(rows: &[Table3Row]) -> String {
    let mut s = String::from("| motion | payload | metric | n | PSM mean | DMP mean | PSM median | DMP median | PSM vs DMP (95% CI) | paper PSM vs DMP |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows.iter().filter(|r| r.subject == "all") {
        let unit = METRICS.iter().find(|m| m.0 == r.metric).map_or("", |m| m.1);
        let paper = PAPER_TABLE_III
            .iter()
            .find(|p| p.0 == r.motion && p.1 == r.payload_kg && r.metric == "mean_sq_torque")
            .map_or("-".to_string(), |p| format!("{:.1} vs {:.1} ({})", p.2, p.3, pct(p.2 / p.3 - 1.0)));
        s.push_str(&format!(
            "| {} | {} kg | {} [{unit}] | {} | {:.4} | {:.4} | {:.4} | {:.4} | {} ({} .. {}) | {paper} |\n",
            r.motion,
            r.payload_kg,
            r.metric,
            r.n,
            r.psm_mean,
            r.dmp_mean,
            r.psm_median,
            r.dmp_median,
            pct(r.rel_diff),
            pct(r.ci_low),
            pct(r.ci_high)
        ));
    }
    s.push_str("\nPer subject, mean ||tau||^2 [N^2 m^2]:\n\n| motion | payload | subject | n | PSM mean | DMP mean | PSM vs DMP (95% CI) |\n|---|---|---|---|---|---|---|\n");
    for r in rows.iter().filter(|r| r.metric == "mean_sq_torque") {
        s.push_str(&format!(
            "| {} | {} kg | {} | {} | {:.1} | {:.1} | {} ({} .. {}) |\n",
            r.motion,
            r.payload_kg,
            r.subject,
            r.n,
            r.psm_mean,
            r.dmp_mean,
            pct(r.rel_diff),
            pct(r.ci_low),
            pct(r.ci_high)
        ));
    }
    s
}
