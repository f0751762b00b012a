//! Marker data no human arm produces, caught before the correspondence reads it: a marker faster
//! than an arm moves (a dropout or a label jumping to another marker), a segment whose length
//! changes beyond what skin markers allow, two labels exchanged between frames. Each is an error
//! naming the frame, the marker and the figure ([`DemoError::Implausible`]), or, with
//! [`OnImplausible::Repair`] (`--implausible repair`), mended: swapped labels exchanged back,
//! jumped or stretched frames dropped and then filled like a gap (refused, like a gap, when
//! longer than the reader's gap limit), every repair listed ([`Repair`], in `summary.json`).
//!
//! The limits ([`Limits::default`]) are physiological, with the margin that other labs' marker
//! placements need; docs/correspondence.md ("Implausible marker data") gives the figures the
//! recordings in `data/` reach.
use std::path::Path;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::demo::markers::{ArmLabels, Markers};
use crate::error::DemoError;

/// What to do with implausible marker data.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum OnImplausible {
    /// Refuse the recording, naming the frame, the marker and the figure.
    #[default]
    Error,
    /// Mend it (labels exchanged back, frames dropped and filled) and list the repairs.
    Repair,
}

/// The limits of plausible marker data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// The fastest a marker of the arm or thorax may move [m/s].
    pub max_speed_m_s: f64,
    /// The span a speed is measured over [s] (at least one frame): long enough that marker
    /// noise does not read as speed at high frame rates.
    pub speed_window_s: f64,
    /// How far each segment's length may stray from its median over the recording, as a
    /// fraction of it: upper arm (shoulder to elbow marker; the acromion marker rides with the
    /// shoulder girdle), forearm (elbow to wrist centre), wrist bar (radial to ulnar), hand
    /// (wrist centre to finger).
    pub segment_tolerance: [f64; 4],
    /// Two markers count as swapped between frames when their exchanged assignment moves them
    /// less than this fraction of the direct one,
    pub swap_ratio: f64,
    /// ... and the direct one moves them more than this [m] in all.
    pub swap_min_m: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_speed_m_s: 10.0,
            speed_window_s: 0.02,
            segment_tolerance: [0.30, 0.15, 0.50, 0.50],
            swap_ratio: 0.5,
            swap_min_m: 0.02,
        }
    }
}

/// The segments' names, in [`Limits::segment_tolerance`]'s order.
pub const SEGMENTS: [&str; 4] = ["upper arm", "forearm", "wrist bar", "hand"];

/// One repair of implausible data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Repair {
    /// `swap`, `speed` or `segment`.
    pub check: String,
    /// The marker, or the two markers (`RWRA/RWRB`).
    pub marker: String,
    /// First frame changed (0-based).
    pub first: usize,
    /// Last frame changed (0-based).
    pub last: usize,
    /// What was measured, with its limit.
    pub figure: String,
}

/// A finding: the first implausible frame of one kind.
struct Finding {
    check: &'static str,
    /// Track indices involved (one or two; a segment's ends, the wrist centre as its two markers).
    tracks: Vec<usize>,
    marker: String,
    /// The frame the error names.
    frame: usize,
    /// The frames a repair changes.
    first: usize,
    last: usize,
    figure: String,
}

/// The most repairs made to one recording before it is refused.
pub const MAX_REPAIRS: usize = 32;

/// Checks the tracks of `arm` and `torso` (labels; absent ones skipped) of `m` against `limits`:
/// with `on` = error, the first finding is the error; with repair, every finding is mended in
/// place, one at a time and re-checked (at most [`MAX_REPAIRS`]), and listed.
pub fn screen(
    m: &mut Markers,
    arm: &ArmLabels,
    torso: &[&str],
    limits: &Limits,
    on: OnImplausible,
    path: &Path,
) -> Result<Vec<Repair>, DemoError> {
    let mut repairs = Vec::new();
    for pass in 0..=MAX_REPAIRS {
        let Some(f) = first_finding(m, arm, torso, limits) else { return Ok(repairs) };
        if on == OnImplausible::Error || pass == MAX_REPAIRS {
            let again = if pass > 0 { " (still, after the repairs)" } else { "" };
            return Err(DemoError::Implausible {
                path: path.into(),
                frame: f.frame,
                marker: f.marker,
                message: format!("{}{again}", f.figure),
            });
        }
        mend(m, &f);
        repairs.push(Repair {
            check: f.check.into(),
            marker: f.marker,
            first: f.first,
            last: f.last,
            figure: f.figure,
        });
    }
    Ok(repairs)
}

