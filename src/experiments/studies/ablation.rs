//! The method as printed against each of our repairs: the imitation PSM fitted with the paper's
//! choices (basis from Q Q^T, the eq. 11 torque model, no gravity gradient in the spline problem,
//! no roughness term, eq. 9 with d = K_e = 0, none of the robustness rows and smoothing of docs/psm.md), then
//! with each repair switched on alone, then our preset (all of them), on every recording given,
//! PSM and DMP in MuJoCo: fits solved, runs with motor clamps, goal reached, mean ||tau||^2
//! against the DMP on the same file, path error. The DMP is the baseline of every variant: learned
//! once per recording and tracked with our gains (a variant's gains, e.g. the printed d = 0, are
//! the PSM's and would leave the DMP's tracking undamped). `ablation.csv`, `ablation.md`
//! (docs/results.md).
use rayon::prelude::*;

use super::stats::median;
use crate::closed_loop::Rig;
use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::run::case::{dmp_run, fit_psm, run_psm, Case, RunSummary, Target};
use crate::phase_space::config::{ArrivalShape, Basis, PsmConfig};
use crate::robot::Payload;

/// The imitation preset with the paper's choices instead of our repairs: the method as printed.
pub fn printed() -> PsmConfig {
    as_printed(PsmConfig::scaption())
}

/// `config` as the paper prints the method: our repairs of the fit and of the controller off (the
/// basis about the goal, the full torque model, the gravity gradient, the roughness and smoothing
/// terms, the damping and energy-pull gains, the acceleration-continuity, departure and speed-band
/// rows, the entry's torque rows, the minimum-jerk arrival, the pauses, the release at the goal),
/// its weights, cut points and payload kept. Still on, from ours: the start from rest with its
/// entry (`entry_*` but `entry_torque_rows`), the
/// arrival row (`constraints.arrival`), the motors' efforts as the fit's limits less their margin,
/// and the hand-over to the goal's PD law.
pub fn as_printed(config: PsmConfig) -> PsmConfig {
    let mut printed = config;
    printed.basis = Basis::Uncentred;
    printed.coriolis = false;
    printed.gravity_gradient = false;
    printed.roughness = 0.0;
    printed.gains.d = 0.0;
    printed.gains.portrait = 0.0;
    printed.smoothing_hz = None;
    printed.constraints.accel_continuity = false;
    printed.constraints.departure = false;
    printed.constraints.speed_floor = None;
    printed.constraints.speed_ceiling = None;
    printed.entry_torque_rows = false;
    printed.arrival_shape = ArrivalShape::Linear;
    printed.pauses = false;
    printed.goal_release = false;
    printed
}

/// The variants: name, what it changes, the config.
pub fn variants() -> Vec<(&'static str, &'static str, PsmConfig)> {
    let ours = PsmConfig::scaption();
    let printed = printed();
    let with = |f: &dyn Fn(&mut PsmConfig)| {
        let mut c = printed.clone();
        f(&mut c);
        c
    };
    vec![
        ("as printed", "the paper's choices", printed.clone()),
        ("+ basis about the goal", "basis: eigenvectors about Q_m, not Q Q^T", with(&|c| c.basis = ours.basis)),
        ("+ Coriolis in the fit", "full torque model instead of eq. 11", with(&|c| c.coriolis = true)),
        ("+ gravity gradient", "dg/dq in the spline problem's torque rows", with(&|c| c.gravity_gradient = true)),
        ("+ roughness", "bending-energy term on the splines", with(&|c| c.roughness = ours.roughness)),
        ("+ damping d", "eq. 9 with d = 2 sqrt(p)", with(&|c| c.gains.d = ours.gains.d)),
        ("+ energy pull K_e", "eq. 9 with the portrait pull", with(&|c| c.gains.portrait = ours.gains.portrait)),
        (
            "+ robustness rows",
            "minimum-jerk smoothing, continuous PSTF acceleration, departure, speed floor and ceiling, the entry's torque rows",
            with(&|c| {
                c.smoothing_hz = ours.smoothing_hz;
                c.constraints.accel_continuity = true;
                c.constraints.departure = true;
                c.constraints.speed_floor = ours.constraints.speed_floor;
                c.constraints.speed_ceiling = ours.constraints.speed_ceiling;
                c.entry_torque_rows = true;
            }),
        ),
        (
            "+ pauses",
            "the demonstrated rests at a turning point and hesitations inside a sub-movement held",
            with(&|c| c.pauses = true),
        ),
        ("ours (all)", "the imitation preset", ours.clone()),
    ]
}

/// The payload of the ablation in `claims` [kg].
pub const ABLATION_KG: f64 = 1.0;

/// One variant on one recording: the PSM and DMP rows.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct AblationRun {
    /// The variant's name ([`variants`]).
    pub variant: String,
    /// The recording's file name.
    pub recording: String,
    /// The PSM row.
    pub psm: RunSummary,
    /// The DMP row (the same for every variant: our gains).
    pub dmp: RunSummary,
}

