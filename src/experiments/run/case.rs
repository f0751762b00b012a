//! One case of an experiment: a demonstration, the PSM configuration it is learned with (payload
//! and torque limit included, held here once), and an optional push. [`run_case`] fits the PSM,
//! learns the DMP from the same joint trajectories and runs both closed-loop in MuJoCo on one
//! rig, built once per case; each run gives a [`RunSummary`] (`super::summary`). The files of a
//! case's runs are written by `experiments::output` from its [`CaseRuns`].
use super::reference::JointReference;
use super::run_key::{Controller, RunKey};
pub use super::summary::{
    read_summary, run_of, summary_json, summary_json_with_input, FitOutcome, RunSummary, SummaryRow, SUMMARY_FORMAT,
};
use super::task::{self, Task};
use crate::closed_loop::{metrics, run, DmpPolicy, Metrics, PsmPolicy, Push, Record, Rig, RunOptions};
use crate::correspondence::{correspond, Correspondence, Mapping, Options};
use crate::demo::Demonstration;
use crate::dmp::{Dmp, DmpConfig};
use crate::error::InputError;
use crate::phase_space::config::PsmConfig;
use crate::phase_space::fit::algorithm2::fit;
use crate::phase_space::policy::rollout::demo_start;
use crate::robot::{Payload, Vec7};

/// One case.
#[derive(Debug, Clone)]
pub struct Case {
    /// The motion's name (`scaption`, `pour`, ...): the first part of every run's name.
    pub motion: String,
    /// The preset's name when it is not the motion's own (then in the run names).
    pub preset: Option<String>,
    /// The demonstration.
    pub demo: Demonstration,
    /// The PSM configuration: the one source of the payload (`payload_kg`) and the torque limit
    /// (`constraints.torque_limit`) for the fit, the runs and the metrics.
    pub config: PsmConfig,
    /// A push during the runs, if any.
    pub push: Option<Push>,
    /// How the demonstration is mapped onto the robot (the paper's three markers by default).
    pub mapping: Mapping,
    /// The task the runs are judged on beside the imitation, if any.
    pub task: Option<Task>,
    /// A joint trajectory run beside PSM and DMP under the DMP's law (`--reference`), if any.
    pub reference: Option<std::sync::Arc<JointReference>>,
}

impl Case {
    /// A case learned with the preset named `motion` (`scaption`, `pour`; an unknown name is an
    /// error listing the presets), at `payload_kg` [kg] and an optional torque limit [N m].
    pub fn new(
        motion: &str,
        demo: Demonstration,
        payload_kg: f64,
        torque_limit_nm: Option<f64>,
    ) -> Result<Case, InputError> {
        let config = PsmConfig::preset(motion)?.with_payload(payload_kg).with_torque_limit(torque_limit_nm);
        config.validate()?;
        Ok(Self::with_config(motion, demo, config))
    }

    /// A case learned under `config` as it is (not checked here: the fit reports a bad one), named
    /// `motion`, no push, the paper's mapping and no task.
    pub fn with_config(motion: &str, demo: Demonstration, config: PsmConfig) -> Case {
        Case {
            motion: motion.into(),
            preset: None,
            demo,
            config,
            push: None,
            mapping: Mapping::Paper,
            task: None,
            reference: None,
        }
    }

    /// The case judged on `task` too. A task on the hand (pouring) maps the hand
    /// ([`Mapping::Hand`]): the paper's mapping holds the wrist still, so no run could tilt.
    pub fn with_task(self, task: Task) -> Case {
        let mapping = match task {
            Task::Pour => Mapping::Hand,
        };
        Case { task: Some(task), mapping, ..self }
    }

    /// Payload [kg].
    pub fn payload_kg(&self) -> f64 {
        self.config.payload_kg
    }

    /// The torque limit imposed in the fit [N m], if any.
    pub fn torque_limit_nm(&self) -> Option<f64> {
        self.config.constraints.torque_limit
    }

    /// The key of this case's run of `controller`.
    pub fn key(&self, controller: Controller) -> RunKey {
        RunKey {
            motion: self.motion.clone(),
            recording: self.demo.source.display().to_string(),
            payload_kg: self.payload_kg(),
            torque_limit_nm: self.torque_limit_nm(),
            preset: self.preset.clone(),
            pushed: self.push.is_some(),
            controller,
        }
    }

