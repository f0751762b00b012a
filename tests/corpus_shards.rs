//! A corpus run split into shards and merged (`validate --corpus ... --shard i/n`, then
//! `--merge`) against the same run in one process: every file byte-identical, the Monte Carlo's
//! included; and the merge's controls, each of which must fail it: a shard missing, a shard given
//! twice, a shard of another run; and a case whose PSM fit fails, whose Monte Carlo figures are NaN
//! (what JSON could not carry), merged the same. The Slurm test (`scripts/slurm-array-test.sh`) runs the same
//! through a real job array.
use std::path::{Path, PathBuf};

use psm::closed_loop::Plant;
use psm::experiments::corpus_run::{recordings, CorpusSpec};
use psm::experiments::corpus_shards::{merge_shards, run_shard};
use psm::experiments::default_run::{corpus_reports, plant_reports};
use psm::experiments::plant_trials::TrialSpec;

fn dir(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("psm-shards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    p
}

fn files_of(d: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d)
        .unwrap()
        .flatten()
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect();
    v.sort();
    v
}

#[test]
fn shards_merge_into_the_files_of_one_process_and_a_wrong_set_of_shards_is_refused() {
    let files =
        recordings(&[Path::new(env!("CARGO_MANIFEST_DIR")).join("data/ui-prmd/vicon/m10_s01_e01_positions.txt.gz")])
            .unwrap();
    let spec = CorpusSpec::new(&[0.0, 1.0]);
    let plant = TrialSpec { plant: Plant::named("yumi").unwrap(), trials: 2, seed: 7, believed_kg: None };
    let (single, merged) = (dir("single"), dir("merged"));
    corpus_reports(&files, &spec, &single).unwrap();
    let cases: Vec<_> =
        psm::experiments::corpus_run::corpus_cases(&files, &spec).unwrap().into_iter().map(|(_, _, c)| c).collect();
    plant_reports(&cases, &plant, &single).unwrap();
    let shards: Vec<PathBuf> = (0..2).map(|i| dir(&format!("shard{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        let shard = run_shard(&files, &spec, Some(&plant), (i, 2), s).unwrap();
        assert_eq!((shard.units, shard.rows.len()), (2, 1), "one of the two cases in each shard");
    }
    merge_shards(&shards, &files, &spec, Some(&plant), &merged).unwrap();
    let (a, b) = (files_of(&single), files_of(&merged));
    assert_eq!(a.iter().map(|f| &f.0).collect::<Vec<_>>(), b.iter().map(|f| &f.0).collect::<Vec<_>>());
    assert!(a.iter().any(|f| f.0 == "plant.csv") && a.iter().any(|f| f.0 == "corpus.csv"));
    for (x, y) in a.iter().zip(&b) {
        assert!(x.1 == y.1, "{} differs between one process and the merged shards", x.0);
    }
    // The controls: each must fail the merge, naming what is wrong, and write nothing.
    let err = |dirs: &[PathBuf], spec: &CorpusSpec, plant: Option<&TrialSpec>| {
        let out = dir("refused");
        let e = merge_shards(dirs, &files, spec, plant, &out).unwrap_err().to_string();
        assert!(!out.exists(), "a refused merge wrote {}", out.display());
        e
    };
    let e = err(&shards[..1], &spec, Some(&plant));
    assert!(e.contains("cases [1] of 2 are in none of the shards"), "{e}");
    let e = err(&[shards[0].clone(), shards[1].clone(), shards[1].clone()], &spec, Some(&plant));
    assert!(e.contains("case 1 is also in"), "{e}");
    let e = err(&shards, &CorpusSpec::new(&[0.0, 0.5]), Some(&plant));
    assert!(e.contains("a shard of another run"), "{e}");
    let e = err(&shards, &spec, None);
    assert!(e.contains("a shard of another run"), "{e}");
    for d in shards.iter().chain([&single, &merged]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// m10 s03 e03 with 5 mm of marker noise at 1 kg: its PSM fit is infeasible, so its Monte Carlo
/// rows hold NaN (the reference error of a run that did not run); its shard merges into the same
/// files as one process, NaN included.
#[test]
fn a_failed_fit_and_its_nan_figures_merge_as_one_process_writes_them() {
    let files =
        recordings(&[Path::new(env!("CARGO_MANIFEST_DIR")).join("data/ui-prmd/vicon/m10_s03_e03_positions.txt.gz")])
            .unwrap();
    let spec = CorpusSpec {
        derive: psm::demo::derive::parse_list(&["noise5mm".to_string()]).unwrap(),
        recorded: false,
        ..CorpusSpec::new(&[1.0])
    };
    let plant = TrialSpec { plant: Plant::named("yumi").unwrap(), trials: 1, seed: 7, believed_kg: None };
    let (single, shard, merged) = (dir("nan-single"), dir("nan-shard"), dir("nan-merged"));
    corpus_reports(&files, &spec, &single).unwrap();
    let cases: Vec<_> =
        psm::experiments::corpus_run::corpus_cases(&files, &spec).unwrap().into_iter().map(|(_, _, c)| c).collect();
    plant_reports(&cases, &plant, &single).unwrap();
    let s = run_shard(&files, &spec, Some(&plant), (0, 1), &shard).unwrap();
    let psm = &s.rows[0].1.trials[0];
    assert!(!psm.ran && psm.reference_rms_rad.is_nan(), "the case's PSM fit no longer fails: {psm:?}");
    merge_shards(std::slice::from_ref(&shard), &files, &spec, Some(&plant), &merged).unwrap();
    assert!(String::from_utf8(std::fs::read(single.join("plant.csv")).unwrap()).unwrap().contains("NaN"));
    for (x, y) in files_of(&single).iter().zip(&files_of(&merged)) {
        assert!(x == y, "{} differs between one process and the merged shard", x.0);
    }
    assert_eq!(files_of(&single).len(), files_of(&merged).len());
    for d in [&single, &shard, &merged] {
        let _ = std::fs::remove_dir_all(d);
    }
}