fn mend(m: &mut Markers, f: &Finding) {
    if f.check == "swap" {
        let (a, b) = (f.tracks[0], f.tracks[1]);
        for l in f.first..=f.last {
            let (pa, pb) = (m.tracks[a][l], m.tracks[b][l]);
            m.tracks[a][l] = pb;
            m.tracks[b][l] = pa;
        }
    } else {
        for &k in &f.tracks {
            for l in f.first..=f.last {
                m.tracks[k][l] = None;
            }
        }
    }
}

fn first_finding(m: &Markers, arm: &ArmLabels, torso: &[&str], limits: &Limits) -> Option<Finding> {
    let index = |label: &str| m.index(label);
    let limb: Vec<(usize, &str)> = arm.all().into_iter().filter_map(|l| Some((index(l)?, l))).collect();
    swap(m, &limb, limits)
        .or_else(|| {
            let all = limb.iter().copied().chain(torso.iter().filter_map(|l| Some((index(l)?, *l))));
            all.into_iter().find_map(|(k, label)| speed(m, k, label, limits))
        })
        .or_else(|| segment(m, arm, &index, limits))
}

/// How far markers `a` and `b` move from frame `l` to the next, as labelled and if exchanged
/// [m]: (direct, crossed); `None` where either is lost at either frame.
fn exchange(m: &Markers, a: usize, b: usize, l: usize) -> Option<(f64, f64)> {
    let (a0, a1, b0, b1) = (m.tracks[a][l]?, m.tracks[a][l + 1]?, m.tracks[b][l]?, m.tracks[b][l + 1]?);
    Some(((a1 - a0).norm() + (b1 - b0).norm(), (a1 - b0).norm() + (b1 - a0).norm()))
}

/// The frames of `limits`' speed window at `m`'s rate (at least one).
fn speed_frames(m: &Markers, limits: &Limits) -> usize {
    ((limits.speed_window_s * m.rate_hz).ceil() as usize).max(1)
}

/// The speed [m/s] of `track` over the `w` frames from frame `l`, at `rate_hz`; `None` where
/// either end is lost.
fn window_speed(track: &[Option<Vector3<f64>>], l: usize, w: usize, rate_hz: f64) -> Option<f64> {
    Some((track[l + w]? - track[l]?).norm() * rate_hz / w as f64)
}

/// Two of the arm's markers exchanged between consecutive frames: the first such transition,
/// repaired by exchanging the tracks until they swap back (or to the end).
fn swap(m: &Markers, limb: &[(usize, &str)], limits: &Limits) -> Option<Finding> {
    let n = m.frames();
    let crossing = |a: usize, b: usize, l: usize| {
        exchange(m, a, b, l)
            .filter(|&(direct, crossed)| direct > limits.swap_min_m && crossed < limits.swap_ratio * direct)
    };
    for l in 0..n.saturating_sub(1) {
        for (i, &(a, la)) in limb.iter().enumerate() {
            for &(b, lb) in &limb[i + 1..] {
                let Some((direct, crossed)) = crossing(a, b, l) else { continue };
                let last = (l + 1..n - 1).find(|&r| crossing(a, b, r).is_some()).unwrap_or(n - 1);
                return Some(Finding {
                    check: "swap",
                    tracks: vec![a, b],
                    marker: format!("{la}/{lb}"),
                    frame: l + 1,
                    first: l + 1,
                    last,
                    figure: format!("{la} and {lb} exchange places between frames {l} and {} (they move {:.3} m as labelled, {:.3} m if exchanged)", l + 1, direct, crossed),
                });
            }
        }
    }
    None
}