    /// The case's stem ([`RunKey::stem`], `scaption-1kg-16nm-push`).
    pub fn stem(&self) -> String {
        self.key(Controller::Psm).stem()
    }

    /// The name of this case's run of `controller` ([`RunKey::name`]).
    pub fn run_name(&self, controller: Controller) -> String {
        self.key(controller).name()
    }
}

/// The demonstration mapped onto the robot, and its goal (the last frame).
#[derive(Debug, Clone)]
pub struct Target {
    /// The correspondence (t [s], Q [rad]).
    pub c: Correspondence,
    /// The last frame of Q [rad].
    pub goal: Vec7,
}

impl Target {
    /// `case`'s demonstration mapped onto the arm of `model` under the case's mapping.
    pub fn of(case: &Case, model: &crate::robot::Model) -> Target {
        let c = correspond(model, &case.demo, &Options { mapping: case.mapping, ..Options::default() });
        let goal = Vec7::from(c.q[c.q.len() - 1]);
        Target { c, goal }
    }
}

fn row(case: &Case, controller: Controller, fit: FitOutcome, metrics: Option<Metrics>) -> RunSummary {
    RunSummary {
        run: case.run_name(controller),
        motion: case.motion.clone(),
        demo: case.demo.source.display().to_string(),
        controller,
        arm: case.demo.arm.to_string(),
        payload_kg: case.payload_kg(),
        torque_limit_nm: case.torque_limit_nm(),
        fit,
        hand_error_mean_deg: None,
        hand_error_max_deg: None,
        task: None,
        metrics,
        case: case.stem(),
        preset: case.preset.clone(),
        pushed: case.push.is_some(),
    }
}

/// The PSM of a case, fitted once on the controller's model and run on any number of rigs: the
/// policy and how its fit went, or why there is none.
pub type FittedPsm = Result<(crate::phase_space::policy::controller::Psm, FitOutcome), FitOutcome>;

/// Fits the PSM under `config` on `model` (the controller's: the URDF's with the payload it
/// believes, which `config`'s payload must be).
pub fn fit_psm(config: &PsmConfig, model: &crate::robot::Model, target: &Target) -> FittedPsm {
    fit_psm_reported(config, model, target).0
}

/// As [`fit_psm`], with the fit's report when it returned a policy. A fit this process has made
/// already (the same model, configuration and demonstration) is not made again
/// ([`super::fit_memo`]).
pub fn fit_psm_reported(
    config: &PsmConfig,
    model: &crate::robot::Model,
    target: &Target,
) -> (FittedPsm, Option<crate::phase_space::fit::report::FitReport>) {
    type Fitted = (FittedPsm, Option<crate::phase_space::fit::report::FitReport>);
    static FITS: std::sync::OnceLock<super::fit_memo::Memo<Fitted>> = std::sync::OnceLock::new();
    let c = &target.c;
    super::fit_memo::shared(&FITS, super::fit_memo::key(model, &c.t, &c.q, config), || {
        match fit(model, &c.t, &c.q, config) {
            Ok((policy, report)) => (Ok((policy, FitOutcome::Fitted { status: report.status() })), Some(report)),
            Err(e) => (Err(FitOutcome::of(&e)), None),
        }
    })
}

/// Fits the PSM under the case's configuration and runs it; no record when the fit failed.
fn psm_run(case: &Case, rig: &mut Rig, target: &Target, opts: &RunOptions) -> (RunSummary, Option<Record>) {
    let fitted = fit_psm(&case.config, &rig.model, target);
    run_psm(case, &fitted, rig, target, opts)
}

/// Runs the fitted PSM of `case` on `rig` (from rest at the start of its path) and measures it;
/// the fit's failure as the row when there is no PSM.
pub fn run_psm(
    case: &Case,
    fitted: &FittedPsm,
    rig: &mut Rig,
    target: &Target,
    opts: &RunOptions,
) -> (RunSummary, Option<Record>) {
    let (policy, outcome) = match fitted {
        Ok(fitted) => fitted,
        Err(outcome) => return (row(case, Controller::Psm, outcome.clone(), None), None),
    };
    let mut controller = PsmPolicy { controller: policy.controller(), duration: case.demo.duration() };
    // The PSM starts at rest at the start of its path and enters its portrait (`Psm::start_state`,
    // `Psm::entry_s`, docs/psm.md); the DMP at rest at the demonstration's first pose.
    let (q0, qd0) = policy.start_state();
    let rec = run(rig, &mut controller, &q0, &qd0, opts);
    let m = figures(&rec, &rig.model, target, case);
    (row(case, Controller::Psm, outcome.clone(), m), Some(rec))
}

