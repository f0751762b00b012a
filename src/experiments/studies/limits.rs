//! Torque limits calibrated to our model: the lowest limit under which the imitation PSM of a
//! recording is fitted and held in MuJoCo (0 steps over), found by bisection, as a fraction of the
//! DMP's peak on the same file (the paper: 16 N m against its DMP's 19.5 N m, [`PAPER_LIMIT_RATIO`]);
//! and the calibrated cases of `validate` (scaption and pour at 1 kg): the paper's ratio of our
//! DMP's peak, or the lowest feasible limit where that ratio is infeasible.
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::closed_loop::metrics::peak;
use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{run_case, run_case_kept, run_of, Case, CaseRuns, RunSummary};
use crate::experiments::run::run_key::Controller;
use crate::mujoco::checks::CheckResult;

/// The paper's limit over its DMP's peak on scaption at 1 kg (16 N m / 19.5 N m).
pub const PAPER_LIMIT_RATIO: f64 = 16.0 / 19.5;
/// The bisection stops when the bracket is narrower than this [N m].
pub const BISECTION_RESOLUTION_NM: f64 = 0.25;
/// The bracket's lower end as a fraction of the DMP's peak.
pub const BRACKET_LOW: f64 = 0.5;

/// One limit tried.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Probe {
    /// The limit [N m].
    pub limit_nm: f64,
    /// The PSM was fitted under it and held it at every MuJoCo step.
    pub held: bool,
    /// The fit's outcome, as text.
    pub fit: String,
    /// Steps over the limit in MuJoCo (none when the fit failed).
    pub steps_over: Option<usize>,
}

/// The lowest feasible limit of one recording and payload.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LowestLimit {
    /// The DMP's peak |tau| on the recording, no limit [N m].
    pub dmp_peak_nm: f64,
    /// The lowest limit held [N m] (within [`BISECTION_RESOLUTION_NM`]); `None`: not even the
    /// DMP's peak.
    pub lowest_nm: Option<f64>,
    /// lowest_nm / dmp_peak_nm.
    pub ratio: Option<f64>,
    /// The bracket's lower end was held: the lowest limit is at most `lowest_nm`.
    pub at_bracket_low: bool,
    /// The PSM and DMP runs at the lowest limit.
    pub runs: Vec<RunSummary>,
    /// Every limit tried, in order.
    pub probes: Vec<Probe>,
}

/// A limit [N m] to 0.01 N m, as the experiments impose it (so that run names stay readable).
pub fn round_limit(limit_nm: f64) -> f64 {
    (limit_nm * 100.0).round() / 100.0
}

/// The imitation case of `demo` at `payload_kg`, no limit: what the corpus's limits are probed on.
pub fn imitation(demo: &Demonstration, payload_kg: f64) -> Result<Case, ExperimentError> {
    Ok(Case::new("scaption", demo.clone(), payload_kg, None)?)
}

/// `template` (a case) with its limit replaced by `limit_nm` [N m].
pub fn limited(template: &Case, limit_nm: f64) -> Case {
    Case { config: template.config.clone().with_torque_limit(Some(limit_nm)), ..template.clone() }
}

/// Runs `template` (a case, its limit replaced) under `limit_nm` (rounded, [`round_limit`]): the
/// PSM held it, and the runs (their files not written).
pub fn probe(template: &Case, limit_nm: f64, opts: &RunOptions) -> Result<(Probe, CaseRuns), ExperimentError> {
    let limit_nm = round_limit(limit_nm);
    let runs = run_case_kept(&limited(template, limit_nm), opts);
    let psm = run_of(&runs.rows, Controller::Psm)
        .ok_or_else(|| ExperimentError::run(format!("{} at {limit_nm} N m", template.stem()), "no PSM row"))?;
    let steps_over = psm.metrics.as_ref().map(|m| m.limit_violations);
    Ok((Probe { limit_nm, held: steps_over == Some(0), fit: psm.fit.to_string(), steps_over }, runs))
}

/// The DMP's peak |tau| [N m] on `demo` at `payload_kg`, no limit.
pub fn dmp_peak(demo: &Demonstration, payload_kg: f64, opts: &RunOptions) -> Result<f64, ExperimentError> {
    let case = imitation(demo, payload_kg)?;
    let rows = run_case(&case, opts);
    run_of(&rows, Controller::Dmp)
        .and_then(|r| r.metrics.as_ref())
        .map(peak)
        .ok_or_else(|| ExperimentError::run(format!("{}, DMP", case.stem()), "the run failed"))
}

