//! [`Error`]: the one error type at the library's door.

use crate::params::ParamError;
use crate::run::SimError;
use thiserror::Error;

/// Anything that can go wrong between parameters and a finished run: the
/// parameters are unusable ([`ParamError`]), or the run went wayward
/// ([`SimError`]). Both convert into it with `?`.
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter value the models cannot use.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A run that could not finish.
    #[error(transparent)]
    Sim(#[from] SimError),
}
