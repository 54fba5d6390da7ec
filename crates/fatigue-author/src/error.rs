//! Everything that can stop a run; every message names the file and the place.

#[derive(Debug, thiserror::Error)]
pub enum AuthorError {
    /// Bad input or usage (exit code 2).
    #[error("{0}")]
    Input(String),
}

impl From<fatigue_pxr::PxrError> for AuthorError {
    fn from(e: fatigue_pxr::PxrError) -> Self {
        AuthorError::Input(e.to_string())
    }
}
impl From<fatigue_signals::SignalError> for AuthorError {
    fn from(e: fatigue_signals::SignalError) -> Self {
        AuthorError::Input(e.to_string())
    }
}
impl From<fatigue_physiology::PhysiologyError> for AuthorError {
    fn from(e: fatigue_physiology::PhysiologyError) -> Self {
        AuthorError::Input(e.to_string())
    }
}
impl From<fatigue_motion::MotionError> for AuthorError {
    fn from(e: fatigue_motion::MotionError) -> Self {
        AuthorError::Input(e.to_string())
    }
}
impl From<fatigue_rig::RigError> for AuthorError {
    fn from(e: fatigue_rig::RigError) -> Self {
        AuthorError::Input(e.to_string())
    }
}
impl From<crate::output::OutputError> for AuthorError {
    fn from(e: crate::output::OutputError) -> Self {
        AuthorError::Input(e.to_string())
    }
}
