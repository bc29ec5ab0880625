//! Matrix equations and factorizations, with no notion of a system (the floor that
//! mirrors `scipy.linalg` and LAPACK).
//!
//! | module | what | LAPACK / SLICOT counterpart |
//! | --- | --- | --- |
//! | [`schur`] | real and complex Schur forms, reordering | `dgees`, `dtrsen`, `ztrsen` |
//! | [`svd`] | SVD kept in bidiagonal form, leading vectors on demand | `dgebrd`, `dbdsvdx` |
//! | [`sylvester`] | Sylvester equations (Bartels–Stewart, recursive blocked) | `dtrsyl`, `SB04MD` |
//! | [`lyapunov`] | continuous Lyapunov and Stein equations | `SB03MD` |
//! | [`qz`] | generalized real Schur form (QZ) and its reordering | `dgges`, `dtgsen` |
//! | [`hammarling`] | Cholesky factors of Lyapunov/Stein solutions | `SB03OD` |
//! | [`riccati`] | continuous and discrete algebraic Riccati equations | `SB02MD`, `SB02OD` |
//! | [`sign`] | both Gramian factors by the matrix sign function (no Schur form) | MORLAB `ml_lyap_sgn` |
//! | [`smith`] | both discrete-time Gramian factors by the squared Smith iteration (no Schur form) | MORLAB `ml_dlyap_smith` |
//! | [`generalized`] | bilinear / state-affine Gramians `A X Aᵀ + Σ Nᵢ X Nᵢᵀ − X + Q = 0` and the Lyapunov analogue | M-M.E.S.S. bilinear Gramians, Al-Baiyat eqs. (7)/(8) |
//! | [`matfun`] | matrix exponential and Schur–Parlett functions of a Schur factor | `scipy.linalg.expm`, `funm`, `logm` |
//! | [`hamiltonian`] | eigenvalues of real Hamiltonian matrices | `MB03XD` |
//! | [`threads`] | the thread-count policy (sequential below an order) | — |
//!
//! Nothing here calls upward into [`crate::systems`] or [`crate::mor`].

pub mod generalized;
pub mod hamiltonian;
pub mod hammarling;
pub mod lyapunov;
pub mod matfun;
pub mod qz;
pub mod riccati;
pub mod schur;
pub mod sign;
pub mod smith;
pub mod svd;
pub mod sylvester;
pub mod threads;