/// The lowest limit held, by bisection between [`BRACKET_LOW`] and 1 times the DMP's peak `dmp_peak_nm`
/// (held is assumed monotone in the limit; the probes show where it is not). The lower end is
/// taken as not held and probed last, only where every limit the bisection tried held.
pub fn lowest_feasible_limit(
    demo: &Demonstration,
    payload_kg: f64,
    dmp_peak_nm: f64,
    opts: &RunOptions,
) -> Result<LowestLimit, ExperimentError> {
    let template = imitation(demo, payload_kg)?;
    let mut probes = Vec::new();
    let (p, rows_hi) = probe(&template, dmp_peak_nm, opts)?;
    let (held_hi, hi) = (p.held, p.limit_nm);
    probes.push(p);
    if !held_hi {
        return Ok(LowestLimit {
            dmp_peak_nm,
            lowest_nm: None,
            ratio: None,
            at_bracket_low: false,
            runs: rows_hi.rows,
            probes,
        });
    }
    // The bracket's lower end is nearly always a fit that fails, the slowest kind of probe (the
    // alternation runs until a subproblem turns infeasible, then the diagnosis; docs/psm.md,
    // section 7, "Speed"): it is probed only where the bisection,
    // which takes it as not held, held every limit it tried. Held is taken as monotone in the
    // limit, so a lower end that holds would have held every limit between it and the top.
    let lo = round_limit(BRACKET_LOW * dmp_peak_nm);
    let (hi, best) = bisect(&template, (lo, hi), rows_hi, opts, &mut probes)?;
    if probes.iter().all(|p| p.held) {
        let (p, rows_lo) = probe(&template, lo, opts)?;
        let held_lo = p.held;
        probes.push(p);
        if held_lo {
            return Ok(LowestLimit {
                dmp_peak_nm,
                lowest_nm: Some(lo),
                ratio: Some(lo / dmp_peak_nm),
                at_bracket_low: true,
                runs: rows_lo.rows,
                probes,
            });
        }
    }
    Ok(LowestLimit {
        dmp_peak_nm,
        lowest_nm: Some(hi),
        ratio: Some(hi / dmp_peak_nm),
        at_bracket_low: false,
        runs: best.rows,
        probes,
    })
}

/// Bisection on (lo not held, hi held, with `best` its rows) down to [`BISECTION_RESOLUTION_NM`]:
/// the lowest limit held and its rows; each probe appended to `probes`.
fn bisect(
    template: &Case,
    (mut lo, mut hi): (f64, f64),
    mut best: CaseRuns,
    opts: &RunOptions,
    probes: &mut Vec<Probe>,
) -> Result<(f64, CaseRuns), ExperimentError> {
    while hi - lo > BISECTION_RESOLUTION_NM {
        let mid = 0.5 * (lo + hi);
        let (p, rows) = probe(template, mid, opts)?;
        // The limit as run (to 0.01 N m).
        if p.held {
            hi = p.limit_nm;
            best = rows;
        } else {
            lo = p.limit_nm;
        }
        probes.push(p);
    }
    Ok((hi, best))
}

/// The calibrated case: the limit the paper's ratio gives on our DMP's peak, held or not.
#[derive(Debug, Clone, Serialize)]
pub struct Calibrated {
    /// The DMP's peak, no limit [N m].
    pub dmp_peak_nm: f64,
    /// PAPER_LIMIT_RATIO x dmp_peak_nm [N m].
    pub paper_ratio_limit_nm: f64,
    /// The limit of the runs [N m]: the paper's ratio if held, else the lowest held.
    pub limit_nm: f64,
    /// The paper's ratio was held (else `limit_nm` is the lowest feasible limit).
    pub paper_ratio_held: bool,
    /// The PSM and DMP runs at `limit_nm` (their rows; also what their files are written from,
    /// [`Calibrated::write`]).
    #[serde(serialize_with = "rows_of")]
    pub runs: CaseRuns,
    /// Every limit tried.
    pub probes: Vec<Probe>,
    /// The case at `limit_nm`.
    #[serde(skip)]
    case: Case,
}

