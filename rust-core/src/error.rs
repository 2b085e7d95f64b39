//! The one error type of the crate: every input-driven failure names what is wrong.

/// What went wrong, with a message naming level, patch and rule where they apply.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Error {
    /// The boxes, levels or ratios break a SAMR rule.
    InvalidHierarchy(String),
    /// A field's arrays do not fit the patches or hold values the algorithm cannot use.
    InvalidField(String),
    /// A parameter of an algorithm is out of range.
    InvalidArgument(String),
    /// The caller asked the work to stop.
    Aborted,
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::InvalidHierarchy(m) => write!(f, "invalid AMR hierarchy: {m}"),
            Error::InvalidField(m) => write!(f, "invalid field: {m}"),
            Error::InvalidArgument(m) => write!(f, "invalid argument: {m}"),
            Error::Aborted => write!(f, "aborted by the caller"),
        }
    }
}

impl std::error::Error for Error {}