/// A marker faster than `limits.max_speed_m_s` over the speed window: the first such frame,
/// repaired by dropping the frames until the marker jumps back (or the shorter side of the jump).
fn speed(m: &Markers, k: usize, label: &str, limits: &Limits) -> Option<Finding> {
    let track = &m.tracks[k];
    let n = track.len();
    let w = speed_frames(m, limits);
    let (l, v) = (0..n.saturating_sub(w))
        .find_map(|l| window_speed(track, l, w, m.rate_hz).filter(|&v| v > limits.max_speed_m_s).map(|v| (l, v)))?;
    let step = |j: usize| -> f64 {
        match (track[j], track.get(j + 1).copied().flatten()) {
            (Some(a), Some(b)) => (b - a).norm(),
            _ => 0.0,
        }
    };
    let j = (l..l + w).max_by(|&a, &b| step(a).total_cmp(&step(b))).expect("a window");
    let (jump, from) = (step(j), track[j].expect("seen"));
    let back = (j + 1..n - 1)
        .find(|&r| step(r) > 0.5 * jump && track[r + 1].is_some_and(|p: Vector3<f64>| (p - from).norm() < 0.5 * jump));
    let (first, last) = match back {
        Some(r) => (j + 1, r),
        None if j + 1 < n - j - 1 => (0, j),
        None => (j + 1, n - 1),
    };
    Some(Finding {
        check: "speed",
        tracks: vec![k],
        marker: label.into(),
        frame: j + 1,
        first,
        last,
        figure: format!(
            "moves {jump:.3} m between frames {j} and {} ({v:.1} m/s over {:.0} ms; an arm's markers stay below {} m/s)",
            j + 1,
            1000.0 * w as f64 / m.rate_hz,
            limits.max_speed_m_s
        ),
    })
}

/// A segment's length [m] at a frame, `None` where an end is not seen.
type LengthAt<'a> = dyn Fn(usize) -> Option<f64> + 'a;

/// Segment `s` of [`SEGMENTS`] over the frames: the tracks at its ends (the wrist centre as its
/// two markers), its name, and its length [m] where its ends are seen; `None` where the file
/// lacks one of its markers.
fn segment_lengths(
    m: &Markers,
    arm: &ArmLabels,
    index: &dyn Fn(&str) -> Option<usize>,
    s: usize,
) -> Option<(Vec<usize>, String, Vec<Option<f64>>)> {
    let (sho, elb) = (index(&arm.shoulder)?, index(&arm.elbow)?);
    let (wra, wrb) = (index(&arm.wrist_radial)?, index(&arm.wrist_ulnar)?);
    let at = |k: usize, l: usize| m.tracks[k][l];
    let mid = |l: usize| Some((at(wra, l)? + at(wrb, l)?) / 2.0);
    let (tracks, name, ends): (Vec<usize>, String, Box<LengthAt>) = match s {
        0 => (
            vec![sho, elb],
            format!("{}-{}", arm.shoulder, arm.elbow),
            Box::new(move |l| Some((at(elb, l)? - at(sho, l)?).norm())),
        ),
        1 => (
            vec![elb, wra, wrb],
            format!("{}-wrist centre", arm.elbow),
            Box::new(move |l| Some((mid(l)? - at(elb, l)?).norm())),
        ),
        2 => (
            vec![wra, wrb],
            format!("{}-{}", arm.wrist_radial, arm.wrist_ulnar),
            Box::new(move |l| Some((at(wrb, l)? - at(wra, l)?).norm())),
        ),
        _ => {
            let label = arm.finger.as_deref()?;
            let fin = index(label)?;
            (
                vec![fin, wra, wrb],
                format!("wrist centre-{label}"),
                Box::new(move |l| Some((at(fin, l)? - mid(l)?).norm())),
            )
        }
    };
    Some((tracks, name, (0..m.frames()).map(ends).collect()))
}

