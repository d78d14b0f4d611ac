/// Every failure a user can act on. Messages name the file and line, or the bend.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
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
}

pub type Result<T> = std::result::Result<T, Error>;
