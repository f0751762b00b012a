//! The paper's claims, each with a verdict from a rule on measured figures, and the files the
//! figures come from: Table III over the corpus (`corpus/table3.csv`, from `validate`), the default
//! experiments (`summary.json`, `calibrated_limit.json`, from `validate`), and what the `claims`
//! command measures (`limits/lowest_limits.csv`, `coriolis_speed.csv`, `perturbation.csv`).
//! `claims.json` and `claims.md` (docs/results.md). The rules are in [`judge`]; each states its
//! threshold in the claim's `rule`.
use std::path::Path;

use serde::Serialize;

mod again;
mod limits_again;
mod optimising;
mod payload;
mod plant;
mod recovery;
mod report;
pub use payload::{judge_refit, RefitJudgement};
pub use plant::{plant_rows, plant_runs, PlantRun};
pub use recovery::{judge_holds, recovered, HoldJudgement, Recovery, SKIP_MARGIN};
pub use report::{claims_json, claims_md, claims_table};
mod rules;

use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{RunSummary, SummaryRow};
use crate::experiments::run::run_key::Controller;
use crate::experiments::studies::ablation::AblationRun;
use crate::experiments::studies::coriolis_speed::SpeedRow;
use crate::experiments::studies::hold::HoldRow;
use crate::experiments::studies::limits::{CalibratedRecord, LowestLimit, RetimedRow};
use crate::experiments::studies::optimising::{Method, OptimisingRow};
use crate::experiments::studies::payload_refit::RefitRow;
use crate::experiments::studies::perturbation::PushRow;
use crate::experiments::studies::plant_trials::TrialRow;

/// One figure behind a verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Evidence {
    /// The file under results/ it comes from.
    pub file: String,
    /// What it is.
    pub figure: String,
    /// Its value.
    pub value: f64,
}

/// A verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The figures meet the claim.
    Reproduced,
    /// They meet part of it.
    Partly,
    /// They contradict it.
    Refuted,
    /// No figure measures it.
    NotTested,
}

impl Verdict {
    pub(super) fn word(self) -> &'static str {
        match self {
            Self::Reproduced => "reproduced",
            Self::Partly => "partly",
            Self::Refuted => "refuted",
            Self::NotTested => "not tested",
        }
    }
}

/// One claim of the paper.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// Short key.
    pub id: &'static str,
    /// The claim, in the paper's terms.
    pub claim: &'static str,
    /// The paper's own figure.
    pub paper: &'static str,
    /// The verdict.
    pub verdict: Verdict,
    /// The rule that gave it.
    pub rule: &'static str,
    /// What the figures say, in words.
    pub finding: String,
    /// The figures.
    pub evidence: Vec<Evidence>,
    /// The same rule on the method as printed (`printed`), set by [`judge`].
    pub as_printed: Option<Judgement>,
    /// The same rule on the evaluation recordings of the declared split only, set by [`judge`].
    pub on_evaluation: Option<Judgement>,
    /// The same rule on the derived recordings of the evaluation recordings
    /// ([`Inputs::table3_derived`]), set by [`judge`].
    pub on_derived: Option<Judgement>,
    /// The same rule under a plant the controller does not know ([`Inputs::plant`]), set by
    /// [`judge`].
    pub on_plant: Option<Judgement>,
}

/// A claim judged again on other figures (the method as printed, the evaluation recordings).
#[derive(Debug, Clone, Serialize)]
pub struct Judgement {
    /// The verdict (not tested where no study measures those figures).
    pub verdict: Verdict,
    /// What the figures say (for the method as printed, also the verdicts with each repair
    /// added alone).
    pub finding: String,
}

impl Judgement {
    /// A rule's verdict and figures on the study `what` names (prefixed to the figures); not
    /// tested, "not measured", without runs.
    pub(super) fn on(what: &str, (verdict, finding): (Verdict, String)) -> Judgement {
        match verdict {
            Verdict::NotTested => Judgement { verdict, finding: format!("{what}: not measured") },
            _ => Judgement { verdict, finding: format!("{what}: {finding}") },
        }
    }
}