/// Every variant on every recording (`name`, demonstration) at `payload_kg`, in parallel: each
/// variant's PSM beside the DMP of our preset's case on the same recording.
pub fn ablation(demos: &[(String, Demonstration)], payload_kg: f64, opts: &RunOptions) -> Vec<AblationRun> {
    let vs = variants();
    let case = |d: usize, v: usize| Case {
        preset: Some(vs[v].0.replace(' ', "")),
        ..Case::with_config("scaption", demos[d].1.clone(), vs[v].2.clone().with_payload(payload_kg))
    };
    let ours = vs.iter().position(|v| v.0 == "ours (all)").expect("our preset is a variant");
    // The DMP alone (our preset's case, whose PSM is a variant below: not fitted twice).
    let baseline: Vec<Option<RunSummary>> = (0..demos.len())
        .into_par_iter()
        .map(|d| {
            let c = case(d, ours);
            let mut rig = Rig::yumi(c.demo.arm, Payload::new(payload_kg)).ok()?;
            let target = Target::of(&c, &rig.model);
            Some(dmp_run(&c, &mut rig, &target, opts).0)
        })
        .collect();
    let jobs: Vec<(usize, usize)> = (0..demos.len()).flat_map(|d| (0..vs.len()).map(move |v| (d, v))).collect();
    jobs.par_iter()
        .filter_map(|&(d, v)| {
            let c = case(d, v);
            let mut rig = Rig::yumi(c.demo.arm, Payload::new(payload_kg)).ok()?;
            let target = Target::of(&c, &rig.model);
            let (psm, _) = run_psm(&c, &fit_psm(&c.config, &rig.model, &target), &mut rig, &target, opts);
            Some(AblationRun {
                variant: vs[v].0.to_string(),
                recording: demos[d].0.clone(),
                psm,
                dmp: baseline[d].clone()?,
            })
        })
        .collect()
}

/// One variant's figures over the recordings.
#[derive(Debug, Clone, serde::Serialize)]
pub struct VariantFigures {
    /// The variant.
    pub variant: String,
    /// What it changes.
    pub change: String,
    /// Recordings.
    pub n: usize,
    /// Fits that returned a policy.
    pub fitted: usize,
    /// PSM runs with motor clamps.
    pub clamped: usize,
    /// PSM runs that reach the goal.
    pub reached: usize,
    /// Median of PSM / DMP mean ||tau||^2 over the fitted runs.
    pub msq_ratio_median: Option<f64>,
    /// Median time-free path error of the fitted runs [rad].
    pub path_error_median_rad: Option<f64>,
}

/// The figures of each variant, in the order of [`variants`].
pub fn figures(runs: &[AblationRun]) -> Vec<VariantFigures> {
    variants()
        .into_iter()
        .map(|(variant, change, _)| {
            let mine: Vec<&AblationRun> = runs.iter().filter(|r| r.variant == variant).collect();
            let fitted: Vec<(&crate::closed_loop::Metrics, Option<&crate::closed_loop::Metrics>)> =
                mine.iter().filter_map(|r| r.psm.metrics.as_ref().map(|m| (m, r.dmp.metrics.as_ref()))).collect();
            VariantFigures {
                variant: variant.into(),
                change: change.into(),
                n: mine.len(),
                fitted: fitted.len(),
                clamped: fitted.iter().filter(|(m, _)| m.saturations > 0).count(),
                reached: fitted.iter().filter(|(m, _)| m.time_to_goal_s.is_some()).count(),
                msq_ratio_median: median(
                    &fitted
                        .iter()
                        .filter_map(|(m, d)| d.map(|d| m.mean_sq_torque_norm / d.mean_sq_torque_norm))
                        .collect::<Vec<_>>(),
                ),
                path_error_median_rad: median(&fitted.iter().map(|(m, _)| m.path_error_mean_rad).collect::<Vec<_>>()),
            }
        })
        .collect()
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// `ablation.csv`.
pub fn ablation_csv(f: &[VariantFigures]) -> String {
    let mut s = String::from("variant,change,n,fitted,clamped,reached,msq_ratio_median,path_error_median_rad\n");
    for v in f {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            crate::io::csv_text(&v.variant),
            crate::io::csv_text(&v.change),
            v.n,
            v.fitted,
            v.clamped,
            v.reached,
            v.msq_ratio_median.map_or(String::new(), |x| format!("{x:?}")),
            v.path_error_median_rad.map_or(String::new(), |x| format!("{x:?}"))
        ));
    }
    s
}

/// The ablation table (Markdown).
pub fn ablation_md(f: &[VariantFigures]) -> String {
    let mut s = String::from("| variant | what it changes | recordings | fits usable | runs with clamps | goal reached | mean ||tau||^2 / DMP, median | path error, median [rad] |\n|---|---|---|---|---|---|---|---|\n");
    for v in f {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            v.variant,
            v.change,
            v.n,
            v.fitted,
            v.clamped,
            v.reached,
            opt(v.msq_ratio_median, 3),
            opt(v.path_error_median_rad, 4)
        ));
    }
    s
}
