//! The rule of the optimising claim, on the synthetic pour (`rules::less_torque_optimising`) and
//! on recordings (`optimising.csv`: the pour preset's weight against weight 0 and the DMP, on the
//! evaluation recordings, under a plant the controller does not know and for the method as
//! printed). Its control, the weight-0 PSM in the optimised PSM's place, must fail it.
use super::recovery::at_goal_beside_dmp;
use super::{pct, Judgement, Verdict};
use crate::experiments::studies::optimising::{Method, OptimisingController as Ctl, OptimisingRow};
use crate::experiments::studies::tradeoff::MAX_EE_PATH_ERROR_M;

/// The execution time the optimising claim allows, PSM / DMP time to goal: "in the same time",
/// bounded on both sides.
pub const SAME_TIME: (f64, f64) = (0.8, 1.25);

/// The optimising claim's figures at one payload.
#[derive(Debug, Clone, Copy)]
pub(super) struct Optimised {
    /// PSM / DMP - 1 of the mean squared torque.
    pub less: f64,
    /// PSM / weight-0 PSM - 1: what the optimisation buys (none without the control's run).
    pub bought: Option<f64>,
    /// Weight-0 PSM / DMP - 1: what imitation alone saves.
    pub own: Option<f64>,
    /// PSM / DMP time to goal.
    pub time: Option<f64>,
    /// The task done: the pour on the pour; on a recording every optimised run ends at its goal
    /// ([`super::recovered`]: or as close to it as the DMP on the same draw, on a plant where friction
    /// stops every run short) with its end-effector path
    /// error within the preset's [`MAX_EE_PATH_ERROR_M`].
    pub task: bool,
}

/// The optimising claim's verdict on `figs` (one per payload): refuted when the PSM needs as much
/// torque as the DMP or more; reproduced when it needs less, the optimisation buys at least what
/// imitation alone saves, the task is done and the time is within [`SAME_TIME`]; partly otherwise.
pub(super) fn optimising_verdict(figs: &[Optimised]) -> Verdict {
    if figs.is_empty() {
        Verdict::NotTested
    } else if figs.iter().any(|f| f.less >= 0.0) {
        Verdict::Refuted
    } else if figs.iter().all(|f| {
        let bought = matches!((f.bought, f.own), (Some(b), Some(o)) if b < 0.0 && b <= o);
        let timed = f.time.is_some_and(|t| (SAME_TIME.0..=SAME_TIME.1).contains(&t));
        bought && timed && f.task
    }) {
        Verdict::Reproduced
    } else {
        Verdict::Partly
    }
}

/// The control of `figs`: the weight-0 PSM in the optimised PSM's place (it buys nothing over
/// itself); none where the weight-0 PSM did not run.
pub(super) fn control(figs: &[Optimised]) -> Vec<Optimised> {
    figs.iter().filter_map(|f| f.own.map(|own| Optimised { less: own, bought: Some(0.0), ..*f })).collect()
}

/// One draw of one recording at one payload: `method`'s optimised and weight-0 PSM and the DMP,
/// all three run.
struct Triple<'a> {
    optimised: &'a OptimisingRow,
    imitation: &'a OptimisingRow,
    dmp: &'a OptimisingRow,
}

fn triples<'a>(rows: &'a [OptimisingRow], method: Method, kg: f64) -> (Vec<Triple<'a>>, usize) {
    let find = |r: &OptimisingRow, m: Method, c: Ctl| {
        rows.iter().find(|o| {
            o.recording == r.recording && o.trial == r.trial && o.payload_kg == kg && o.method == m && o.controller == c
        })
    };
    let optimised: Vec<&OptimisingRow> =
        rows.iter().filter(|r| r.payload_kg == kg && r.method == method && r.controller == Ctl::Optimised).collect();
    let failed = optimised.iter().filter(|r| r.mean_sq_torque.is_none()).count();
    let all = optimised
        .iter()
        .filter_map(|o| {
            let t = Triple {
                optimised: o,
                imitation: find(o, method, Ctl::Imitation)?,
                dmp: find(o, Method::Ours, Ctl::Dmp)?,
            };
            [t.optimised, t.imitation, t.dmp].iter().all(|r| r.mean_sq_torque.is_some()).then_some(t)
        })
        .collect();
    (all, failed)
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n as f64
}