/// The DMP of a case, learned once from the demonstration on the robot: its policy (the
/// reference rolled out from rest at the first pose) and that pose.
#[derive(Debug, Clone)]
pub struct LearnedDmp {
    /// The policy (reference and the PSM's feedback gains).
    pub policy: DmpPolicy,
    /// Where it starts, at rest [rad].
    pub q0: Vec7,
}

/// Learns the DMP from the case's Q (it knows no payload or limit; the limit is checked against
/// it), its reference long enough for a run with `opts`.
pub fn learn_dmp(case: &Case, target: &Target, opts: &RunOptions) -> LearnedDmp {
    let c = &target.c;
    let q: Vec<Vec<f64>> = c.q.iter().map(|r| r.to_vec()).collect();
    let dmp = Dmp::fit(&c.t, &q, DmpConfig::default());
    // The robot starts at rest (a recording cut from a session does not): the DMP's rollout from
    // the demonstration's first pose at rest, as for the PSM.
    let (q0, _) = demo_start(&c.t, &c.q);
    let reference = dmp.rollout(
        &dmp.y0,
        Vec7::zeros().as_slice(),
        &dmp.goal,
        dmp.tau,
        DMP_SAMPLE_S,
        dmp.tau + opts.settle_s + DMP_REFERENCE_MARGIN_S,
    );
    let policy =
        DmpPolicy { reference, dt: DMP_SAMPLE_S, gains: (case.config.gains.p, case.config.gains.d), tau: dmp.tau };
    LearnedDmp { policy, q0 }
}

/// Learns the DMP and runs it with the PSM's feedback gains.
pub fn dmp_run(case: &Case, rig: &mut Rig, target: &Target, opts: &RunOptions) -> (RunSummary, Record) {
    run_dmp(case, &learn_dmp(case, target, opts), rig, target, opts)
}

/// Runs the learned DMP of `case` on `rig` and measures it.
pub fn run_dmp(
    case: &Case,
    dmp: &LearnedDmp,
    rig: &mut Rig,
    target: &Target,
    opts: &RunOptions,
) -> (RunSummary, Record) {
    let mut controller = dmp.policy.clone();
    let rec = run(rig, &mut controller, &dmp.q0, &Vec7::zeros(), opts);
    let m = figures(&rec, &rig.model, target, case);
    (row(case, Controller::Dmp, FitOutcome::LeastSquares, m), rec)
}

/// Runs the case's given reference (`--reference`), if it has one, on `rig` from rest at its first
/// pose, under the DMP's law with the PSM's gains, and measures it.
pub fn run_reference(case: &Case, rig: &mut Rig, target: &Target, opts: &RunOptions) -> Option<(RunSummary, Record)> {
    let reference = case.reference.as_ref()?;
    let mut policy = reference.policy(
        DMP_SAMPLE_S,
        reference.duration() + opts.settle_s + DMP_REFERENCE_MARGIN_S,
        (case.config.gains.p, case.config.gains.d),
    );
    let q0 = Vec7::from(reference.q[0]);
    let rec = run(rig, &mut policy, &q0, &Vec7::zeros(), opts);
    let m = figures(&rec, &rig.model, target, case);
    let fit = FitOutcome::Given { source: reference.source.display().to_string() };
    Some((row(case, Controller::Reference, fit, m), rec))
}

/// A run's metrics against the demonstration; none for a run that diverged within its first two
/// steps (nothing to measure; `Record::diverged` says why).
fn figures(rec: &Record, model: &crate::robot::Model, target: &Target, case: &Case) -> Option<Metrics> {
    (rec.t.len() >= 2).then(|| metrics(rec, model, &target.c.t, &target.c.q, &target.goal, case.torque_limit_nm()))
}

/// Sample step of the DMP's reference [s] (the simulator's).
const DMP_SAMPLE_S: f64 = 0.001;
/// How far the DMP's reference runs past the run's end [s], so the last step has a sample.
const DMP_REFERENCE_MARGIN_S: f64 = 0.01;

