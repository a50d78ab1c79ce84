//! Errors are values: every variant carries the facts a user needs to fix the
//! input (the element of a bad file, the expected and the given shape, ...).

/// The one error type of opspace.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// The text is not well-formed XML.
    #[error("malformed XML{}: {message}", line.map(|l| format!(" at line {l}")).unwrap_or_default())]
    Xml { message: String, line: Option<usize> },
    /// A URDF element is missing, has a bad attribute or a bad value.
    #[error("URDF <{element}>{}: {message}", line.map(|l| format!(" (line {l})")).unwrap_or_default())]
    Urdf { element: String, message: String, line: Option<usize> },
    /// The kinematic tree is not a tree rooted in one link (cycle, missing parent, ...).
    #[error("model topology: {0}")]
    Topology(String),
    /// A body's inertial parameters are not physical.
    #[error("inertia of body '{body}': {message}")]
    Inertia { body: String, message: String },
    /// Any other invalid model description (duplicate names, bad limits, a zero axis, ...).
    #[error("invalid model: {0}")]
    InvalidModel(String),
    /// A DH table row is invalid.
    #[error("DH table row {row}: {message}")]
    Dh { row: usize, message: String },
    /// An array has the wrong shape.
    #[error("{what}: expected shape {expected}, got {given}")]
    Shape { what: String, expected: String, given: String },
    /// An input holds NaN or an infinite value.
    #[error("{what}: non-finite value {value} at index {index}")]
    NonFinite { what: String, index: usize, value: f64 },
    /// A frame name that the model does not have. `known` holds every frame
    /// name; the message suggests the closest ones and lists all of them only
    /// when the list is short (see [`unknown_frame_message`]).
    #[error("{}", unknown_frame_message(name, known))]
    UnknownFrame { name: String, known: Vec<String> },
    /// A frame index out of range.
    #[error("frame index {index} out of range (the model has {count} frames)")]
    FrameIndex { index: usize, count: usize },
    /// An unknown built-in model name.
    #[error("unknown model '{name}'; built-in models: {}", known.join(", "))]
    UnknownModel { name: String, known: Vec<String> },
    /// An argument out of its domain (a negative gain, a non-positive step, ...).
    #[error("{what}: {message}")]
    InvalidArgument { what: String, message: String },
    /// A computation met a singularity it cannot treat (documented per function).
    #[error("singular: {0}")]
    Singular(String),
    /// A configuration's quaternion is not unit (a zero quaternion, a typo, ...).
    #[error("q[{index}..{end}]: the quaternion of joint '{joint}' has norm {norm:e}, expected 1 within {tol:e} (scalar-first w, x, y, z; opspace.interop.pinocchio converts Pinocchio's x, y, z, w)", end = index + 4)]
    Quaternion { joint: String, index: usize, norm: f64, tol: f64 },
    /// A file could not be read.
    #[error("cannot read '{path}': {message}")]
    Io { path: String, message: String },
    /// A request larger than the memory can hold (a log, a batch).
    #[error("out of memory: {what} needs {bytes:.3e} bytes")]
    OutOfMemory { what: String, bytes: f64 },
    /// A simulation diverged (NaN or runaway state).
    #[error("simulation diverged at t = {time} s (step {step}): {message}")]
    Diverged { time: f64, step: usize, message: String },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn shape(what: impl Into<String>, expected: impl Into<String>, given: impl Into<String>) -> Self {
        Error::Shape { what: what.into(), expected: expected.into(), given: given.into() }
    }
    pub fn invalid(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidArgument { what: what.into(), message: message.into() }
    }
}

/// Checks that `x` has `n` entries, all finite. (The accepted case inline: out of line it
/// was ≈ 100 instructions a call, most of them the error path's frame.)
#[inline]
pub fn check_vector(what: &str, x: &[f64], n: usize) -> Result<()> {
    if x.len() == n && all_finite(x) {
        return Ok(());
    }
    refuse_vector(what, x, n)
}

/// The error of [`check_vector`] for a refused `x`.
#[cold]
#[inline(never)]
fn refuse_vector(what: &str, x: &[f64], n: usize) -> Result<()> {
    if x.len() != n {
        return Err(Error::shape(what, format!("({n},)"), format!("({},)", x.len())));
    }
    check_finite(what, x)
}