/// The claim's figures of `method`'s rows at each payload: the payload [kg], the figures (means
/// over the recordings and draws where all three controllers ran; a fit without a policy fails
/// the task) and the optimised PSM's mean end-effector path error there [m].
fn figures(rows: &[OptimisingRow], method: Method) -> Vec<(f64, Optimised, f64)> {
    let mut payloads: Vec<f64> = rows.iter().map(|r| r.payload_kg).collect();
    payloads.sort_by(f64::total_cmp);
    payloads.dedup();
    payloads
        .into_iter()
        .filter_map(|kg| {
            let (t, failed) = triples(rows, method, kg);
            if t.is_empty() {
                return None;
            }
            let msq = |r: &OptimisingRow| r.mean_sq_torque.unwrap_or(f64::NAN);
            let p = mean(t.iter().map(|x| msq(x.optimised)));
            let w0 = mean(t.iter().map(|x| msq(x.imitation)));
            let d = mean(t.iter().map(|x| msq(x.dmp)));
            let timed: Vec<(f64, f64)> = t.iter().filter_map(|x| x.optimised.time_s.zip(x.dmp.time_s)).collect();
            let task = failed == 0
                && t.iter().all(|x| {
                    let (o, d) = (x.optimised, x.dmp);
                    at_goal_beside_dmp(o.reached, o.final_error_rad, Some((d.reached, d.final_error_rad)))
                        && o.ee_path_error_mean_m.is_some_and(|e| e <= MAX_EE_PATH_ERROR_M)
                });
            let figures = Optimised {
                less: p / d - 1.0,
                bought: Some(p / w0 - 1.0),
                own: Some(w0 / d - 1.0),
                time: (timed.len() == t.len())
                    .then(|| mean(timed.iter().map(|x| x.0)) / mean(timed.iter().map(|x| x.1))),
                task,
            };
            Some((kg, figures, mean(t.iter().filter_map(|x| x.optimised.ee_path_error_mean_m))))
        })
        .collect()
}

/// The optimising rule on `method`'s rows of a study (`what` names them in the finding), with its
/// control; not tested without rows.
pub(super) fn again(what: &str, rows: &[OptimisingRow], method: Method) -> Judgement {
    let judged = figures(rows, method);
    let figs: Vec<Optimised> = judged.iter().map(|j| j.1).collect();
    let units: std::collections::BTreeSet<(&str, usize)> =
        rows.iter().filter(|r| r.method == method).map(|r| (r.recording.as_str(), r.trial)).collect();
    let list = |v: Vec<String>| v.join(", ");
    let kgs: Vec<f64> = judged.iter().map(|j| j.0).collect();
    let finding = format!(
        "{} runs per controller and payload ({:?} kg): PSM vs DMP mean squared torque {}; of which the optimisation buys {} against the weight-0 PSM, which alone saves {}; time PSM / DMP {}; the task (every optimised run ends at its goal, or as close to it as the DMP on the same draw, its end-effector path error within {} m) {}, the path error's mean {} m. Control, the weight-0 PSM judged by the same rule: {}",
        units.len(),
        kgs,
        list(figs.iter().map(|f| pct(f.less)).collect()),
        list(figs.iter().map(|f| f.bought.map_or("-".into(), pct)).collect()),
        list(figs.iter().map(|f| f.own.map_or("-".into(), pct)).collect()),
        list(figs.iter().map(|f| f.time.map_or("-".into(), |t| format!("{t:.2}"))).collect()),
        MAX_EE_PATH_ERROR_M,
        list(figs.iter().map(|f| if f.task { "done" } else { "failed" }.to_string()).collect()),
        list(judged.iter().map(|j| format!("{:.3}", j.2)).collect()),
        optimising_verdict(&control(&figs)).word()
    );
    Judgement::on(what, (optimising_verdict(&figs), finding))
}
