//! Errors of the rig stage: each names the asset and the mesh (and the offending element).

use thiserror::Error;

#[derive(Debug, Error)]
pub enum RigError {
    /// A mesh's data contradicts itself (index out of range, lengths that do not match).
    #[error("{asset}: mesh {mesh}: {message}")]
    InvalidMesh {
        asset: String,
        mesh: String,
        message: String,
    },
    /// The region configuration names something the asset does not have.
    #[error("{asset}: region config: {message}")]
    Config { asset: String, message: String },
    /// Nothing to work on.
    #[error("{asset}: {message}")]
    Empty { asset: String, message: String },
}