/// One row of `corpus/table3.csv` as the claims read it.
#[derive(Debug, Clone)]
pub struct T3 {
    /// Movement.
    pub motion: String,
    /// Payload [kg].
    pub payload_kg: f64,
    /// Metric.
    pub metric: String,
    /// Subject, part of the split (`tuning`, `evaluation`) or `all`.
    pub subject: String,
    /// Recordings.
    pub n: usize,
    /// Means.
    pub psm_mean: f64,
    /// See `psm_mean`.
    pub dmp_mean: f64,
    /// PSM / DMP - 1 and its interval.
    pub rel_diff: f64,
    /// See `rel_diff`.
    pub ci_low: f64,
    /// See `rel_diff`.
    pub ci_high: f64,
}

/// Reads `table3.csv` text (the columns of `table3::table3_csv`); the error names the line.
pub fn read_table3(text: &str, file: &Path) -> Result<Vec<T3>, ExperimentError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        let num = |k: usize| -> Result<f64, ExperimentError> {
            c.get(k).and_then(|v| v.parse().ok()).ok_or_else(|| {
                ExperimentError::results(file, format!("line {}: column {} is not a number", i + 1, k + 1))
            })
        };
        if c.len() < 10 {
            return Err(ExperimentError::results(
                file,
                format!(
                    "line {}: {} columns, expected 12 (rerun `cargo run --release --bin validate`)",
                    i + 1,
                    c.len()
                ),
            ));
        }
        out.push(T3 {
            motion: c[0].into(),
            payload_kg: num(1)?,
            n: num(2)? as usize,
            psm_mean: num(3)?,
            dmp_mean: num(4)?,
            rel_diff: num(5)?,
            ci_low: num(6)?,
            ci_high: num(7)?,
            metric: c[8].into(),
            subject: c[9].into(),
        });
    }
    Ok(out)
}