/// A calibrated case as `calibrated_limit.json` holds it (what [`Calibrated`] writes), read back
/// by `claims`.
#[derive(Debug, Clone, Deserialize)]
pub struct CalibratedRecord {
    /// The DMP's peak, no limit [N m].
    pub dmp_peak_nm: f64,
    /// PAPER_LIMIT_RATIO x dmp_peak_nm [N m].
    pub paper_ratio_limit_nm: f64,
    /// The limit of the runs [N m].
    pub limit_nm: f64,
    /// The paper's ratio was held.
    pub paper_ratio_held: bool,
    /// The PSM and DMP runs at `limit_nm`.
    pub runs: Vec<RunSummary>,
    /// Every limit tried.
    pub probes: Vec<Probe>,
}

/// The calibrated case of `calibrated_limit.json` at `path`; the error names the file and says
/// to run `validate`.
pub fn read_calibrated(path: &Path) -> Result<CalibratedRecord, ExperimentError> {
    crate::experiments::error::read_validate_json(path, "a calibrated case")
}

/// The rows of `runs`, as `runs` is serialised.
fn rows_of<S: serde::Serializer>(runs: &CaseRuns, s: S) -> Result<S::Ok, S::Error> {
    runs.rows.serialize(s)
}

impl Calibrated {
    /// The case at `limit_nm` (whose runs are `runs`).
    pub fn case(&self) -> &Case {
        &self.case
    }
}

/// The calibrated case of `template` (its limit replaced) given its DMP's peak.
pub fn calibrated(template: &Case, dmp_peak_nm: f64, opts: &RunOptions) -> Result<Calibrated, ExperimentError> {
    let paper_ratio_limit_nm = PAPER_LIMIT_RATIO * dmp_peak_nm;
    let (p, runs) = probe(template, paper_ratio_limit_nm, opts)?;
    if p.held {
        let limit_nm = p.limit_nm;
        return Ok(Calibrated {
            dmp_peak_nm,
            paper_ratio_limit_nm,
            limit_nm,
            paper_ratio_held: true,
            runs,
            probes: vec![p],
            case: limited(template, limit_nm),
        });
    }
    let mut probes = vec![p];
    let lo = probes[0].limit_nm;
    let (ph, rows_hi) = probe(template, dmp_peak_nm, opts)?;
    let (held_hi, hi) = (ph.held, ph.limit_nm);
    probes.push(ph);
    if !held_hi {
        return Err(ExperimentError::run(
            format!("the {} PSM", template.config.name),
            format!("holds no limit up to the DMP's peak {dmp_peak_nm:.2} N m"),
        ));
    }
    let (hi, best) = bisect(template, (lo, hi), rows_hi, opts, &mut probes)?;
    Ok(Calibrated {
        dmp_peak_nm,
        paper_ratio_limit_nm,
        limit_nm: hi,
        paper_ratio_held: false,
        runs: best,
        probes,
        case: limited(template, hi),
    })
}

/// The check of the calibrated case: the PSM held its limit at every MuJoCo step and the DMP,
/// which knows no limit, went over it.
pub fn calibrated_check(c: &Calibrated) -> CheckResult {
    let case = c.runs.rows.first().map_or("?".to_string(), |r| format!("{} {} kg", r.motion, r.payload_kg));
    let over = |ctl: Controller| run_of(&c.runs.rows, ctl).and_then(|r| r.metrics.as_ref()).map(|m| m.limit_violations);
    let (psm, dmp) = (over(Controller::Psm), over(Controller::Dmp));
    let how = if c.paper_ratio_held {
        format!("the paper's ratio {:.3} of the DMP's peak {:.2} N m", PAPER_LIMIT_RATIO, c.dmp_peak_nm)
    } else {
        format!("the lowest limit held: the paper's ratio ({:.2} N m) is not", c.paper_ratio_limit_nm)
    };
    let mut check = CheckResult::new(
        &format!("calibrated limit {:.2} N m, {case}: PSM 0 steps over, DMP over", c.limit_nm),
        psm.map_or(f64::INFINITY, |v| v as f64),
        0.0,
        1,
        "PSM steps over",
        format!("{how}; DMP steps over: {dmp:?}"),
    );
    check.passed &= dmp.is_some_and(|d| d > 0);
    check
}

