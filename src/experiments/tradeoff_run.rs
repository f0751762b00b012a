//! The pipeline of the `tradeoff` command (docs/results.md, "Trade-off"): the PSM under
//! `PsmConfig::trade_off(weight)` for every weight of `tradeoff::WEIGHTS`, on the synthetic pour
//! (0 and 1 kg, judged on the pour) and on the UI-PRMD scaption recordings (0 kg), each run
//! against the DMP in MuJoCo; the tables, plots and the weight the curve chooses.
use std::path::Path;

use super::error::{write_text, ExperimentError};
use super::outputs::doc_blocks::{write_doc_blocks, DocBlock};
use super::outputs::plots;
use super::run::task::Task;
use super::studies::tradeoff::{self, Row};
use crate::demo::recording::{read, ReadOptions};
use crate::demo::synthetic::{HumanArm, Motion};
use crate::demo::{corpus, input};
use crate::phase_space::config::POUR_WEIGHT;

/// The first line of `tradeoff.md`.
const WRITTEN_BY: &str = "<!-- written by `cargo run --release --bin tradeoff` -->\n\n";

/// What the curve gives besides its files.
#[derive(Debug, Clone)]
pub struct TradeOff {
    /// `tradeoff.md`'s text.
    pub md: String,
    /// The weight the curve chooses (none: no weight keeps the path within the bound and pours).
    pub chosen: Option<f64>,
}

impl TradeOff {
    /// The curve chooses the pour preset's weight.
    pub fn confirms_preset(&self) -> bool {
        self.chosen == Some(POUR_WEIGHT)
    }
}

/// Measures the curve and writes `pour.csv`, `pour-1kg.csv`, `pour.svg` and (unless `pour_only`)
/// `scaption.csv`, `scaption.svg`, then `tradeoff.md` and its block under `out` (with `docs`,
/// the repository's root, into docs/results.md too). `progress(what, k, n)` is told each weight.
pub fn trade_off_curve(
    out: &Path,
    pour_only: bool,
    docs: Option<&Path>,
    progress: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<TradeOff, ExperimentError> {
    std::fs::create_dir_all(out).map_err(ExperimentError::write(out))?;
    let pour = input::load(None, Some(Motion::Pour), &ReadOptions::default(), &HumanArm::default())?;
    let at = |what: &'static str| move |k, n| progress(what, k, n);
    let pour0 = tradeoff::sweep(std::slice::from_ref(&pour), 0.0, Some(Task::Pour), "pour", &at("pour 0 kg"));
    let pour1 = tradeoff::sweep(std::slice::from_ref(&pour), 1.0, Some(Task::Pour), "pour", &at("pour 1 kg"));
    let chosen = tradeoff::choose(&[&pour0, &pour1]);
    let mut md = String::from(WRITTEN_BY);
    md.push_str(&tradeoff::markdown("Synthetic pour, 0 kg", &pour0, chosen));
    md.push('\n');
    md.push_str(&tradeoff::markdown("Synthetic pour, 1 kg", &pour1, chosen));
    tradeoff::write_csv(out, "pour", &pour0)?;
    tradeoff::write_csv(out, "pour-1kg", &pour1)?;
    let series: Vec<(String, &[Row])> = vec![("pour 0 kg".into(), &pour0), ("pour 1 kg".into(), &pour1)];
    plots::tradeoff(
        &out.join("pour.svg"),
        "Synthetic pour: PSM saving in mean ||tau||^2 against the DMP vs end-effector path error",
        &series,
    )?;
    if !pour_only {
        let demos = corpus::vicon_files(Some("m10"))?
            .iter()
            .map(|f| read(f, &ReadOptions::default()))
            .collect::<Result<Vec<_>, _>>()?;
        let scaption = tradeoff::sweep(&demos, 0.0, None, "scaption", &at("scaption 0 kg"));
        tradeoff::write_csv(out, "scaption", &scaption)?;
        md.push('\n');
        md.push_str(&tradeoff::markdown(
            &format!("UI-PRMD scaption, {} recordings, 0 kg (task: reaching the goal)", demos.len()),
            &scaption,
            None,
        ));
        plots::tradeoff(
            &out.join("scaption.svg"),
            "UI-PRMD scaption: PSM saving in mean ||tau||^2 against the DMP vs end-effector path error",
            &[("scaption 0 kg".into(), &scaption)],
        )?;
    }
    let verdict = match chosen {
        Some(w) if w == POUR_WEIGHT => format!("The pour preset's weight {POUR_WEIGHT} is the curve's choice."),
        Some(w) => format!(
            "The curve chooses weight {w}, but the pour preset has {POUR_WEIGHT}: set `config::POUR_WEIGHT` to {w}."
        ),
        None => "No weight keeps the end-effector path error within 3 cm and does the pour at 0 and 1 kg.".into(),
    };
    md.push_str(&format!("\nChosen: the largest saving (the smaller of 0 and 1 kg) whose end-effector path error is within {} m and whose pour succeeds at both. {verdict}\n", tradeoff::MAX_EE_PATH_ERROR_M));
    write_text(&out.join("tradeoff.md"), &md)?;
    let text = md.trim_start_matches(WRITTEN_BY).to_string();
    write_doc_blocks(out, &[DocBlock { name: "tradeoff", docs: &["docs/results.md"], text }], docs)?;
    Ok(TradeOff { md, chosen })
}
