//! Typed errors of the library.
//!
//! Every error that bad input can cause is an [`Error::Input`]: it names the file (or `<flags>`,
//! `<inline>`), the field or line, and what is wrong, so that the binary can print one
//! `error:` line and exit 2. Reading problems and maps, the builder and the [`Problem`] methods
//! return errors for bad input; a few lower-level functions that take data already checked
//! (such as [`Graph::from_edges`] and `ExactEvaluator::set_path`) assume it valid and say so in
//! their docs.
//!
//! [`Problem`]: crate::Problem
//! [`Graph::from_edges`]: crate::graph::Graph::from_edges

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
        let field = safe(&field.to_string(), MAX_FIELD);
        Error::Input {
            file: safe(&file.to_string(), usize::MAX),
            location: if field.is_empty() {
                String::new()
            } else {
                format!("{field}: ")
            },
            message: safe_message(&message.to_string()),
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

/// Longest field path an error prints, in characters.
const MAX_FIELD: usize = 120;
/// Longest quoted (`` `…` ``) stretch an error message prints, in characters.
const MAX_QUOTED: usize = 40;
/// Longest error message, in characters.
const MAX_MESSAGE: usize = 1000;

/// `text` with control characters (C0, DEL, C1) written as `\u{…}` escapes, so that an error
/// cannot drive a terminal, cut to `max` characters (then `...`).
fn safe(text: &str, max: usize) -> String {
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == max {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.push_str(&c.escape_unicode().to_string());
        } else {
            out.push(c);
        }
    }
    out
}

/// An error message made safe to print: [`safe`], with every stretch quoted in backticks cut to
/// [`MAX_QUOTED`] characters, and the whole to [`MAX_MESSAGE`].
fn safe_message(message: &str) -> String {
    let mut out = String::new();
    for (i, part) in message.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        // Odd parts lie between backticks.
        out.push_str(&safe(
            part,
            if i % 2 == 1 { MAX_QUOTED } else { MAX_MESSAGE },
        ));
    }
    safe(&out, MAX_MESSAGE)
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
