//! The grid of a sweep: which configuration keys `--set` takes, their values (`a:b:step`,
//! lists, `true`/`false`/`none`), a value applied to a configuration (validated), the cases of a
//! grid with their keys, and `--shard i/n`. Works on the configuration's JSON form, so that every
//! numeric or boolean field can be swept without a list to keep in step.
use serde_json::Value;

use super::{options, sha256_hex, Axis, CaseSpec, Spec, SweepError};
use crate::phase_space::config::PsmConfig;

/// The configuration's one free text, the preset's name: a label, not a setting (a sweep's cases
/// are named by their keys and values).
const LABEL: &str = "name";

/// Every key `--set` accepts: the numeric and boolean leaves of the configuration
/// (`constraints.torque_limit` also takes `none`) and its choices (`entry_ramp`,
/// `arrival_shape`, `departure_shape`, `basis`: a word naming a variant); not the preset's name.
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
            Value::Number(_) | Value::Bool(_) | Value::Null | Value::String(_) if prefix != LABEL => {
                out.push(prefix.to_string())
            }
            _ => {}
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
    if key == LABEL || matches!(target, Value::Object(_) | Value::Array(_)) {
        return Err(unknown());
    }
    let bad = |message: String| SweepError::BadValues { arg: format!("{key}={value}"), message };
    *target = match (&*target, value) {
        (Value::Bool(_), Value::Bool(_)) => value.clone(),
        (Value::Bool(_), _) => return Err(bad("this field takes true or false".into())),
        // A choice (entry_ramp): the word is checked against its variants below.
        (Value::String(_), Value::String(_)) => value.clone(),
        (Value::String(_), _) => return Err(bad("this field takes a word (one of its variants)".into())),
        // Integer fields (cut_points, degree, alternations): the value must be a whole number.
        (Value::Number(n), Value::Number(v)) if n.is_u64() => match v.as_f64() {
            Some(f) if f >= 0.0 && f.fract() == 0.0 => Value::from(f as u64),
            _ => return Err(bad("this field takes a whole number >= 0".into())),
        },
        (_, Value::Number(_) | Value::Null) => value.clone(),
        (_, Value::String(w)) => return Err(bad(format!("`{w}` is not a number; this field takes a number"))),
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
        let nums: Vec<f64> = parts
            .iter()
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad("a range is a:b:step with three numbers, e.g. 0:2:0.05"))?;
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
            // A word names a variant of a choice (entry_ramp=quintic, basis=about-goal).
            s if s.starts_with(|c: char| c.is_ascii_alphabetic())
                && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') =>
            {
                Ok(Value::String(s.into()))
            }
            s => s
                .parse::<f64>()
                .ok()
                .filter(|f| f.is_finite())
                .map(Value::from)
                .ok_or_else(|| bad(&format!("`{s}` is not a number, true, false, none or a word"))),
        })
        .collect()
}

/// `base` with one `--set KEY=VALUE` applied (the sweep's grammar and checks, one value: a grid
/// is `sweep`'s), for the commands that run one configuration (`validate --corpus`, `learn`).
pub fn set_one(base: &PsmConfig, arg: &str) -> Result<PsmConfig, SweepError> {
    let axis = parse_set(arg, base)?;
    let [value] = &axis.values[..] else {
        return Err(SweepError::BadValues { arg: arg.into(), message: "one value here (grids are `sweep`'s)".into() });
    };
    apply(base, &axis.key, value)
}

/// `key=values` of one `--set`, the key checked against `base`.
pub fn parse_set(arg: &str, base: &PsmConfig) -> Result<Axis, SweepError> {
    let (key, values) = arg.split_once('=').ok_or_else(|| SweepError::BadValues {
        arg: arg.into(),
        message: "expected key=v1,v2,... or key=a:b:step".into(),
    })?;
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
    let (i, n) = (
        i.trim().parse::<usize>().map_err(|_| SweepError::BadShard(text.into()))?,
        n.trim().parse::<usize>().map_err(|_| SweepError::BadShard(text.into()))?,
    );
    if n == 0 || i >= n {
        return Err(SweepError::BadShard(text.into()));
    }
    Ok((i, n))
}

/// The grid's cases, in order (the last axis fastest).
pub fn cases(spec: &Spec) -> Result<Vec<CaseSpec>, SweepError> {
    let mut combos: Vec<Vec<Value>> = vec![vec![]];
    for axis in &spec.axes {
        combos = combos
            .into_iter()
            .flat_map(|c| axis.values.iter().map(move |v| [c.clone(), vec![v.clone()]].concat()))
            .collect();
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
            let identity = serde_json::json!({ "motion": spec.motion, "demo": spec.demo_sha256, "arm": spec.arm, "config": cfg, "settle_s": opts.settle_s, "coriolis": opts.coriolis, "task": spec.task });
            let key = sha256_hex(identity.to_string().as_bytes());
            Ok(CaseSpec { index, values, config: cfg, key })
        })
        .collect()
}

fn describe(axes: &[Axis], values: &[Value]) -> String {
    axes.iter().zip(values).map(|(a, v)| format!("{}={v}", a.key)).collect::<Vec<_>>().join(" ")
}
