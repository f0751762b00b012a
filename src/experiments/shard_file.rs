//! A run split into shards for a Slurm job array (docs/sweeps.md): shard i of n runs the units of
//! the run (cases, recordings) whose index is i mod n and writes their rows, with the run's key,
//! to a CBOR file in its folder (every f64 bit for bit, NaN and infinity included, which JSON
//! cannot carry); the merge reads every shard's file, checks that each belongs to this run and
//! that together they hold every unit exactly once, and gives the rows in unit order, as one
//! process has them. `corpus_shards` (the corpus and its Monte Carlo) and `claims`'
//! per-recording studies (`claims_run::recording_shards`) are written this way.
use std::fmt::Debug;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::error::ExperimentError;
use crate::demo::corpus::{recording_name, sha256_hex};

/// What one shard ran and its rows.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardFile<T> {
    /// The kind of run (its readers refuse another).
    pub format: String,
    /// Its version.
    pub version: u32,
    /// The run's key: sha256 of its identity (recordings, flags, configuration).
    pub key: String,
    /// This shard's index and the number of shards.
    pub shard: (usize, usize),
    /// Units in the whole run.
    pub units: usize,
    /// The units this shard ran, by index in the run, with their rows.
    pub rows: Vec<(usize, T)>,
}

/// What a merge expects of every shard: the file's name in each folder, its format and version,
/// the run's key, and the unit's name in messages ("case", "recording").
#[derive(Debug, Clone, Copy)]
pub struct Expected<'a> {
    /// The file a shard writes in its folder.
    pub file: &'a str,
    /// [`ShardFile::format`].
    pub format: &'a str,
    /// [`ShardFile::version`].
    pub version: u32,
    /// [`ShardFile::key`].
    pub key: &'a str,
    /// What a unit is called.
    pub unit: &'a str,
}

/// Writes `shard` to `dir/file` (creating `dir`), after checking that its rows come back from
/// their serialisation as they are: a field its type leaves out (`#[serde(skip)]`) would merge
/// into other files than one process writes.
pub fn write_shard<T: Serialize + DeserializeOwned + Debug>(
    shard: &ShardFile<T>,
    dir: &Path,
    file: &str,
) -> Result<(), ExperimentError> {
    let mut bytes = Vec::new();
    ciborium::into_writer(shard, &mut bytes).expect("rows serialise to memory");
    let back: Result<ShardFile<T>, _> = ciborium::from_reader(bytes.as_slice());
    if back.map(|b| format!("{b:?}")).ok() != Some(format!("{shard:?}")) {
        return Err(ExperimentError::run(
            format!("shard {}/{}", shard.shard.0, shard.shard.1),
            "its rows do not come back from the shard file as they are (a field left out of their serialisation)",
        ));
    }
    std::fs::create_dir_all(dir).map_err(ExperimentError::write(dir))?;
    let path = dir.join(file);
    crate::io::write_atomic(&path, &bytes).map_err(ExperimentError::write(&path))
}

/// The rows of the shards in `dirs` (each a shard's folder), in unit order, checked against
/// `expected`: each file of that format and version and run, the same number of units in all,
/// every unit in exactly one.
pub fn read_shards<T: DeserializeOwned>(dirs: &[PathBuf], expected: Expected<'_>) -> Result<Vec<T>, ExperimentError> {
    let Expected { file, format, version, key, unit } = expected;
    let mut units: Vec<Option<(T, PathBuf)>> = Vec::new();
    let mut total = None;
    for dir in dirs {
        let path = dir.join(file);
        let bad = |m: String| ExperimentError::results(&path, m);
        let bytes = std::fs::read(&path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let shard: ShardFile<T> =
            ciborium::from_reader(bytes.as_slice()).map_err(|e| bad(format!("not a shard file: {e}")))?;
        if shard.format != format || shard.version != version {
            return Err(bad(format!(
                "format {} version {}, expected {format} version {version}",
                shard.format, shard.version
            )));
        }
        if shard.key != key {
            return Err(bad(
                "a shard of another run (other recordings, flags or plant): merge with the flags it ran with".into(),
            ));
        }
        if *total.get_or_insert(shard.units) != shard.units {
            return Err(bad(format!("{} {unit}s, the other shards {}", shard.units, total.unwrap_or(0))));
        }
        units.resize_with(shard.units, || None);
        for (index, rows) in shard.rows {
            match units.get_mut(index) {
                Some(slot @ None) => *slot = Some((rows, dir.clone())),
                Some(Some((_, first))) => {
                    return Err(bad(format!("{unit} {index} is also in {}", first.display())));
                }
                None => return Err(bad(format!("{unit} {index} of a run of {} {unit}s", shard.units))),
            }
        }
    }
    let missing: Vec<usize> = units.iter().enumerate().filter(|(_, c)| c.is_none()).map(|(k, _)| k).collect();
    if !missing.is_empty() || units.is_empty() {
        return Err(ExperimentError::run(
            "merge",
            format!(
                "{unit}s {missing:?} of {} are in none of the shards given: run their shards and merge again",
                units.len()
            ),
        ));
    }
    Ok(units.into_iter().flatten().map(|(rows, _)| rows).collect())
}

/// Every recording's name and the sha256 of its bytes: the part of a run's key that names its
/// data.
pub fn recordings_identity(files: &[PathBuf]) -> Result<Vec<(String, String)>, ExperimentError> {
    files
        .iter()
        .map(|f| {
            let bytes = std::fs::read(f).map_err(|e| ExperimentError::run(f.display().to_string(), e.to_string()))?;
            Ok((recording_name(f), sha256_hex(&bytes)))
        })
        .collect()
}
