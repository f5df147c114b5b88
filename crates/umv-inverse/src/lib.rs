//! The inverse of the U-model: the input `u` that makes a polynomial input model meet a target.
//!
//! With its parameters frozen at sample `k`, the U-model (paper Eqs. 5–6, 12) is a
//! polynomial of degree `N` in the input `u ∈ ℝⁿ` with `r` outputs,
//!
//! ```text
//! G(u) = c + Σ_{j=1..N} B_j u^{∘j},      u^{∘j} = [u_1^j, …, u_n^j]ᵀ,      B_j ∈ ℝ^{r×n},
//! J(u) = ∂G/∂u = Σ_{j=1..N} j B_j diag(u^{∘(j−1)}),
//! ```
//!
//! where `c = B_0` is the free response (Eq. 13, the RBF term). The control law (Eq. 17) is
//! the solution of `G(u) = x` for the controller's target `x`, found by Newton–Raphson from
//! the previous control:
//!
//! ```text
//! u_{i+1} = Π_[u_min, u_max]( u_i + J⁺(u_i) (x − G(u_i)) ),
//! ```
//!
//! with `J⁺ = J⁻¹` when `r = n`, the least-squares (Gauss–Newton) pseudo-inverse when
//! `r > n` (Eq. 12's 2-input 3-output case), the minimum-norm one when `r < n`, damped by
//! Levenberg–Marquardt near a singular `J`, and `Π` the projection onto the box limits. See
//! [`Solver`] for the iteration, [`SolveReport`] for what it reports, and docs/DESIGN.md §6
//! for how the controller uses it.
//!
//! - [`InputModel`]: the small trait the solver inverts; [`PolynomialModel`] implements it
//!   for the U-model.
//! - [`Limits`], [`SolverSettings`], [`Solver`]: the box, the tolerances, the solve.
//! - `siso` (feature `std`): the single-input single-output case by all the roots of the
//!   polynomial (the companion matrix's eigenvalues, faer), choosing the admissible real root
//!   nearest the previous control.
//!
//! Vectors and matrices have the fixed capacity [`MAX_DIM`] (stack-allocated nalgebra
//! types; only the leading `r` / `n` entries are used), so a solve allocates nothing and the
//! crate builds without the standard library (`--no-default-features`).
//!
//! # References
//!
//! - Hussain, Ali, Ovinis, Arshad and Al-Saggaf, *Underactuated Coupled Nonlinear Adaptive
//!   Control Synthesis Using U-Model for Multivariable Unmanned Marine Robotics*, IEEE Access
//!   (Eqs. 5–6, 12, 17).
//! - Nocedal and Wright, *Numerical Optimization*, 2nd ed., Springer 2006: Gauss–Newton and
//!   Levenberg–Marquardt (Ch. 10), projected gradients for bound constraints (Ch. 16.7).
//! - Madsen, Nielsen and Tingleff, *Methods for Non-Linear Least Squares Problems*, 2nd ed.,
//!   IMM, Technical University of Denmark 2004: the Levenberg–Marquardt damping scale.
//! - Bertsekas, *Projected Newton methods for optimization problems with simple
//!   constraints*, SIAM J. Control Optim. 20(2), 1982: holding the bound inputs whose
//!   descent direction leaves the box.
//! - Edelman and Murakami, *Polynomial roots from companion matrix eigenvalues*, Math. Comp.
//!   64(210), 1995.
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]

mod dense;
mod error;
mod iteration;
mod limits;
mod model;
mod settings;
#[cfg(feature = "std")]
pub mod siso;
mod solver;

pub use error::InverseError;
pub use limits::Limits;
pub use model::{InputModel, PolynomialModel};
pub use settings::SolverSettings;
pub use solver::{SolveReport, Solver, StopReason};

/// Largest number of model outputs `r` and inputs `n`.
pub const MAX_DIM: usize = 6;

/// Largest polynomial degree `N`.
pub const MAX_DEGREE: usize = 5;

/// Fixed-capacity vector: only the leading `r` (outputs) or `n` (inputs) entries are used.
pub type Vector = nalgebra::SVector<f64, MAX_DIM>;

/// Fixed-capacity matrix: only the leading `r × n` block is used.
pub type Matrix = nalgebra::SMatrix<f64, MAX_DIM, MAX_DIM>;