/// `lowest_limits.csv`: per recording, the DMP's peak, the lowest limit held and their ratio, and
/// every limit tried (`limit:held` joined by `;`).
pub fn lowest_limits_csv(rows: &[(String, LowestLimit)]) -> String {
    let mut s = String::from("recording,payload_kg,dmp_peak_nm,lowest_nm,ratio,at_bracket_low,probes\n");
    for (name, l) in rows {
        let probes = l
            .probes
            .iter()
            .map(|p| format!("{:.2}:{}", p.limit_nm, if p.held { "held" } else { "not" }))
            .collect::<Vec<_>>()
            .join(";");
        let kg = l.runs.first().map_or(f64::NAN, |r| r.payload_kg);
        s.push_str(&format!(
            "{},{kg:?},{:?},{},{},{},{probes}\n",
            crate::io::csv_text(name),
            l.dmp_peak_nm,
            l.lowest_nm.map_or(String::new(), |v| format!("{v:?}")),
            l.ratio.map_or(String::new(), |v| format!("{v:?}")),
            l.at_bracket_low
        ));
    }
    s
}

/// The distribution of the lowest feasible limits (docs/results.md): quartiles of the ratio to the
/// DMP's peak, how many recordings hold the paper's ratio, and every recording.
pub fn lowest_limits_md(rows: &[(String, LowestLimit)]) -> String {
    let mut r: Vec<f64> = rows.iter().filter_map(|(_, l)| l.ratio).collect();
    r.sort_by(f64::total_cmp);
    let q = |p: f64| {
        if r.is_empty() {
            "-".to_string()
        } else {
            format!("{:.3}", r[((p * (r.len() - 1) as f64).round()) as usize])
        }
    };
    let at_paper = r.iter().filter(|&&x| x <= PAPER_LIMIT_RATIO).count();
    let mut s = format!(
        "Lowest limit held / the DMP's peak over {} of {} recordings with one: min {}, quartiles {} / {} / {}, max {}; at or below the paper's {:.3}: {} recordings.\n\n| recording | DMP peak [N m] | lowest limit held [N m] | ratio |\n|---|---|---|---|\n",
        r.len(), rows.len(), q(0.0), q(0.25), q(0.5), q(0.75), q(1.0), PAPER_LIMIT_RATIO, at_paper
    );
    for (name, l) in rows {
        let at_most = if l.at_bracket_low { "<= " } else { "" };
        s.push_str(&format!(
            "| {name} | {:.2} | {} | {} |\n",
            l.dmp_peak_nm,
            l.lowest_nm.map_or("none up to the DMP's peak".into(), |v| format!("{at_most}{v:.2}")),
            l.ratio.map_or("-".into(), |v| format!("{at_most}{v:.3}"))
        ));
    }
    s
}

/// One run of `limits/toppra.csv` (`scripts/compare-toppra.sh`): PSM, DMP or the demonstrated
/// path retimed by TOPP-RA, under one limit, in MuJoCo.
#[derive(Debug, Clone, PartialEq)]
pub struct RetimedRow {
    /// The recording's name (`m10_s01_e01`).
    pub recording: String,
    /// The limit [N m].
    pub limit_nm: f64,
    /// `psm`, `dmp` or `toppra`.
    pub controller: String,
    /// MuJoCo steps over the limit (none: the run did not take place).
    pub steps_over: Option<usize>,
    /// Largest applied torque [N m].
    pub peak_nm: Option<f64>,
    /// Time to goal [s].
    pub time_to_goal_s: Option<f64>,
}

/// Reads `limits/toppra.csv` text (its columns by name); the error names the line and column.
pub fn read_retimed(text: &str, file: &Path) -> Result<Vec<RetimedRow>, ExperimentError> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| {
            ExperimentError::results(file, format!("no column `{name}`; rerun `bash scripts/compare-toppra.sh`"))
        })
    };
    let (rec, lim, ctl, over, peak, time) = (
        col("recording")?,
        col("limit_nm")?,
        col("controller")?,
        col("limit_violations")?,
        col("peak_nm")?,
        col("time_to_goal_s")?,
    );
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        let c: Vec<&str> = line.split(',').collect();
        let cell = |k: usize| c.get(k).copied().unwrap_or_default();
        let opt = |k: usize| -> Result<Option<f64>, ExperimentError> {
            match cell(k) {
                "" => Ok(None),
                v => v.parse().map(Some).map_err(|_| {
                    ExperimentError::results(file, format!("line {}: column `{}` is not a number", i + 2, header[k]))
                }),
            }
        };
        out.push(RetimedRow {
            recording: cell(rec).to_string(),
            limit_nm: opt(lim)?.ok_or_else(|| ExperimentError::results(file, format!("line {}: no limit", i + 2)))?,
            controller: cell(ctl).to_string(),
            steps_over: opt(over)?.map(|v| v as usize),
            peak_nm: opt(peak)?,
            time_to_goal_s: opt(time)?,
        });
    }
    Ok(out)
}
