//! `claims`' per-recording studies (the lowest-limits bisection, the ablation, the corpus under
//! the plant) split into shards (`claims --shard i/n`, then `--merge`) against the same studies in
//! one process: `limits/lowest_limits.csv`, `ablation.csv`, `ablation.md` and `plant/claims.csv`
//! byte-identical; and the merge's controls, each of which must fail it: a shard missing, a shard
//! given twice, a shard of another set of recordings. The Slurm test
//! (`scripts/slurm-array-test.sh`) runs the same through a real job array.
use std::path::{Path, PathBuf};

use psm::experiments::claims_run::recording_shards::{merge_recording_shards, run_recording_shard};
use psm::experiments::claims_run::{measure_recording_studies, ClaimsSpec};

fn dir(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("psm-recording-shards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    p
}

fn vicon(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/ui-prmd/vicon").join(name)
}

/// The files the per-recording studies write.
const FILES: [&str; 4] = ["limits/lowest_limits.csv", "ablation.csv", "ablation.md", "plant/claims.csv"];

/// The studies on `recordings` under `out`, run here (no shards) or read from `shards`: the files
/// they write.
fn study(recordings: &[PathBuf], shards: &[PathBuf], out: &Path) -> Result<Vec<String>, String> {
    let demo = vicon("m10_s01_e01_positions.txt.gz");
    let spec = ClaimsSpec { out, recordings, demo: &demo, docs: None, shards_from: shards };
    measure_recording_studies(&spec, &|_| {}).map_err(|e| e.to_string())?;
    Ok(FILES.iter().map(|f| std::fs::read_to_string(out.join(f)).unwrap()).collect())
}

#[test]
fn recording_shards_merge_into_the_studies_of_one_process_and_a_wrong_set_is_refused() {
    // m10 s01 e01 at 1 kg: its bisection holds at every probe, 9 of them, in about 2 s.
    let recordings = vec![vicon("m10_s01_e01_positions.txt.gz")];
    let (single, merged) = (dir("single"), dir("merged"));
    let one = study(&recordings, &[], &single).unwrap();
    let shards: Vec<PathBuf> = (0..2).map(|i| dir(&format!("shard{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        let shard = run_recording_shard(&recordings, (i, 2), s, &|_| {}).unwrap();
        assert_eq!((shard.units, shard.rows.len()), (1, 1 - i), "the one recording in shard 0");
    }
    let joined = study(&recordings, &shards, &merged).unwrap();
    assert!(one[0].lines().count() == 2 && one[0].contains("m10_s01_e01_positions.txt.gz"), "{}", one[0]);
    // 4 draws x 2 payloads x PSM and DMP, and the header.
    assert_eq!(one[3].lines().count(), 17, "{}", one[3]);
    for (file, (a, b)) in FILES.iter().zip(one.iter().zip(&joined)) {
        assert_eq!(a, b, "the merged shards' {file} differs from one process's");
    }
    // The controls: each must fail the merge, naming what is wrong.
    let err =
        |dirs: &[PathBuf], recordings: &[PathBuf]| merge_recording_shards(dirs, recordings).unwrap_err().to_string();
    let e = err(&shards[1..], &recordings);
    assert!(e.contains("recordings [0] of 1 are in none of the shards"), "{e}");
    let e = err(&[shards[0].clone(), shards[0].clone()], &recordings);
    assert!(e.contains("recording 0 is also in"), "{e}");
    let e = err(&shards, &[vicon("m10_s01_e01_positions_inc.txt.gz")]);
    assert!(e.contains("a shard of another run"), "{e}");
    // Two recordings of one file name: the rows, named by it, would mix; refused before any run.
    let twin = dir("twin").join("m10_s01_e01_positions.txt.gz");
    std::fs::create_dir_all(twin.parent().unwrap()).unwrap();
    std::fs::copy(&recordings[0], &twin).unwrap();
    let e = study(&[recordings[0].clone(), twin.clone()], &[], &dir("twin-out")).unwrap_err();
    assert!(e.contains("--corpus") && e.contains("share the file name m10_s01_e01_positions.txt.gz"), "{e}");
    let _ = std::fs::remove_dir_all(twin.parent().unwrap());
    for d in shards.iter().chain([&single, &merged]) {
        let _ = std::fs::remove_dir_all(d);
    }
}
