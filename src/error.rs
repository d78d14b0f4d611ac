/// Every failure a user can act on. Messages name the file and line, or the bend.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The cause is part of the message and deliberately not a `source()`, so a chain
    /// printer (`{:#}`) does not print it twice.
    #[error("cannot read {path}: {cause}")]
    Io { path: String, cause: std::io::Error },
    /// A problem at one line of an input file.
    #[error("{file}:{line}: {message}")]
    Parse {
        file: String,
        line: usize,
        message: String,
    },
    /// A problem with an input file as a whole.
    #[error("{file}: {message}")]
    Input { file: String, message: String },
    /// A bend that cannot be made as asked (index is 0-based, printed 1-based).
    #[error("bend {}: {message}", index + 1)]
    Bend { index: usize, message: String },
    /// An invalid parameter or option.
    #[error("{0}")]
    Invalid(String),
    /// A broken invariant: a bug in wirebend, not a problem with the input.
    #[error("internal error (a bug in wirebend; please report it with the input): {0}")]
    Internal(String),
}

pub type Result<T> = std::result::Result<T, Error>;

/// The text of a file people give (curves, machines, cells); the error names the path.
pub fn read_text(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|cause| Error::Io {
        path: path.display().to_string(),
        cause,
    })
}
