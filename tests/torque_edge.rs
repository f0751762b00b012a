//! A fit at the edge of a torque limit (docs/psm.md, section 7): beyond the paper's alternations,
//! where no timing holds the current path within the limit, the spline problem's step is taken
//! whole. Its oracle is the fit's own torque check on the learned path (our RNEA with the payload
//! at every sample); its control is the paper's theta-blended alternations of the same fit, whose
//! path approaches the limit by (1 - theta) per alternation and is still over it after ten.

mod common;

use psm::correspondence::{correspond, Options};
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::phase_space::fit::qp::Family;
use psm::robot::model::{Model, Payload};

/// m10 s02 e02 at 1 kg under 17.18 N m: the second sub-movement's path needs more than the limit
/// after the paper's ten alternations; the first extended alternation's whole step meets it.
#[test]
fn the_whole_step_meets_a_limit_the_blended_alternations_only_approach() {
    let d = common::recording("m10_s02_e02_positions.txt.gz");
    let m = Model::yumi(d.arm).unwrap().with_payload(Payload::new(1.0)).unwrap();
    let c = correspond(&m, &d, &Options::default());
    let cfg = PsmConfig::scaption().with_payload(1.0).with_torque_limit(Some(17.18));
    let (_, report) = fit(&m, &c.t, &c.q, &cfg).expect("the fit meets 17.18 N m");
    let s = report
        .sub_movements
        .iter()
        .find(|s| s.alternations.len() > cfg.alternations)
        .expect("a sub-movement needs alternations beyond the paper's");
    // The control: the paper's blended alternations, each solved without the limit, leave the path
    // over it, by less each time but never by nothing.
    let paper = &s.alternations[..cfg.alternations];
    for w in paper[1..].windows(2) {
        assert!(w[0].pstf.relaxed_from.is_some() && w[1].pstf.relaxed_from.is_some());
        assert_eq!(w[1].violation_family, Some(Family::TorqueLimits));
        assert!(w[1].worst_violation < w[0].worst_violation, "{} then {}", w[0].worst_violation, w[1].worst_violation);
    }
    let blended = paper[cfg.alternations - 1].worst_violation;
    assert!(blended > 0.1, "after {} blended alternations the path is {blended} N m over", cfg.alternations);
    // The whole step: within 0.01 N m of the limit at once (the spline problem's rows are linear
    // about the previous path), and the limit met by the last PSTF problem after one more.
    let whole = s.alternations[cfg.alternations].worst_violation;
    assert!(whole < 0.01 && whole < 0.1 * blended, "whole step {whole} N m over, blended {blended}");
    assert!(s.alternations.len() <= cfg.alternations + 2, "{} alternations", s.alternations.len());
    for s in &report.sub_movements {
        assert!(s.verification.torque_limit_samples <= 1e-6, "{:?}", s.verification);
    }
}
