//! Sweep studies: a grid over fields of the PSM configuration (payload, torque limit, cut
//! points, polynomial order, weights, gains, ...), each case fitted afresh and run closed-loop
//! in MuJoCo with PSM and DMP (the PSM adapts to its payload and limit; the DMP does not), the
//! validation metrics collected. Cases run in parallel (rayon; every run makes its own MuJoCo
//! data), each is keyed by a hash of its full configuration and written atomically to
//! `DIR/cases/<key>.json`, so a rerun skips finished cases, `--shard i/n` runs a slice, and
//! `merge` joins shards exactly. `sweep.csv`, plots and `report.md` are made from the case
//! files, in grid order, whatever the thread count or sharding. docs/sweeps.md.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::{run_case_config, Case};
use crate::io::write_atomic;
use crate::phase_space::config::PsmConfig;

/// Format name and version of a case file.
pub const CASE_FORMAT: &str = "psm-sweep-case";
/// See [`CASE_FORMAT`].
pub const CASE_VERSION: u32 = 1;

/// What can go wrong with a sweep; each names the argument, file or key and what to do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// `--set` names no field of the configuration.
    #[error("--set {key}: no such config field; valid keys: {valid}")]
    UnknownKey {
        /// The key given.
        key: String,
        /// Every valid key, comma-separated.
        valid: String,
    },
    /// A value list or range that cannot be read.
    #[error("--set {arg}: {message}")]
    BadValues {
        /// The argument.
        arg: String,
        /// What is wrong and what is expected.
        message: String,
    },
    /// A case's configuration fails validation.
    #[error("case {values}: {message}")]
    BadCase {
        /// The case's swept values.
        values: String,
        /// The validation error.
        message: String,
    },
    /// `--shard` that cannot be read.
    #[error("--shard {0}: expected i/n with 0 <= i < n (e.g. 0/4, the Slurm array index and the array size)")]
    BadShard(String),
    /// Files that cannot be read, written, or merged.
    #[error("{path}: {message}")]
    File {
        /// The file or directory.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// One swept field and its values (JSON numbers, booleans, or null for "none").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The config key, as [`valid_keys`] lists it (e.g. `payload_kg`, `weights.wp[1]`).
    pub key: String,
    /// Its values, in the order given.
    pub values: Vec<Value>,
}

/// Everything that defines a sweep: the demonstration (by content), the base configuration and
/// the axes. Shards of one sweep share its [`Spec::id`].
#[derive(Debug, Clone, Serialize)]
pub struct Spec {
    /// The motion's name (`scaption`, `pour`, ...), as in `validate`.
    pub motion: String,
    /// The demonstration's name for reports (file name or `synthetic:<motion>`).
    pub demo_name: String,
    /// SHA-256 of the demonstration's samples (its identity in case keys: shards on machines
    /// with different paths still merge).
    pub demo_sha256: String,
    /// Robot arm.
    pub arm: String,
    /// The configuration every case starts from.
    pub base: PsmConfig,
    /// The axes, outermost first; the grid is their Cartesian product.
    pub axes: Vec<Axis>,
    /// Seconds run after the nominal end of each motion.
    pub settle_s: f64,
}

/// One case of the grid.
#[derive(Debug, Clone)]
pub struct CaseSpec {
    /// Position in the grid (row order of `sweep.csv`).
    pub index: usize,
    /// The swept values, one per axis.
    pub values: Vec<Value>,
    /// The full configuration.
    pub config: PsmConfig,
    /// SHA-256 (hex) of the case's full definition: demonstration, arm, configuration, options.
    pub key: String,
}

/// A finished case as written to `cases/<key>.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseFile {
    /// [`CASE_FORMAT`].
    pub format: String,
    /// [`CASE_VERSION`].
    pub version: u32,
    /// The sweep it belongs to ([`Spec::id`]).
    pub sweep: String,
    /// The case's key.
    pub key: String,
    /// Position in the grid.
    pub index: usize,
    /// Axis keys and the case's values.
    pub values: Vec<(String, Value)>,
    /// The full configuration.
    pub config: Value,
    /// PSM and DMP rows (the `summary.json` schema of docs/results.md).
    pub rows: Vec<Value>,
}

fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of a demonstration's samples (t and the three markers, as f64 bits).
pub fn demo_sha256(d: &Demonstration) -> String {
    let mut h = Sha256::new();
    for (k, t) in d.t.iter().enumerate() {
        h.update(t.to_le_bytes());
        for p in [&d.shoulder[k], &d.elbow[k], &d.wrist[k]] {
            for v in p.iter() {
                h.update(v.to_le_bytes());
            }
        }
    }
    h.update(d.arm.to_string().as_bytes());
    hex(&h.finalize())
}

impl Spec {
    /// The sweep's identity: SHA-256 of its whole definition.
    pub fn id(&self) -> String {
        sha256_hex(serde_json::to_string(self).expect("serialisable").as_bytes())
    }
}

/// Every key `--set` accepts: the numeric and boolean leaves of the configuration
/// (`constraints.torque_limit` also takes `none`).
pub fn valid_keys(base: &PsmConfig) -> Vec<String> {
    fn walk(prefix: &str, v: &Value, out: &mut Vec<String>) {
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    walk(&p, x, out);
                }
            }
            Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(&format!("{prefix}[{i}]"), x, out);
                }
            }
            Value::Number(_) | Value::Bool(_) | Value::Null => out.push(prefix.to_string()),
            Value::String(_) => {}
        }
    }
    let mut out = Vec::new();
    walk("", &serde_json::to_value(base).expect("serialisable"), &mut out);
    out
}

/// The slot of `key` (`a.b[2].c`) in the config's JSON.
fn slot<'v>(root: &'v mut Value, key: &str) -> Option<&'v mut Value> {
    let mut v = root;
    for part in key.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, Some(rest.strip_suffix(']')?.parse::<usize>().ok()?)),
            None => (part, None),
        };
        v = v.as_object_mut()?.get_mut(name)?;
        if let Some(i) = index {
            v = v.as_array_mut()?.get_mut(i)?;
        }
    }
    Some(v)
}

/// `base` with `key` set to `value`, validated.
pub fn apply(base: &PsmConfig, key: &str, value: &Value) -> Result<PsmConfig, SweepError> {
    let mut json = serde_json::to_value(base).expect("serialisable");
    let unknown = || SweepError::UnknownKey { key: key.into(), valid: valid_keys(base).join(", ") };
    let target = slot(&mut json, key).ok_or_else(unknown)?;
    if matches!(target, Value::Object(_) | Value::Array(_) | Value::String(_)) {
        return Err(unknown());
    }
    let bad = |message: String| SweepError::BadValues { arg: format!("{key}={value}"), message };
    *target = match (&*target, value) {
        (Value::Bool(_), Value::Bool(_)) => value.clone(),
        (Value::Bool(_), _) => return Err(bad("this field takes true or false".into())),
        // Integer fields (cut_points, degree, alternations): the value must be a whole number.
        (Value::Number(n), Value::Number(v)) if n.is_u64() => match v.as_f64() {
            Some(f) if f >= 0.0 && f.fract() == 0.0 => Value::from(f as u64),
            _ => return Err(bad("this field takes a whole number >= 0".into())),
        },
        (_, Value::Number(_) | Value::Null) => value.clone(),
        _ => return Err(bad("this field takes a number".into())),
    };
    let cfg: PsmConfig = serde_json::from_value(json).map_err(|e| bad(e.to_string()))?;
    cfg.validate().map_err(|e| bad(e.to_string()))?;
    Ok(cfg)
}

