//! Why an artifact could not be built: the typed error of its stage, or a file of the
//! cache that could not be read or written (named).

/// A file or directory that could not be read or written, named. The OS error is part of
/// the message, not a chained source: printed once.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {err}")]
pub struct PathError {
    pub path: String,
    pub err: std::io::Error,
}

impl PathError {
    /// The wrapper of an I/O error on `path`.
    pub fn at(path: impl std::fmt::Display) -> impl FnOnce(std::io::Error) -> PathError {
        let path = path.to_string();
        move |err| PathError { path, err }
    }
}

/// An artifact that could not be built.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// A file or directory of the cache (its lock, its partial directory, a written file).
    #[error(transparent)]
    File(#[from] PathError),
    #[error(transparent)]
    Generate(#[from] crate::network::io::BuildError),
    #[error(transparent)]
    Shear(#[from] crate::shear::run_files::RunFileError),
    #[error(transparent)]
    Collapse(#[from] crate::collapse::build::BuildError),
    #[error(transparent)]
    Bench(#[from] crate::bench::BuildError),
    /// A figure or the claims table that could not be rendered (or its PDF made).
    #[error(transparent)]
    Render(#[from] crate::scene::render::RenderError),
}