/// The median of the lengths seen (at least three).
fn median(lengths: &[Option<f64>]) -> Option<f64> {
    let mut seen: Vec<f64> = lengths.iter().flatten().copied().collect();
    seen.sort_by(f64::total_cmp);
    (seen.len() >= 3).then(|| seen[seen.len() / 2])
}

/// A segment whose length strays from its median by more than its tolerance: the first such
/// frame, repaired by dropping both ends' markers over the stretch that strays.
fn segment(m: &Markers, arm: &ArmLabels, index: &dyn Fn(&str) -> Option<usize>, limits: &Limits) -> Option<Finding> {
    (0..SEGMENTS.len()).find_map(|s| {
        let (tracks, marker, lengths) = segment_lengths(m, arm, index, s)?;
        let median = median(&lengths)?;
        let tol = limits.segment_tolerance[s];
        let off = |l: usize| lengths[l].is_some_and(|x| (x - median).abs() > tol * median);
        let first = (0..lengths.len()).find(|&l| off(l))?;
        let last = (first..lengths.len()).take_while(|&l| off(l) || lengths[l].is_none()).last().expect("first is off");
        let x = lengths[first].expect("measured");
        Some(Finding {
            check: "segment",
            tracks,
            marker,
            frame: first,
            first,
            last,
            figure: format!(
                "the {} is {x:.3} m long here and {median:.3} m over the recording (median): {:+.0}%, beyond the {:.0}% skin markers allow",
                SEGMENTS[s],
                100.0 * (x / median - 1.0),
                100.0 * tol
            ),
        })
    })
}

/// How close a recording comes to each limit: the fastest marker over the speed window [m/s]
/// (and its label), each segment's largest departure from its median (a fraction), and the
/// smallest ratio of exchanged to direct motion of two markers that moved more than
/// `swap_min_m` between frames (infinite where none did).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Margins {
    /// The fastest marker's speed [m/s].
    pub max_speed_m_s: f64,
    /// Its label.
    pub fastest: String,
    /// Per segment ([`SEGMENTS`]), the largest |length / median - 1| (NaN where unmeasured).
    pub segment_departure: [f64; 4],
    /// The smallest exchanged-to-direct ratio.
    pub min_swap_ratio: f64,
}

/// The [`Margins`] of `m`'s tracks of `arm` and `torso` under `limits`' windows.
pub fn margins(m: &Markers, arm: &ArmLabels, torso: &[&str], limits: &Limits) -> Margins {
    let index = |label: &str| m.index(label);
    let w = speed_frames(m, limits);
    let limb_labels = arm.all();
    let (mut max_speed_m_s, mut fastest) = (0.0f64, String::new());
    for label in limb_labels.iter().chain(torso) {
        let Some(k) = index(label) else { continue };
        let t = &m.tracks[k];
        for l in 0..t.len().saturating_sub(w) {
            if let Some(v) = window_speed(t, l, w, m.rate_hz).filter(|&v| v > max_speed_m_s) {
                (max_speed_m_s, fastest) = (v, label.to_string());
            }
        }
    }
    let limb: Vec<usize> = limb_labels.iter().filter_map(|l| index(l)).collect();
    let mut min_swap_ratio = f64::INFINITY;
    for (i, &a) in limb.iter().enumerate() {
        for &b in &limb[i + 1..] {
            for l in 0..m.frames().saturating_sub(1) {
                if let Some((direct, crossed)) = exchange(m, a, b, l).filter(|&(direct, _)| direct > limits.swap_min_m)
                {
                    min_swap_ratio = min_swap_ratio.min(crossed / direct);
                }
            }
        }
    }
    let segment_departure = std::array::from_fn(|s| {
        segment_lengths(m, arm, &index, s)
            .and_then(|(_, _, lengths)| {
                let median = median(&lengths)?;
                Some(lengths.iter().flatten().map(|x| (x / median - 1.0).abs()).fold(0.0, f64::max))
            })
            .unwrap_or(f64::NAN)
    });
    Margins { max_speed_m_s, fastest, segment_departure, min_swap_ratio }
}
