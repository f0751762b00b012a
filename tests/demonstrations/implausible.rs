//! Implausible marker data injected into real recordings: a wrist marker that jumps, two wrist
//! labels exchanged, an elbow marker that stretches the forearm. Each is refused naming the frame,
//! the marker and the figure; `--implausible repair` mends it and lists the repair. No recording in
//! `data/` trips a check.
use nalgebra::Vector3;
use psm::demo::plausible::OnImplausible;
use psm::demo::recording::{self, ReadOptions};
use psm::demo::uiprmd::{read_markers, MARKERS};

use super::{tmpdir, vicon, write_uiprmd};

type Tracks = Vec<Vec<Option<Vector3<f64>>>>;

fn tracks(name: &str) -> Tracks {
    read_markers(&vicon(name), 100.0).unwrap().tracks
}

fn k(label: &str) -> usize {
    MARKERS.iter().position(|m| *m == label).unwrap()
}

/// Reads `t` written as a UI-PRMD file, with `on`.
fn read(t: &Tracks, name: &str, on: OnImplausible) -> Result<psm::demo::Demonstration, String> {
    let path = tmpdir("implausible").join(name);
    write_uiprmd(&path, t);
    recording::read(&path, &ReadOptions { implausible: on, ..Default::default() }).map_err(|e| e.to_string())
}

fn max_wrist_difference(a: &psm::demo::Demonstration, b: &psm::demo::Demonstration) -> f64 {
    a.wrist.iter().zip(&b.wrist).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max)
}

#[test]
fn an_injected_wrist_jump_is_caught_with_frame_marker_and_speed() {
    let clean = tracks("m10_s01_e01_positions.txt.gz");
    let mut t = clean.clone();
    for p in t[k("RWRA")][120..125].iter_mut() {
        *p = p.map(|p| p + Vector3::new(0.0, 0.3, 0.0));
    }
    let e = read(&t, "jump.txt", OnImplausible::Error).unwrap_err();
    assert!(
        e.contains("frame 120") && e.contains("RWRA") && e.contains("m/s") && e.contains("--implausible repair"),
        "{e}"
    );
    let mended = read(&t, "jump.txt", OnImplausible::Repair).unwrap();
    let r = &mended.repairs;
    assert!(
        r.len() == 1 && r[0].check == "speed" && r[0].marker == "RWRA" && (r[0].first, r[0].last) == (120, 124),
        "{r:?}"
    );
    let original = read(&clean, "clean.txt", OnImplausible::Error).unwrap();
    let off = max_wrist_difference(&mended, &original);
    assert!(off < 0.01, "the mended wrist is {off} m from the recording's");
}

#[test]
fn exchanged_wrist_labels_are_caught_and_exchanged_back() {
    let clean = tracks("m10_s01_e01_positions.txt.gz");
    let mut t = clean.clone();
    let (a, b) = (k("RWRA"), k("RWRB"));
    let exchanged: Vec<_> = t[b][60..120].to_vec();
    let radial: Vec<_> = t[a][60..120].to_vec();
    t[a][60..120].copy_from_slice(&exchanged);
    t[b][60..120].copy_from_slice(&radial);
    let e = read(&t, "swap.txt", OnImplausible::Error).unwrap_err();
    assert!(e.contains("frame 60") && e.contains("RWRA/RWRB") && e.contains("exchange"), "{e}");
    let mended = read(&t, "swap.txt", OnImplausible::Repair).unwrap();
    assert!(
        mended.repairs.len() == 1 && (mended.repairs[0].first, mended.repairs[0].last) == (60, 119),
        "{:?}",
        mended.repairs
    );
    let original = read(&clean, "clean.txt", OnImplausible::Error).unwrap();
    assert_eq!(mended.hand, original.hand, "the labels exchanged back give the recording itself");
    assert_eq!(mended.wrist, original.wrist);
}

#[test]
fn a_stretched_forearm_is_caught() {
    let clean = tracks("m10_s01_e01_positions.txt.gz");
    let mut t = clean.clone();
    let wrist: Vec<Vector3<f64>> =
        (100..104).map(|l| (t[k("RWRA")][l].unwrap() + t[k("RWRB")][l].unwrap()) / 2.0).collect();
    for (p, w) in t[k("RELB")][100..104].iter_mut().zip(&wrist) {
        let e = p.unwrap();
        *p = Some(e + (e - w).normalize() * 0.08);
    }
    let e = read(&t, "stretch.txt", OnImplausible::Error).unwrap_err();
    assert!(e.contains("frame 100") && e.contains("RELB") && e.contains("forearm") && e.contains("15%"), "{e}");
    let mended = read(&t, "stretch.txt", OnImplausible::Repair).unwrap();
    assert_eq!(mended.repairs.len(), 1, "{:?}", mended.repairs);
    assert_eq!(mended.repairs[0].check, "segment");
}

/// No recording in `data/` (50 UI-PRMD repetitions and the C3D and TRC fixtures) trips a check.
#[test]
fn no_recording_in_the_repository_trips_a_check() {
    let mut files = psm::demo::corpus::vicon_files(None).unwrap();
    let formats = psm::demo::corpus::repo_root().join("data/mocap-formats");
    files.extend(["m10_s05_e01.c3d", "m10_s05_e01.trc"].map(|f| formats.join(f)));
    assert_eq!(files.len(), 52);
    for f in &files {
        let d = recording::read(f, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert!(d.repairs.is_empty());
    }
}