/// What the claims are judged on.
pub struct Inputs<'a> {
    /// `corpus/table3.csv`.
    pub table3: &'a [T3],
    /// `corpus-derived/table3_derived.csv`: Table III over the derived recordings of the full
    /// `--derive all` run (empty: not measured).
    pub table3_derived: &'a [T3],
    /// `summary.json`'s runs (validate's default experiments).
    pub summary: &'a [SummaryRow],
    /// `calibrated_limit.json` (none: not measured).
    pub calibrated: Option<&'a CalibratedRecord>,
    /// The lowest feasible limits, one per recording (recording name, result).
    pub lowest: &'a [(String, LowestLimit)],
    /// `coriolis_speed.csv`'s rows.
    pub coriolis: &'a [SpeedRow],
    /// The Coriolis study on an evaluation recording (its name, `coriolis_speed_evaluation.csv`'s
    /// rows; empty: not measured).
    pub coriolis_evaluation: (&'a str, &'a [SpeedRow]),
    /// The Coriolis study of the method as printed (eq. 11 against it with the full model only,
    /// `coriolis_speed_printed.csv`; empty: not measured).
    pub coriolis_printed: &'a [SpeedRow],
    /// `perturbation.csv`'s rows.
    pub pushes: &'a [PushRow],
    /// `hold.csv`'s rows.
    pub holds: &'a [HoldRow],
    /// The same pushes and holds on an evaluation recording (its name; `perturbation_evaluation.csv`,
    /// `hold_evaluation.csv`; empty: not measured).
    pub recovery_evaluation: (&'a str, Recovery<'a>),
    /// The same pushes and holds of the method as printed's PSM on the default recording
    /// (`perturbation_printed.csv`, `hold_printed.csv`; empty: not measured).
    pub recovery_printed: Recovery<'a>,
    /// The same pushes and holds on seeded draws of [`Inputs::plant`]'s plant, on the first
    /// evaluation recording (its name; `plant/perturbation.csv`, `plant/hold.csv`; empty: not
    /// measured).
    pub recovery_plant: (&'a str, Recovery<'a>),
    /// `payload_refit.csv`'s rows.
    pub refit: &'a [RefitRow],
    /// The same study on an evaluation recording (its name, `payload_refit_evaluation.csv`'s
    /// rows; empty: not measured).
    pub refit_evaluation: (&'a str, &'a [RefitRow]),
    /// The same study for the method as printed's PSM on the default recording under our PSM's
    /// limit (`payload_refit_printed.csv`; empty: not measured).
    pub refit_printed: &'a [RefitRow],
    /// The method as printed's PSM on the calibrated case (`limits/printed.csv`; none: not
    /// measured).
    pub limit_printed: Option<&'a RunSummary>,
    /// The ablation's runs (the method as printed and with each repair, 1 kg, every scaption
    /// recording).
    pub ablation: &'a [AblationRun],
    /// `limits/toppra.csv`'s rows (`scripts/compare-toppra.sh`; empty: not measured).
    pub retimed: &'a [RetimedRow],
    /// The pure-imitation (weight-0) PSM on the pour, per payload, from the trade-off
    /// (`tradeoff/pour.csv`, `tradeoff/pour-1kg.csv`): the control of the optimising claim.
    pub imitation_pour: &'a [ImitationPour],
    /// The plant the corpus claims are judged under too (its name), and its runs: every scaption
    /// recording at 0 and 1 kg on seeded draws (empty: not measured).
    pub plant: (&'a str, &'a [PlantRun]),
    /// The calibrated case (`calibrated_limit.json`'s recording, payload and limit) on seeded
    /// draws of the same plant (`plant/limits.csv`; empty: not measured).
    pub limit_plant: &'a [TrialRow],
    /// The Coriolis study on the first evaluation recording under draws of the plant: its name for them and
    /// each draw's rows (`plant/coriolis_speed.csv`; empty: not measured).
    pub coriolis_plant: (&'a str, &'a [Vec<SpeedRow>]),
    /// The payload study on the first evaluation recording under draws of the plant: its name for them and
    /// the rows (`plant/payload_refit.csv`; empty: not measured).
    pub refit_plant: (&'a str, &'a [RefitRow]),
    /// The optimising claim on the evaluation recordings: its name for them and the rows, ours and
    /// the method as printed (`optimising.csv`; empty: not measured).
    pub optimising_evaluation: (&'a str, &'a [OptimisingRow]),
    /// The same on draws of the plant (`plant/optimising.csv`; empty: not measured).
    pub optimising_plant: (&'a str, &'a [OptimisingRow]),
}

impl Inputs<'_> {
    /// No figures at all: every claim not tested (a start for inputs with a few figures set).
    pub fn empty() -> Self {
        Inputs {
            table3: &[],
            table3_derived: &[],
            summary: &[],
            calibrated: None,
            lowest: &[],
            coriolis: &[],
            coriolis_evaluation: ("", &[]),
            coriolis_printed: &[],
            pushes: &[],
            holds: &[],
            recovery_evaluation: ("", Recovery::default()),
            recovery_printed: Recovery::default(),
            recovery_plant: ("", Recovery::default()),
            refit: &[],
            refit_evaluation: ("", &[]),
            refit_printed: &[],
            limit_printed: None,
            ablation: &[],
            retimed: &[],
            imitation_pour: &[],
            plant: ("yumi", &[]),
            limit_plant: &[],
            refit_plant: ("", &[]),
            coriolis_plant: ("", &[]),
            optimising_evaluation: ("", &[]),
            optimising_plant: ("", &[]),
        }
    }
}

/// The weight-0 PSM (pure imitation, no torque or jerk term) on the synthetic pour, beside the
/// DMP, at one payload: what the PSM saves without optimising.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImitationPour {
    /// Payload [kg].
    pub payload_kg: f64,
    /// The weight-0 PSM's mean ||tau||^2 [N^2 m^2].
    pub psm_msq: f64,
    /// The DMP's on the same pour [N^2 m^2].
    pub dmp_msq: f64,
}

const T3_FILE: &str = "corpus/table3.csv";

fn ev(file: &str, figure: impl Into<String>, value: f64) -> Evidence {
    Evidence { file: file.into(), figure: figure.into(), value }
}