/// Rounds a grid value to 1e-9 so that `0:2:0.05` gives 0.15, not 0.15000000000000002.
fn tidy(v: f64) -> f64 {
    let r = (v * 1e9).round() / 1e9;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// Values of `a:b:step` (inclusive of b within 1e-9 of a step), `v1,v2,...`, `true`, `false`,
/// `none`.
pub fn parse_values(arg: &str, text: &str) -> Result<Vec<Value>, SweepError> {
    let bad = |message: &str| SweepError::BadValues { arg: arg.into(), message: message.into() };
    let text = text.trim();
    if text.is_empty() {
        return Err(bad("no values; give v1,v2,... or a range a:b:step"));
    }
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        let nums: Vec<f64> = parts.iter().map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad("a range is a:b:step with three numbers, e.g. 0:2:0.05"))?;
        let [a, b, step] = nums[..] else { return Err(bad("a range is a:b:step with three numbers, e.g. 0:2:0.05")) };
        if !(a.is_finite() && b.is_finite() && step.is_finite()) || step <= 0.0 || b < a {
            return Err(bad("a range a:b:step needs a <= b and step > 0"));
        }
        let n = ((b - a) / step + 1e-9).floor() as usize;
        if n > 100_000 {
            return Err(bad("more than 100,000 values; use a larger step"));
        }
        return Ok((0..=n).map(|k| Value::from(tidy(a + k as f64 * step))).collect());
    }
    text.split(',')
        .map(|v| match v.trim() {
            "true" => Ok(Value::Bool(true)),
            "false" => Ok(Value::Bool(false)),
            "none" | "null" => Ok(Value::Null),
            s => s.parse::<f64>().ok().filter(|f| f.is_finite()).map(Value::from).ok_or_else(|| bad(&format!("`{s}` is not a number, true, false or none"))),
        })
        .collect()
}

/// `key=values` of one `--set`, the key checked against `base`.
pub fn parse_set(arg: &str, base: &PsmConfig) -> Result<Axis, SweepError> {
    let (key, values) = arg.split_once('=').ok_or_else(|| SweepError::BadValues { arg: arg.into(), message: "expected key=v1,v2,... or key=a:b:step".into() })?;
    let key = key.trim();
    let values = parse_values(arg, values)?;
    // Every value must make a valid config on its own (the error names the value).
    for v in &values {
        apply(base, key, v)?;
    }
    Ok(Axis { key: key.into(), values })
}

/// `i/n` of `--shard`.
pub fn parse_shard(text: &str) -> Result<(usize, usize), SweepError> {
    let (i, n) = text.split_once('/').ok_or_else(|| SweepError::BadShard(text.into()))?;
    let (i, n) = (i.trim().parse::<usize>().map_err(|_| SweepError::BadShard(text.into()))?, n.trim().parse::<usize>().map_err(|_| SweepError::BadShard(text.into()))?);
    if n == 0 || i >= n {
        return Err(SweepError::BadShard(text.into()));
    }
    Ok((i, n))
}

/// Run options every case uses.
fn options(spec: &Spec) -> RunOptions {
    RunOptions { settle_s: spec.settle_s, ..RunOptions::default() }
}

/// The grid's cases, in order (the last axis fastest).
pub fn cases(spec: &Spec) -> Result<Vec<CaseSpec>, SweepError> {
    let mut combos: Vec<Vec<Value>> = vec![vec![]];
    for axis in &spec.axes {
        combos = combos.into_iter().flat_map(|c| axis.values.iter().map(move |v| [c.clone(), vec![v.clone()]].concat())).collect();
    }
    let opts = options(spec);
    combos
        .into_iter()
        .enumerate()
        .map(|(index, values)| {
            let mut cfg = spec.base.clone();
            for (axis, v) in spec.axes.iter().zip(&values) {
                cfg = apply(&cfg, &axis.key, v).map_err(|e| SweepError::BadCase { values: describe(&spec.axes, &values), message: e.to_string() })?;
            }
            let identity = serde_json::json!({ "motion": spec.motion, "demo": spec.demo_sha256, "arm": spec.arm, "config": cfg, "settle_s": opts.settle_s, "coriolis": opts.coriolis });
            let key = sha256_hex(identity.to_string().as_bytes());
            Ok(CaseSpec { index, values, config: cfg, key })
        })
        .collect()
}