/// Whether every entry of `x` is finite: v · 0 is ±0 for a finite v and NaN otherwise, so a
/// sum of them is 0 iff all are finite. One pass without branches, in four independent sums
/// (one sequential chain of adds was 4 cycles per entry of latency; four chains vectorise and
/// overlap). The one finiteness predicate of the crate: `check_finite`, `Model::check_q`, the
/// task Jacobian's check.
#[inline(always)]
pub(crate) fn all_finite(x: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            acc[k] += c[k] * 0.0;
        }
    }
    chunks.remainder().iter().fold((acc[0] + acc[1]) + (acc[2] + acc[3]), |s, v| s + v * 0.0) == 0.0
}

/// Checks that every entry of `x` is finite.
#[inline]
pub fn check_finite(what: &str, x: &[f64]) -> Result<()> {
    if all_finite(x) {
        return Ok(());
    }
    let (index, &value) = x.iter().enumerate().find(|(_, v)| !v.is_finite()).expect("a non-finite entry");
    Err(Error::NonFinite { what: what.into(), index, value })
}

/// An unknown-frame message lists every frame when the list is at most this long (characters).
const LIST_ALL_FRAMES: usize = 400;

/// The message of [`Error::UnknownFrame`]: the closest known names ("did you
/// mean 'ee'?"), then the full list when it is short, or only the count when it
/// is not (a humanoid's names fill thousands of characters; `frame_names` lists them).
pub fn unknown_frame_message(name: &str, known: &[String]) -> String {
    let close = closest_names(name, known, 3);
    let mut msg = format!("unknown frame '{name}'");
    if !close.is_empty() {
        let quoted: Vec<String> = close.iter().map(|c| format!("'{c}'")).collect();
        msg += &format!("; did you mean {}?", quoted.join(" or "));
    }
    let all = known.join(", ");
    if all.len() <= LIST_ALL_FRAMES {
        msg += &format!(" (known frames: {all})");
    } else {
        msg += &format!(" (the model has {} frames; frame_names lists them)", known.len());
    }
    msg
}

/// Up to `n` names of `known` closest to `name`: by edit distance (ignoring
/// case), within a third of the name's length (at least 2 edits); a name that
/// contains `name` (of 3 or more characters) counts as 1 edit away. Ties in the
/// order of `known`.
pub fn closest_names<'a>(name: &str, known: &'a [String], n: usize) -> Vec<&'a str> {
    let lower = name.to_lowercase();
    let limit = (name.chars().count() / 3).max(2);
    let mut scored: Vec<(usize, usize, &str)> = known
        .iter()
        .enumerate()
        .filter_map(|(i, k)| {
            let kl = k.to_lowercase();
            let mut d = edit_distance(&lower, &kl);
            if lower.chars().count() >= 3 && kl.contains(&lower) {
                d = d.min(1);
            }
            (d <= limit).then_some((d, i, k.as_str()))
        })
        .collect();
    scored.sort_unstable();
    scored.into_iter().take(n).map(|(_, _, k)| k).collect()
}

/// Levenshtein distance between two strings (insertions, deletions, substitutions of chars).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != cb)).min(row[j] + 1).min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_finite_finds_the_first_non_finite_entry_at_every_position() {
        for n in 0..14 {
            let mut x: Vec<f64> = (0..n).map(|k| if k % 3 == 0 { -1e308 } else { 1e308 / 14.0 * (k as f64) }).collect();
            x.iter_mut().step_by(5).for_each(|v| *v = -0.0);
            assert!(check_finite("x", &x).is_ok(), "n = {n}: finite (huge, ±0) entries pass");
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for i in 0..n {
                    let mut y = x.clone();
                    y[i] = bad;
                    if i + 2 < n {
                        y[i + 2] = f64::NAN; // a later one is not the one reported
                    }
                    match check_finite("x", &y) {
                        Err(Error::NonFinite { index, value, .. }) => {
                            assert_eq!(index, i, "n = {n}, {bad} at {i}");
                            assert!(value.is_nan() == bad.is_nan() && (bad.is_nan() || value == bad));
                        }
                        other => panic!("n = {n}, {bad} at {i}: {other:?}"),
                    }
                }
            }
        }
    }
}