fn t3<'a>(rows: &'a [T3], metric: &str, kg: f64) -> Option<&'a T3> {
    rows.iter().find(|r| r.motion == "scaption" && r.metric == metric && r.subject == "all" && r.payload_kg == kg)
}

/// The plain run of `controller` on `motion` at `payload_kg` among `summary`'s.
fn plain<'a>(
    summary: &'a [SummaryRow],
    motion: &str,
    payload_kg: f64,
    controller: Controller,
) -> Option<&'a SummaryRow> {
    summary.iter().find(|r| r.key().matches_plain(motion, payload_kg, controller))
}

/// Every claim, judged (the rules: `rules`, one function per claim).
pub fn judge(i: &Inputs) -> Vec<Claim> {
    let mut claims = vec![
        rules::imitation_accuracy(i),
        rules::torque_equal_imitating(i),
        rules::less_torque_optimising(i),
        rules::limits_respected(i),
        payload::payload_adaptation(i),
        recovery::perturbation_recovery(i),
        rules::coriolis_small(i),
    ];
    for c in &mut claims {
        c.as_printed = Some(again::as_printed(c.id, i.ablation));
        c.on_evaluation = Some(again::on_evaluation(c.id, i.table3));
        c.on_derived = Some(again::on_derived(c.id, i.table3_derived));
        c.on_plant = Some(plant::under_plant(c.id, i.plant.0, i.plant.1));
        if c.id == "payload-adaptation" {
            c.on_evaluation = Some(payload::on_evaluation(i.refit_evaluation));
            c.as_printed = Some(payload::as_printed(i.refit_printed));
            c.on_plant = Some(payload::under_plant(i.refit_plant.0, i.refit_plant.1));
        }
        if c.id == "perturbation-recovery" {
            let (name, r) = i.recovery_evaluation;
            c.on_evaluation = Some(recovery::again(&format!("on {name}"), r));
            c.as_printed =
                Some(recovery::again("the method as printed's PSM on the default recording", i.recovery_printed));
            let (name, r) = i.recovery_plant;
            let draws = r.holds.iter().map(|r| r.trial + 1).max().unwrap_or(0);
            let on = format!("{name} on {draws} draws of the `{}` plant", i.plant.0);
            c.on_plant = Some(recovery::again(&on, r));
        }
        if c.id == "coriolis-small" {
            let (name, rows) = i.coriolis_evaluation;
            c.on_evaluation = Some(rules::coriolis_again(&format!("on {name}"), rows));
            c.as_printed = Some(rules::coriolis_again(
                "the method as printed (eq. 11, the printed PSM otherwise) against it with the full model",
                i.coriolis_printed,
            ));
            c.on_plant = Some(rules::coriolis_under_plant(i.coriolis_plant.0, i.coriolis_plant.1));
        }
        if c.id == "less-torque-optimising" {
            let ((on, rows), (under, plant_rows)) = (i.optimising_evaluation, i.optimising_plant);
            c.on_evaluation = Some(optimising::again(on, rows, Method::Ours));
            c.as_printed = Some(optimising::again(&format!("{on}, the method as printed"), rows, Method::Printed));
            c.on_plant = Some(optimising::again(under, plant_rows, Method::Ours));
        }
        if c.id == "limits-respected" {
            c.on_evaluation = Some(limits_again::on_evaluation(i.lowest));
            c.on_plant = Some(limits_again::under_plant(i.plant.0, i.limit_plant));
            let dmp_over = i
                .calibrated
                .and_then(|c| c.runs.iter().find(|r| r.controller == Controller::Dmp))
                .and_then(|r| r.metrics.as_ref())
                .map(|m| m.limit_violations);
            c.as_printed = Some(limits_again::as_printed(i.calibrated.map(|c| c.limit_nm), i.limit_printed, dmp_over));
        }
    }
    claims
}

/// A relative difference as a signed percentage.
fn pct(x: f64) -> String {
    format!("{:+.1}%", 100.0 * x)
}

/// A row's relative difference with its interval.
fn rel(r: &T3) -> String {
    format!("{} ({} .. {})", pct(r.rel_diff), pct(r.ci_low), pct(r.ci_high))
}