fn describe(axes: &[Axis], values: &[Value]) -> String {
    axes.iter().zip(values).map(|(a, v)| format!("{}={v}", a.key)).collect::<Vec<_>>().join(" ")
}

fn case_path(out: &Path, key: &str) -> PathBuf {
    out.join("cases").join(format!("{key}.json"))
}

/// A finished case file of this sweep, if `path` holds one (a half-written or foreign file is
/// not one: the case runs again).
fn read_case(path: &Path, sweep: &str, key: &str) -> Option<CaseFile> {
    let text = std::fs::read_to_string(path).ok()?;
    let c: CaseFile = serde_json::from_str(&text).ok()?;
    (c.format == CASE_FORMAT && c.version == CASE_VERSION && c.sweep == sweep && c.key == key).then_some(c)
}

/// Runs one case: fit under its config, PSM and DMP in MuJoCo.
fn run_one(spec: &Spec, demo: &Demonstration, case: &CaseSpec) -> CaseFile {
    let cfg = &case.config;
    let c = Case { motion: spec.motion.clone(), preset: None, demo: demo.clone(), payload_kg: cfg.payload_kg, torque_limit_nm: cfg.constraints.torque_limit, push: None };
    let rows = run_case_config(&c, cfg, &options(spec), None);
    CaseFile {
        format: CASE_FORMAT.into(),
        version: CASE_VERSION,
        sweep: spec.id(),
        key: case.key.clone(),
        index: case.index,
        values: spec.axes.iter().zip(&case.values).map(|(a, v)| (a.key.clone(), v.clone())).collect(),
        config: serde_json::to_value(cfg).expect("serialisable"),
        rows: rows.iter().map(|r| serde_json::to_value(r).expect("serialisable")).collect(),
    }
}

/// What a sweep did.
#[derive(Debug, Clone, Default)]
pub struct Outcome {
    /// Cases in the grid.
    pub grid: usize,
    /// Cases of this shard.
    pub shard: usize,
    /// Cases found finished and skipped.
    pub skipped: usize,
    /// Cases run now.
    pub ran: usize,
}