/// A case's two runs: their rows, and what their files are written from
/// (`experiments::output::write_case`).
#[derive(Debug, Clone)]
pub struct CaseRuns {
    /// The PSM's and the DMP's rows.
    pub rows: Vec<RunSummary>,
    /// The PSM's record (none when its fit failed), the DMP's; empty when no rig could be built.
    records: Vec<Option<Record>>,
    /// The demonstration on the robot.
    target: Option<Target>,
    /// The moving arm with the case's payload.
    model: Option<crate::robot::Model>,
}

/// One run that took place: its row (name, controller, metrics) and its record.
#[derive(Debug, Clone, Copy)]
pub struct Ran<'a> {
    /// The run's row.
    pub row: &'a RunSummary,
    /// Its metrics.
    pub metrics: &'a Metrics,
    /// Its record at the simulator's step.
    pub record: &'a Record,
}

impl CaseRuns {
    /// The runs that took place, the demonstration on the robot and the moving arm with the
    /// case's payload (none when no rig could be built).
    pub fn ran(&self) -> Option<(Vec<Ran<'_>>, &Target, &crate::robot::Model)> {
        let (Some(target), Some(model)) = (&self.target, &self.model) else { return None };
        let runs = self
            .rows
            .iter()
            .zip(&self.records)
            .filter_map(|(row, rec)| Some(Ran { row, metrics: row.metrics.as_ref()?, record: rec.as_ref()? }))
            .collect();
        Some((runs, target, model))
    }
}

/// Runs PSM and DMP on `case` on one rig (MuJoCo and our model, built once): their rows.
pub fn run_case(case: &Case, opts: &RunOptions) -> Vec<RunSummary> {
    run_case_kept(case, opts).rows
}

/// As [`run_case`], keeping what the files are written from, to write them later (or not).
pub fn run_case_kept(case: &Case, opts: &RunOptions) -> CaseRuns {
    run_case_fitted(case, opts, None)
}

/// As [`run_case_kept`], the PSM `fitted` already (on the URDF's model with the case's payload,
/// as `fit_psm` on the case's rig would) when given: a caller that needs the fit's report fits
/// once.
pub fn run_case_fitted(case: &Case, opts: &RunOptions, fitted: Option<&FittedPsm>) -> CaseRuns {
    let opts = RunOptions { push: case.push.or(opts.push), ..opts.clone() };
    // The two controllers are independent: each runs on its own rig, at once.
    let rig = || Rig::yumi(case.demo.arm, Payload::new(case.payload_kg()));
    let (mut rig, mut dmp_rig) = match rig().and_then(|a| rig().map(|b| (a, b))) {
        Ok(rigs) => rigs,
        Err(e) => {
            let bad = || FitOutcome::BadInput { message: e.to_string() };
            return CaseRuns {
                rows: vec![row(case, Controller::Psm, bad(), None), row(case, Controller::Dmp, bad(), None)],
                records: Vec::new(),
                target: None,
                model: None,
            };
        }
    };
    let target = Target::of(case, &rig.model);
    let ((psm_row, psm_rec), (dmp_row, dmp_rec)) = rayon::join(
        || match fitted {
            Some(f) => run_psm(case, f, &mut rig, &target, &opts),
            None => psm_run(case, &mut rig, &target, &opts),
        },
        || dmp_run(case, &mut dmp_rig, &target, &opts),
    );
    let (mut rows, mut records) = (vec![psm_row, dmp_row], vec![psm_rec, Some(dmp_rec)]);
    if let Some((row, rec)) = run_reference(case, &mut rig, &target, &opts) {
        rows.push(row);
        records.push(Some(rec));
    }
    let hand_error = target.c.hand_error_deg().unzip();
    let hand = case.task.and(case.demo.hand_axes());
    for (r, rec) in rows.iter_mut().zip(&records) {
        (r.hand_error_mean_deg, r.hand_error_max_deg) = hand_error;
        if let (Some(Task::Pour), Some(rec), Some(hand)) = (case.task, rec, &hand) {
            r.task = Some(task::pour(rec, &rig.model, &target.c.t, &target.c.q, hand));
        }
    }
    CaseRuns { rows, records, target: Some(target), model: Some(rig.model) }
}
