//! Typed errors of the library.
//!
//! Every error that bad input can cause is an [`Error::Input`]: it names the file (or `<flags>`,
//! `<inline>`), the field or line, and what is wrong, so that the binary can print one
//! `error:` line and exit 2. Nothing in the library panics on bad input.

use std::fmt;

/// The library's error type.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Invalid input: a malformed file, a value out of range, an impossible request.
    #[error("{file}: {location}{message}")]
    Input {
        /// The file (or pseudo-source such as `<flags>`) the bad value came from.
        file: String,
        /// The field or line, followed by `": "`, or empty.
        location: String,
        /// What is wrong.
        message: String,
    },
    /// A request exceeds a documented resource limit (for example `n > 24` for exact evaluation).
    #[error("{0}")]
    Limit(String),
    /// A file could not be read or written.
    #[error("{file}: {source}")]
    Io {
        /// The path.
        file: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// An input error in `file` at `field` (may be empty).
    ///
    /// ```
    /// let e = ksurv::Error::input("p.json", "traps.p", "probability 1.5 is outside [0, 1]");
    /// assert_eq!(e.to_string(), "p.json: traps.p: probability 1.5 is outside [0, 1]");
    /// ```
    pub fn input(
        file: impl fmt::Display,
        field: impl fmt::Display,
        message: impl fmt::Display,
    ) -> Self {
        let field = field.to_string();
        Error::Input {
            file: file.to_string(),
            location: if field.is_empty() {
                String::new()
            } else {
                format!("{field}: ")
            },
            message: message.to_string(),
        }
    }

    /// An I/O error on `file`.
    pub fn io(file: impl fmt::Display, source: std::io::Error) -> Self {
        Error::Io {
            file: file.to_string(),
            source,
        }
    }
}

/// At most 40 printable ASCII characters of `text`, others as `?`, for quoting input in errors
/// without echoing a file's contents.
///
/// ```
/// assert_eq!(ksurv::error::excerpt("a\tb"), "a?b");
/// ```
pub fn excerpt(text: &str) -> String {
    let mut out: String = text
        .chars()
        .take(40)
        .map(|c| {
            if c.is_ascii_graphic() || c == ' ' {
                c
            } else {
                '?'
            }
        })
        .collect();
    if text.chars().nth(40).is_some() {
        out.push_str("...");
    }
    out
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