/// Runs the sweep's cases of `shard` (i, n: cases with index % n == i) on `threads` threads,
/// skipping cases already in `out/cases/`, then writes `sweep.csv`, plots and `report.md` from
/// every case of this sweep found in `out/cases/`. A progress bar when stderr is a terminal.
pub fn run(spec: &Spec, demo: &Demonstration, out: &Path, threads: usize, shard: (usize, usize)) -> Result<Outcome, SweepError> {
    let all = cases(spec)?;
    let sweep = spec.id();
    // The grid's finished cases, read once: they are skipped, and with the new ones make the outputs.
    let mut found: BTreeMap<usize, CaseFile> = all.iter().filter_map(|c| read_case(&case_path(out, &c.key), &sweep, &c.key).map(|f| (c.index, f))).collect();
    let mine: Vec<&CaseSpec> = all.iter().filter(|c| c.index % shard.1 == shard.0).collect();
    let todo: Vec<&CaseSpec> = mine.iter().copied().filter(|c| !found.contains_key(&c.index)).collect();
    std::fs::create_dir_all(out.join("cases")).map_err(|e| file_error(&out.join("cases"), e))?;
    write_json(&out.join("spec.json"), &serde_json::json!({ "sweep": sweep, "spec": spec }))?;
    let bar = indicatif::ProgressBar::new(todo.len() as u64).with_message("sweep cases");
    bar.set_style(indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed} (eta {eta})").expect("valid template"));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build().map_err(|e| file_error(Path::new("thread pool"), e))?;
    let ran: Vec<Result<CaseFile, SweepError>> = pool.install(|| {
        todo.par_iter()
            .map(|case| {
                let file = run_one(spec, demo, case);
                let r = write_json(&case_path(out, &case.key), &file).map(|()| file);
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    for file in ran {
        let file = file?;
        found.insert(file.index, file);
    }
    let found: Vec<CaseFile> = found.into_values().collect();
    write_outputs(out, &spec.axes, &found, spec.base.constraints.torque_limit)?;
    Ok(Outcome { grid: all.len(), shard: mine.len(), skipped: mine.len() - todo.len(), ran: todo.len() })
}

/// A file error naming the path.
fn file_error(path: &Path, message: impl ToString) -> SweepError {
    SweepError::File { path: path.display().to_string(), message: message.to_string() }
}

/// Writes `bytes` to `path` atomically (temporary file, rename).
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    write_atomic(path, bytes).map_err(|e| file_error(path, e))
}

/// Writes `value` as pretty JSON to `path` atomically.
fn write_json(path: &Path, value: &impl Serialize) -> Result<(), SweepError> {
    write_file(path, serde_json::to_string_pretty(value).expect("serialisable").as_bytes())
}

/// Joins the case files of `dirs` (shards of one sweep) into `out`: every case once (the same
/// key twice must be the same case), then `sweep.csv`, plots and report. Returns the number of
/// cases and how many of the grid are missing.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(usize, usize), SweepError> {
    let mut by_key: BTreeMap<String, CaseFile> = BTreeMap::new();
    let mut sweep: Option<(String, Value)> = None;
    for dir in dirs {
        let spec_path = dir.join("spec.json");
        let text = std::fs::read_to_string(&spec_path).map_err(|e| file_error(&spec_path, format!("{e} (not a sweep directory?)")))?;
        let spec: Value = serde_json::from_str(&text).map_err(|e| file_error(&spec_path, e))?;
        let id = spec["sweep"].as_str().unwrap_or_default().to_string();
        match &sweep {
            None => sweep = Some((id.clone(), spec.clone())),
            Some((first, _)) if *first != id => return Err(file_error(dir, format!("belongs to sweep {id}, not {first}: only shards of one sweep merge"))),
            _ => {}
        }
        let cases_dir = dir.join("cases");
        let entries = std::fs::read_dir(&cases_dir).map_err(|e| file_error(&cases_dir, e))?;
        let mut names: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "json")).collect();
        names.sort();
        for p in names {
            let key = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
            let Some(c) = read_case(&p, &id, &key) else { continue };
            if let Some(prev) = by_key.get(&key) {
                if serde_json::to_string(prev).ok() != serde_json::to_string(&c).ok() {
                    return Err(file_error(&p, "the same case key with different results in two shards"));
                }
            }
            by_key.insert(key, c);
        }
    }
    let (_, spec) = sweep.ok_or_else(|| file_error(Path::new("merge"), "no directories given"))?;
    let axes: Vec<Axis> = serde_json::from_value(spec["spec"]["axes"].clone()).map_err(|e| file_error(Path::new("spec.json"), e))?;
    let limit = spec["spec"]["base"]["constraints"]["torque_limit"].as_f64();
    let grid: usize = axes.iter().map(|a| a.values.len()).product();
    let mut found: Vec<CaseFile> = by_key.into_values().collect();
    found.sort_by_key(|c| c.index);
    for c in &found {
        write_json(&case_path(out, &c.key), c)?;
    }
    write_json(&out.join("spec.json"), &spec)?;
    write_outputs(out, &axes, &found, limit)?;
    Ok((found.len(), grid - found.len()))
}

/// Metric columns of `sweep.csv`, after the swept values, `controller` and `fit_status`.
pub const METRIC_COLUMNS: [&str; 17] = [
    "mean_sq_torque_norm",
    "peak_abs_torque_max",
    "peak_abs_torque",
    "limit_violations",
    "worst_violation_nm",
    "worst_violation_joint",
    "worst_violation_t_s",
    "limit_held",
    "saturations",
    "tracking_rms_rad",
    "tracking_max_rad",
    "ee_rms_m",
    "time_to_goal_s",
    "final_error_rad",
    "jerk_rms",
    "coriolis_share",
    "duration_s",
];

fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), |f| if n.is_u64() || n.is_i64() { n.to_string() } else { format!("{f:?}") }),
        Value::Bool(b) => b.to_string(),
        Value::String(s) if s.contains([',', '"', '\n']) => format!("\"{}\"", s.replace('"', "\"\"")),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The metric cells of one row (see [`METRIC_COLUMNS`]; `peak_abs_torque` as 7 numbers joined by `;`).
fn metric_cells(row: &Value) -> Vec<String> {
    let peak = row["peak_abs_torque"].as_array();
    let worst = row["worst_violation"].as_array();
    METRIC_COLUMNS
        .iter()
        .map(|&c| match c {
            "peak_abs_torque_max" => peak.map_or(String::new(), |p| format!("{:?}", p.iter().filter_map(Value::as_f64).fold(0.0, f64::max))),
            "peak_abs_torque" => peak.map_or(String::new(), |p| p.iter().map(cell).collect::<Vec<_>>().join(";")),
            "worst_violation_nm" => worst.map_or(String::new(), |w| cell(&w[0])),
            "worst_violation_joint" => worst.map_or(String::new(), |w| cell(&w[1])),
            "worst_violation_t_s" => worst.map_or(String::new(), |w| cell(&w[2])),
            other => cell(&row[other]),
        })
        .collect()
}

/// `sweep.csv`, the plots and `report.md` from the finished cases (sorted by grid index).
pub fn write_outputs(out: &Path, axes: &[Axis], found: &[CaseFile], limit: Option<f64>) -> Result<(), SweepError> {
    let mut found: Vec<&CaseFile> = found.iter().collect();
    found.sort_by_key(|c| c.index);
    let mut csv = String::from("case,key");
    for a in axes {
        csv.push(',');
        csv.push_str(&a.key);
    }
    csv.push_str(",controller,fit_status");
    for c in METRIC_COLUMNS {
        csv.push(',');
        csv.push_str(c);
    }
    csv.push('\n');
    for c in &found {
        for row in &c.rows {
            let mut cells = vec![c.index.to_string(), c.key.clone()];
            cells.extend(c.values.iter().map(|(_, v)| cell(v)));
            cells.push(cell(&row["controller"]));
            cells.push(cell(&row["fit_status"]));
            cells.extend(metric_cells(row));
            csv.push_str(&cells.join(","));
            csv.push('\n');
        }
    }
    write_file(&out.join("sweep.csv"), csv.as_bytes())?;
    if let Some(x_axis) = axes.first() {
        let series = series(&found);
        let title = format!("sweep over {}: {} cases", x_axis.key, found.len());
        crate::plots::sweep(&out.join("sweep.svg"), &title, &x_axis.key, &series).map_err(|e| file_error(&out.join("sweep.svg"), e))?;
    }
    let report = report(axes, &found, limit);
    write_file(&out.join("report.md"), report.as_bytes())?;
    Ok(())
}

/// Lines to plot against the first axis: one per controller and combination of the other axes'
/// values; points (x, [mean ||tau||^2, peak |tau|, violations, tracking RMS]) where the run has metrics.
fn series(found: &[&CaseFile]) -> Vec<crate::plots::SweepSeries> {
    let mut lines: BTreeMap<(String, String), Vec<(f64, [f64; 4])>> = BTreeMap::new();
    for c in found {
        let Some(x) = c.values.first().and_then(|(_, v)| v.as_f64()) else { continue };
        let rest = c.values.iter().skip(1).map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ");
        for row in &c.rows {
            let Some(m) = row["mean_sq_torque_norm"].as_f64() else { continue };
            let peak = row["peak_abs_torque"].as_array().map_or(0.0, |p| p.iter().filter_map(Value::as_f64).fold(0.0, f64::max));
            let viol = row["limit_violations"].as_f64().unwrap_or(0.0);
            let track = row["tracking_rms_rad"].as_f64().unwrap_or(f64::NAN);
            let label = format!("{}{}", row["controller"].as_str().unwrap_or("?").to_uppercase(), if rest.is_empty() { String::new() } else { format!(" {rest}") });
            lines.entry((rest.clone(), label)).or_default().push((x, [m, peak, viol, track]));
        }
    }
    lines.into_iter().map(|((_, label), points)| (label, points)).collect()
}

