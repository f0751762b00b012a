//! Typed errors. Each variant carries the facts a user needs to act: the file, the joint or
//! link, the argument and the sizes (docs/conventions.md, item 5).
use std::path::PathBuf;

/// A robot description (URDF or MJCF) that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The URDF is not well-formed or not valid URDF.
    #[error("{path} is not a valid URDF: {message}")]
    UrdfParse {
        /// The file (or `<string>`).
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A link the chain needs is not in the URDF.
    #[error("{path}: no link named `{link}` ({hint})")]
    MissingLink {
        /// The file.
        path: PathBuf,
        /// The link looked for.
        link: String,
        /// What to do.
        hint: String,
    },
    /// The chain from base to tip has the wrong shape or joint type.
    #[error("{path}: {message}")]
    BadChain {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the joint.
        message: String,
    },
    /// A number in the description is not physical (negative mass, NaN, lower > upper, ...).
    #[error("{path}: {element}: {message}")]
    BadValue {
        /// The file.
        path: PathBuf,
        /// The joint or link.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// MuJoCo refused the MJCF.
    #[error("MuJoCo cannot load {path}: {message}")]
    MujocoLoad {
        /// The file (or `<string>`).
        path: PathBuf,
        /// MuJoCo's message.
        message: String,
    },
    /// The MJCF lacks an element our model needs.
    #[error("{path}: the MJCF has no {kind} named `{name}`; regenerate it with `cargo run --release --bin gen-mjcf`")]
    MjcfMissing {
        /// The file.
        path: PathBuf,
        /// `joint`, `body` or `actuator`.
        kind: &'static str,
        /// The name looked for.
        name: String,
    },
    /// The URDF and the MJCF disagree on a quantity.
    #[error("{path}: {element}: URDF and MJCF disagree on {quantity} (URDF {urdf}, MJCF {mjcf})")]
    Disagree {
        /// The MJCF file.
        path: PathBuf,
        /// Joint or body name.
        element: String,
        /// What differs.
        quantity: String,
        /// Our value.
        urdf: String,
        /// MuJoCo's value.
        mjcf: String,
    },
}

/// An argument of the wrong size or with non-finite entries.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// Wrong length.
    #[error("argument `{name}` has {got} entries, expected {expected}")]
    LengthMismatch {
        /// Argument name (`q`, `qd`, `qdd`, ...).
        name: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// NaN or infinity.
    #[error("argument `{name}`[{index}] is {value} (every entry must be finite)")]
    NonFinite {
        /// Argument name.
        name: &'static str,
        /// Index of the first bad entry (joint index in kinematic order).
        index: usize,
        /// The value.
        value: f64,
    },
    /// A value outside its allowed range.
    #[error("argument `{name}` = {value}: {message}")]
    OutOfRange {
        /// Argument name.
        name: &'static str,
        /// The value.
        value: f64,
        /// The allowed range or rule.
        message: String,
    },
    /// A name (preset, motion, ...) that is not one of the valid ones.
    #[error("unknown {what} `{name}`; one of: {valid}")]
    UnknownChoice {
        /// What was named (`preset`, `motion`).
        what: &'static str,
        /// The name given.
        name: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// A command-line flag's value that cannot be used.
    #[error("{flag}: {message}")]
    Flag {
        /// The flag (`--markers`).
        flag: String,
        /// What is wrong and what to give instead.
        message: String,
    },
    /// A link or frame index or name that does not exist.
    #[error("no {kind} `{name}` in this model")]
    UnknownName {
        /// `link` or `frame`.
        kind: &'static str,
        /// What was asked for.
        name: String,
    },
}

/// Checks a state vector: length `expected`, every entry finite.
pub fn check_vector(name: &'static str, v: &[f64], expected: usize) -> Result<(), InputError> {
    if v.len() != expected {
        return Err(InputError::LengthMismatch { name, expected, got: v.len() });
    }
    if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(InputError::NonFinite { name, index, value });
    }
    Ok(())
}

/// A demonstration (recording) that cannot be used. Names the file, the line or frame and the
/// marker, and says what to do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DemoError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// A line of the file is malformed.
    #[error("{path}, line {line}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A marker was lost for longer than the gap limit.
    #[error("{path}: marker {marker} is lost (0,0,0) in frames {first}..={last} ({seconds:.3} s), longer than the {limit:.3} s that may be filled; raise --max-gap or trim the recording")]
    LongGap {
        /// The file.
        path: PathBuf,
        /// Marker name.
        marker: String,
        /// First lost frame (0-based).
        first: usize,
        /// Last lost frame (0-based).
        last: usize,
        /// Length of the gap [s].
        seconds: f64,
        /// The limit [s].
        limit: f64,
    },
    /// A marker the correspondence needs has no track in the file.
    #[error("{path}: no marker labelled `{label}` (the {role}); the file's labels: {available}. Name your labels with --markers ROLE=LABEL,... (roles: shoulder, elbow, wrist_radial, wrist_ulnar, finger, c7, t10, clav, strn)")]
    MissingMarker {
        /// The file.
        path: PathBuf,
        /// The label looked for.
        label: String,
        /// What the marker is for (`right shoulder`, `thorax C7`).
        role: String,
        /// The labels the file has, comma-separated.
        available: String,
    },
    /// Marker data no human arm can produce (a jump, a segment that stretches, a label swap).
    #[error("{path}: frame {frame}, marker {marker}: {message}. A label swap or a dropout? Fix the labels, or read with --implausible repair to drop and fill the frames (reported in summary.json)")]
    Implausible {
        /// The file.
        path: PathBuf,
        /// The first implausible frame (0-based).
        frame: usize,
        /// The marker (or the segment's two markers, `RELB-RWRA`).
        marker: String,
        /// What was measured, with the figure and its limit.
        message: String,
    },
    /// The recording breaks a rule of the demonstration type.
    #[error("{path}: {message}")]
    Invalid {
        /// The file (or `synthetic:<name>`).
        path: PathBuf,
        /// What is wrong, naming the frame.
        message: String,
    },
}

/// A PSM configuration that cannot be used: from a file (`--config`), a preset or a flag.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file is not a valid configuration.
    #[error("{path}: {source}")]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: InputError,
    },
    /// A flag's value makes the configuration invalid.
    #[error("{flag}: {source}")]
    Flag {
        /// The flag with its value (`--payload 3`).
        flag: String,
        /// What is wrong.
        source: InputError,
    },
    /// A preset name or a value out of range.
    #[error(transparent)]
    Input(#[from] InputError),
}
