//! Model order reduction, one module per method family (the floor that mirrors
//! SLICOT's AB09 family). Uses [`crate::systems`] and [`crate::linalg`].
//!
//! | module | method | paper / SLICOT counterpart |
//! | --- | --- | --- |
//! | [`balance`] | Hankel singular values; square-root, balancing-free and Schur balanced truncation; singular perturbation | Moore (1981), Tombs–Postlethwaite (1987), Varga (1991), Safonov–Chiang (1989); `AB09AD`, `AB09BD` |
//! | [`dominant`] | dominant-pole truncation in the Schur basis with pole retention | paper 003 (Minh–Takaba 2011), Algorithms 2.3.1–2.3.2 |
//! | [`hankel`] | Glover's optimal Hankel-norm approximation | Glover (1984); `AB09CD` |
//! | [`decompose`] | stable/antistable additive decomposition | Enns (paper 002, ch. III); `TB01KD` |
//! | [`weighted`] | frequency-weighted balanced truncation (Enns, enhanced, Wang–Sreeram–Liu) | Enns (paper 002, Table III.1), Varga–Anderson (2003), Wang–Sreeram–Liu (1999); `AB09ID` |
//! | [`minimal`] | balanced minimal realization of error systems for their H∞/L∞ norms | Tombs–Postlethwaite (1987), Glover (1984); `AB09AD`, `AB13DD` |
//! | [`compensator`] | compensator reduction: the closed loop and its reduction error `E∞` on one Schur form | Enns (paper 002, Table IV.1); `SB16AD`, `AB13DD` |
//! | [`route`] | the Gramian solver of the balancing family: certified sign function or Schur path, with fallback | Benner, Quintana-Ortí, Quintana-Ortí (2000); `AB09AD` |
//! | [`modal`] | modal truncation: kept poles exact, selection by dominance, slowness, band or mask | MATLAB `modalsep` / `balred` modal, MORLAB `ml_ct_mt`, Varga (1995); `TB01KD` |
//! | [`limited`] | frequency- and time-limited balanced truncation | Gawronski–Juang (1990); MORLAB `ml_ct_flbt`, `ml_ct_tlbt` |
//! | [`plant`] | plant order reduction as a fixed point `U = f(U)` (projection, weighted Gramian) | Enns (paper 002, Table IV.7) |

pub mod balance;
pub mod compensator;
pub mod decompose;
pub mod dominant;
pub mod hankel;
pub mod limited;
pub mod minimal;
pub mod modal;
pub mod plant;
pub mod route;
pub mod weighted;
