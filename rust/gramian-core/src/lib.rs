//! gramian-core: dense matrix-equation kernels for model order reduction.
//!
//! Pure Rust on top of faer (no Python). Every routine states the equation it
//! solves and its sign convention; all return [`error::Result`] and never panic on
//! user input.

pub mod balance;
pub mod decompose;
pub mod error;
pub mod frequency;
pub mod hamiltonian;
pub mod hammarling;
pub mod hankel;
pub mod lyapunov;
pub mod norms;
pub mod riccati;
pub mod schur;
pub mod sylvester;

pub use error::{GramianError, Result};