/// `report.md`: the table of cases, and under a torque limit where the PSM fit first becomes
/// infeasible and where the DMP first breaks the limit, along the first axis.
fn report(axes: &[Axis], found: &[&CaseFile], limit: Option<f64>) -> String {
    let mut s = String::from("# Sweep report\n\n");
    s.push_str(&format!("Axes: {}. Cases finished: {}. Every case: a PSM fitted under its configuration and the DMP, both run closed-loop in MuJoCo (docs/sweeps.md); all metrics in `sweep.csv`, plots in `sweep.svg`.\n\n", axes.iter().map(|a| format!("`{}` ({} values)", a.key, a.values.len())).collect::<Vec<_>>().join(" x "), found.len()));
    let first = |pred: &dyn Fn(&Value) -> bool, controller: &str| -> Option<String> {
        found.iter().find(|c| c.rows.iter().any(|r| r["controller"] == controller && pred(r))).map(|c| c.values.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", "))
    };
    let any_limit = limit.is_some() || found.iter().any(|c| c.config["constraints"]["torque_limit"].is_number());
    if any_limit {
        let infeasible = first(&|r: &Value| r["fit_status"].as_str().is_some_and(|s| s.starts_with("infeasible")), "psm");
        let dmp_breaks = first(&|r: &Value| r["limit_violations"].as_u64().is_some_and(|v| v > 0), "dmp");
        let psm_breaks = first(&|r: &Value| r["limit_held"] == Value::Bool(false), "psm");
        s.push_str("## Torque limit\n\n");
        s.push_str(&format!("- PSM fit first infeasible under the limit at: {}\n", infeasible.unwrap_or_else(|| "never in this grid".into())));
        s.push_str(&format!("- DMP first breaks the limit at: {}\n", dmp_breaks.unwrap_or_else(|| "never in this grid".into())));
        s.push_str(&format!("- PSM breaks the limit it was fitted with in MuJoCo at: {}\n\n", psm_breaks.unwrap_or_else(|| "never in this grid".into())));
    }
    s.push_str("## Cases\n\n| ");
    for a in axes {
        s.push_str(&format!("{} | ", a.key));
    }
    s.push_str("controller | fit | mean ||tau||^2 [N^2 m^2] | peak |tau| [N m] | violations | tracking RMS [rad] | time to goal [s] |\n|");
    for _ in 0..axes.len() + 7 {
        s.push_str("---|");
    }
    s.push('\n');
    for c in found {
        for r in &c.rows {
            let vals: String = c.values.iter().map(|(_, v)| format!("{} | ", cell(v))).collect();
            let num = |k: &str, p: usize| r[k].as_f64().map_or("-".to_string(), |v| format!("{v:.p$}"));
            let peak = r["peak_abs_torque"].as_array().map_or("-".to_string(), |p| format!("{:.1}", p.iter().filter_map(Value::as_f64).fold(0.0, f64::max)));
            let status = r["fit_status"].as_str().unwrap_or("").split(':').next().unwrap_or("").to_string();
            s.push_str(&format!("| {vals}{} | {status} | {} | {peak} | {} | {} | {} |\n", r["controller"].as_str().unwrap_or("?"), num("mean_sq_torque_norm", 1), cell(&r["limit_violations"]), num("tracking_rms_rad", 4), num("time_to_goal_s", 2)));
        }
    }
    s
}
