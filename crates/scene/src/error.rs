//! Scene errors. Every error names the scene file and a place in it: a line and column for
//! JSON that does not parse or does not fit the format, a field path (like
//! `meshes[0].screen_triangles.indices[3][1]`) for a value that parses but is not allowed.

use std::fmt;

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file itself could not be read.
    #[error("{file}: cannot read the scene file: {}", io_message(.source))]
    Read {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// Malformed JSON: a syntax error or an unexpected end of the file.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// Well-formed JSON that does not fit the format: a wrong type, an unknown field (the
    /// message lists the expected ones), a missing field, a wrong array length. `field` is
    /// the path of the value at that place (None at the top level).
    #[error("{file}:{line}:{column}: {}{message}", field_prefix(.field))]
    Format {
        file: String,
        line: usize,
        column: usize,
        field: Option<String>,
        message: String,
    },
    /// A value that fits the format but is not allowed, at a field path.
    #[error("{file}: field `{field}`: {message}")]
    Field {
        file: String,
        field: String,
        message: String,
    },
    /// [`crate::resolve`]: neither a built-in scene name nor a file.
    #[error(
        "`{name}` is neither a built-in scene nor an existing file; built-in scenes: {}",
        .builtins.join(", ")
    )]
    UnknownScene { name: String, builtins: Vec<String> },
}

impl SceneError {
    /// The scene file the error is about (None for [`SceneError::UnknownScene`]).
    pub fn file(&self) -> Option<&str> {
        match self {
            SceneError::Read { file, .. }
            | SceneError::Syntax { file, .. }
            | SceneError::Format { file, .. }
            | SceneError::Field { file, .. } => Some(file),
            SceneError::UnknownScene { .. } => None,
        }
    }

    /// The field path, for semantic errors and for format errors below the top level.
    pub fn field(&self) -> Option<&str> {
        match self {
            SceneError::Field { field, .. } => Some(field),
            SceneError::Format { field, .. } => field.as_deref(),
            _ => None,
        }
    }

    /// Line and column (1-based), for JSON syntax and format errors.
    pub fn line_column(&self) -> Option<(usize, usize)> {
        match self {
            SceneError::Syntax { line, column, .. } | SceneError::Format { line, column, .. } => {
                Some((*line, *column))
            }
            _ => None,
        }
    }

    pub(crate) fn field_err(
        file: &str,
        field: impl Into<String>,
        message: impl fmt::Display,
    ) -> Self {
        SceneError::Field {
            file: file.to_string(),
            field: field.into(),
            message: message.to_string(),
        }
    }
}

fn field_prefix(field: &Option<String>) -> String {
    field
        .as_ref()
        .map_or(String::new(), |f| format!("field `{f}`: "))
}

/// An I/O error's message without the trailing ` (os error N)`.
pub(crate) fn io_message(e: &std::io::Error) -> String {
    let s = e.to_string();
    match s.find(" (os error ") {
        Some(i) if s.ends_with(')') => s[..i].to_string(),
        _ => s,
    }
}
