//! The one error type of `nasch-panels`, `nasch-plot` and `nasch-figs`. Its variant decides the exit code; `cli` renders it once.

use crate::config::ConfigError;
use std::fmt;
use std::path::PathBuf;

/// Everything that can go wrong between a command line and the files it writes.
#[derive(Debug)]
pub enum Error {
    /// The command line is wrong.
    Usage(String),
    /// A config file is wrong.
    Config(ConfigError),
    /// Other input is unusable: an `--out` directory, a `configs/` folder, an `--only` id.
    Input(String),
    /// A run could not be done (the engine or the theory refused its parameters).
    Run(String),
    /// Drawing a picture failed.
    Plot(String),
    /// A file could not be read or written.
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// Something went wrong for one panel.
    Panel {
        /// The panel's id.
        id: String,
        /// Its error.
        error: Box<Error>,
    },
    /// The caller stopped the run (a Python caller's Ctrl-C); nothing was written.
    Interrupted,
}

impl Error {
    /// 2 for bad input (nothing was written for it), 1 for a failure while running or writing.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Usage(_) | Error::Config(_) | Error::Input(_) => 2,
            Error::Run(_) | Error::Plot(_) | Error::Io { .. } | Error::Interrupted => 1,
            Error::Panel { error, .. } => error.exit_code(),
        }
    }

    /// This error, said about panel `id`.
    pub fn in_panel(self, id: &str) -> Error {
        Error::Panel {
            id: id.to_string(),
            error: Box::new(self),
        }
    }

    /// A file error.
    pub fn io(path: impl Into<PathBuf>, e: impl fmt::Display) -> Error {
        Error::Io {
            path: path.into(),
            message: e.to_string(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Usage(m) | Error::Input(m) | Error::Run(m) => write!(f, "{m}"),
            Error::Config(e) => write!(f, "{e}"),
            Error::Plot(m) => write!(f, "plotting failed: {m}"),
            Error::Io { path, message } => write!(f, "{}: {message}", path.display()),
            Error::Panel { id, error } => write!(f, "{id}: {error}"),
            Error::Interrupted => write!(f, "interrupted; nothing was written"),
        }
    }
}

impl std::error::Error for Error {}

impl From<ConfigError> for Error {
    fn from(e: ConfigError) -> Error {
        Error::Config(e)
    }
}

/// The exit code of a command that met `errors` (0 when there were none): the largest code.
pub fn exit_code<'a>(errors: impl IntoIterator<Item = &'a Error>) -> u8 {
    errors.into_iter().map(Error::exit_code).max().unwrap_or(0)
}
