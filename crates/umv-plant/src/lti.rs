//! Linear time-invariant SISO blocks: transfer functions, state-space realisations, exact
//! zero-order-hold discretisation.
//!
//! A transfer function G(s) = (b_n sⁿ + … + b₀)/(sⁿ + a_{n−1} sⁿ⁻¹ + … + a₀) is realised in
//! controllable canonical form (e.g. Franklin, Powell and Workman 1998, Chapter 4)
//!
//! ```text
//! ẋ = A x + B u,  y = C x + D u,
//! A = [0 1 0 …; …; 0 … 0 1; −a₀ −a₁ … −a_{n−1}],  B = eₙ,
//! C = [b₀ − a₀b_n, …, b_{n−1} − a_{n−1}b_n],  D = b_n.
//! ```
//!
//! Zero-order hold over h: with u held constant, x_{k+1} = Φ x_k + Γ u_k with Φ = e^{Ah}
//! and Γ = ∫₀ʰ e^{As} ds B, both read off one matrix exponential of the augmented matrix
//! (Van Loan 1978)
//!
//! ```text
//! exp( [A B; 0 0] h ) = [Φ Γ; 0 1].
//! ```
//!
//! The paper's blocks: the USV thruster Eq. 81, G(s) = (−28.77 s + 16.28)/(s² + 45.09 s +
//! 16.33) (note its right-half-plane zero at s = +0.566: non-minimum phase), and the Nomoto
//! steering models Eqs. 77–78.

use nalgebra::{Complex, DMatrix, SMatrix, SVector};

use crate::PlantError;
use crate::error::{check_finite, check_positive};

/// A SISO transfer function N(s)/D(s) with real coefficients in descending powers of s.
///
/// Stored normalised: leading zeros removed and D monic. Proper (deg N ≤ deg D) by
/// construction.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    numerator: Vec<f64>,
    denominator: Vec<f64>,
}

impl TransferFunction {
    /// N(s)/D(s) from coefficients in descending powers of s (`[1.0, 2.0]` is s + 2).
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] for a non-finite coefficient, [`PlantError::ZeroPolynomial`]
    /// for an all-zero denominator (or an empty slice), [`PlantError::NotProper`] if
    /// deg N > deg D.
    pub fn new(numerator: &[f64], denominator: &[f64]) -> Result<Self, PlantError> {
        if !numerator.iter().chain(denominator).all(|c| c.is_finite()) {
            return Err(PlantError::NonFinite {
                what: "transfer-function coefficients",
            });
        }
        let den = strip_leading_zeros(denominator);
        let Some(&lead) = den.first() else {
            return Err(PlantError::ZeroPolynomial {
                what: "denominator",
            });
        };
        let mut num: Vec<f64> = strip_leading_zeros(numerator).to_vec();
        if num.is_empty() {
            num.push(0.0);
        }
        if num.len() > den.len() {
            return Err(PlantError::NotProper {
                numerator_degree: num.len() - 1,
                denominator_degree: den.len() - 1,
            });
        }
        let numerator = num.iter().map(|c| c / lead).collect();
        let denominator = den.iter().map(|c| c / lead).collect();
        Ok(Self {
            numerator,
            denominator,
        })
    }

    /// The paper's USV thruster model, Eq. 81: G(s) = (−28.77 s + 16.28)/(s² + 45.09 s +
    /// 16.33), from the thruster command to the surge speed (m/s). Poles −0.365 and −44.72,
    /// zero +0.566, DC gain 0.997.
    #[must_use]
    pub fn usv_thruster_eq81() -> Self {
        Self {
            numerator: vec![-28.77, 16.28],
            denominator: vec![1.0, 45.09, 16.33],
        }
    }

    /// First-order Nomoto yaw-rate model r/δ = K/(1 + T s) (Nomoto et al. 1957; the paper's
    /// Eq. 78 integrated once less), K in 1/s, T in s.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] or [`PlantError::OutOfRange`] unless K is finite and T > 0.
    pub fn nomoto_first_order(gain_per_s: f64, time_constant_s: f64) -> Result<Self, PlantError> {
        check_finite(gain_per_s, "Nomoto gain K")?;
        check_positive(time_constant_s, "Nomoto time constant T (s)")?;
        Self::new(&[gain_per_s], &[time_constant_s, 1.0])
    }

    /// First-order Nomoto heading model ψ/δ = K/(s (1 + T s)) (the paper's Eq. 78, whose left
    /// side must read ψ/δ for this right side; Fossen 2011, Chapter 7).
    ///
    /// # Errors
    /// As [`TransferFunction::nomoto_first_order`].
    pub fn nomoto_first_order_heading(
        gain_per_s: f64,
        time_constant_s: f64,
    ) -> Result<Self, PlantError> {
        check_finite(gain_per_s, "Nomoto gain K")?;
        check_positive(time_constant_s, "Nomoto time constant T (s)")?;
        Self::new(&[gain_per_s], &[time_constant_s, 1.0, 0.0])
    }

    /// Second-order Nomoto yaw-rate model, the paper's Eq. 77:
    /// r/δ = K (1 + T₃ s)/((1 + T₁ s)(1 + T₂ s)), K in 1/s, T₁, T₂ > 0 and T₃ in s.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] or [`PlantError::OutOfRange`] unless all are finite and
    /// T₁, T₂ > 0.
    pub fn nomoto_second_order(
        gain_per_s: f64,
        t1_s: f64,
        t2_s: f64,
        t3_s: f64,
    ) -> Result<Self, PlantError> {
        check_finite(gain_per_s, "Nomoto gain K")?;
        check_positive(t1_s, "Nomoto time constant T1 (s)")?;
        check_positive(t2_s, "Nomoto time constant T2 (s)")?;
        check_finite(t3_s, "Nomoto time constant T3 (s)")?;
        Self::new(
            &[gain_per_s * t3_s, gain_per_s],
            &[t1_s * t2_s, t1_s + t2_s, 1.0],
        )
    }

    /// Numerator coefficients (descending powers, scaled so that the denominator is monic).
    #[must_use]
    pub fn numerator(&self) -> &[f64] {
        &self.numerator
    }

    /// Monic denominator coefficients (descending powers).
    #[must_use]
    pub fn denominator(&self) -> &[f64] {
        &self.denominator
    }

    /// The order n = deg D.
    #[must_use]
    pub fn order(&self) -> usize {
        self.denominator.len() - 1
    }

    /// G(s) at a complex frequency s.
    #[must_use]
    pub fn evaluate(&self, s: Complex<f64>) -> Complex<f64> {
        horner(&self.numerator, s) / horner(&self.denominator, s)
    }

    /// The DC gain G(0) = b₀/a₀.
    ///
    /// # Errors
    /// [`PlantError::PoleAtOrigin`] if D(0) = 0 (an integrator: the gain is infinite).
    pub fn dc_gain(&self) -> Result<f64, PlantError> {
        let a0 = self.denominator.last().copied().unwrap_or(0.0);
        let b0 = self.numerator.last().copied().unwrap_or(0.0);
        if a0 == 0.0 {
            return Err(PlantError::PoleAtOrigin {
                denominator_at_zero: a0,
            });
        }
        Ok(b0 / a0)
    }

    /// The poles: roots of D(s), from the eigenvalues of its companion matrix.
    #[must_use]
    pub fn poles(&self) -> Vec<Complex<f64>> {
        polynomial_roots(&self.denominator)
    }

    /// The finite zeros: roots of N(s) (empty for a constant numerator).
    #[must_use]
    pub fn zeros(&self) -> Vec<Complex<f64>> {
        polynomial_roots(strip_leading_zeros(&self.numerator))
    }

    /// The controllable-canonical state-space realisation of order `N` (see module docs).
    ///
    /// # Errors
    /// [`PlantError::Dimension`] if `N` differs from the transfer function's order.
    pub fn realise<const N: usize>(&self) -> Result<StateSpace<N>, PlantError> {
        let n = self.order();
        if n != N {
            return Err(PlantError::Dimension {
                what: "state-space realisation order",
                expected: n,
                got: N,
            });
        }
        // Numerator padded to n + 1 coefficients, descending: b_n … b_0.
        let mut b = vec![0.0; n + 1 - self.numerator.len()];
        b.extend_from_slice(&self.numerator);
        let d = b[0];
        let mut a = SMatrix::<f64, N, N>::zeros();
        let mut c = SVector::<f64, N>::zeros();
        for i in 0..N {
            if i + 1 < N {
                a[(i, i + 1)] = 1.0;
            }
            // Coefficient of s^i: denominator index n − i, numerator index n − i.
            let a_i = self.denominator[n - i];
            a[(N - 1, i)] = -a_i;
            c[i] = b[n - i] - a_i * d;
        }
        let mut bvec = SVector::<f64, N>::zeros();
        if N > 0 {
            bvec[N - 1] = 1.0;
        }
        Ok(StateSpace { a, b: bvec, c, d })
    }
}

/// A continuous-time SISO state-space model ẋ = A x + B u, y = Cᵀx + D u of order `N`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateSpace<const N: usize> {
    /// A, the state matrix.
    pub a: SMatrix<f64, N, N>,
    /// B, the input vector.
    pub b: SVector<f64, N>,
    /// C, the output vector (y = C·x + D u).
    pub c: SVector<f64, N>,
    /// D, the direct feedthrough.
    pub d: f64,
}

impl<const N: usize> StateSpace<N> {
    /// ẋ = A x + B u, for use inside an RK4 step (u held).
    #[inline]
    #[must_use]
    pub fn derivative(&self, x: &SVector<f64, N>, u: f64) -> SVector<f64, N> {
        self.a * x + self.b * u
    }

    /// y = C·x + D u.
    #[inline]
    #[must_use]
    pub fn output(&self, x: &SVector<f64, N>, u: f64) -> f64 {
        self.c.dot(x) + self.d * u
    }

    /// The DC gain D − C A⁻¹ B.
    ///
    /// # Errors
    /// [`PlantError::PoleAtOrigin`] if A is singular (a pole at s = 0).
    pub fn dc_gain(&self) -> Result<f64, PlantError> {
        let a = DMatrix::from_column_slice(N, N, self.a.as_slice());
        let det = a.determinant();
        let b = DMatrix::from_column_slice(N, 1, self.b.as_slice());
        match a.lu().solve(&b) {
            Some(x) if det != 0.0 => {
                Ok(self.d - self.c.iter().zip(x.iter()).map(|(c, x)| c * x).sum::<f64>())
            }
            _ => Err(PlantError::PoleAtOrigin {
                denominator_at_zero: det,
            }),
        }
    }

    /// Exact zero-order-hold discretisation over `sample_period_s` (see module docs):
    /// Φ = e^{Ah}, Γ = ∫₀ʰ e^{As} ds B from one exponential of the augmented matrix.
    ///
    /// # Errors
    /// [`PlantError::OutOfRange`] unless the sample period is finite and positive;
    /// [`PlantError::NonFinite`] if A, B, C or D is not finite.
    pub fn discretise_zoh(
        &self,
        sample_period_s: f64,
    ) -> Result<DiscreteStateSpace<N>, PlantError> {
        check_positive(sample_period_s, "sample period (s)")?;
        let finite = self
            .a
            .iter()
            .chain(self.b.iter())
            .chain(self.c.iter())
            .all(|v| v.is_finite())
            && self.d.is_finite();
        if !finite {
            return Err(PlantError::NonFinite {
                what: "state-space matrices",
            });
        }
        let mut aug = DMatrix::<f64>::zeros(N + 1, N + 1);
        aug.view_mut((0, 0), (N, N))
            .copy_from(&(self.a * sample_period_s));
        aug.view_mut((0, N), (N, 1))
            .copy_from(&(self.b * sample_period_s));
        let e = aug.exp();
        let mut phi = SMatrix::<f64, N, N>::zeros();
        phi.copy_from(&e.view((0, 0), (N, N)));
        let mut gamma = SVector::<f64, N>::zeros();
        gamma.copy_from(&e.view((0, N), (N, 1)));
        if !(phi.iter().all(|v| v.is_finite()) && gamma.iter().all(|v| v.is_finite())) {
            return Err(PlantError::NonFinite {
                what: "discretised state-space matrices",
            });
        }
        Ok(DiscreteStateSpace {
            phi,
            gamma,
            c: self.c,
            d: self.d,
            sample_period_s,
            state: SVector::zeros(),
        })
    }
}

/// A zero-order-hold discrete SISO block x_{k+1} = Φ x_k + Γ u_k, y_k = C·x_k + D u_k, with
/// its own state. [`DiscreteStateSpace::step`] allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteStateSpace<const N: usize> {
    /// Φ = e^{Ah}.
    pub phi: SMatrix<f64, N, N>,
    /// Γ = ∫₀ʰ e^{As} ds B.
    pub gamma: SVector<f64, N>,
    /// C, the output vector.
    pub c: SVector<f64, N>,
    /// D, the direct feedthrough.
    pub d: f64,
    /// The sample period h (s) it was discretised for.
    pub sample_period_s: f64,
    state: SVector<f64, N>,
}

impl<const N: usize> DiscreteStateSpace<N> {
    /// y_k = C·x_k + D u_k at the current state.
    #[inline]
    #[must_use]
    pub fn output(&self, u: f64) -> f64 {
        self.c.dot(&self.state) + self.d * u
    }

    /// Advances one sample with `u` held: x ← Φ x + Γ u. Returns the output at the new
    /// sample with the same input held, y_{k+1} = C·x_{k+1} + D u.
    #[inline]
    pub fn step(&mut self, u: f64) -> f64 {
        self.state = self.phi * self.state + self.gamma * u;
        self.output(u)
    }

    /// The state x_k.
    #[must_use]
    pub fn state(&self) -> &SVector<f64, N> {
        &self.state
    }

    /// Sets the state x_k.
    pub fn set_state(&mut self, state: &SVector<f64, N>) {
        self.state = *state;
    }

    /// Sets the state to zero.
    pub fn reset(&mut self) {
        self.state = SVector::zeros();
    }
}

fn strip_leading_zeros(p: &[f64]) -> &[f64] {
    let first = p.iter().position(|c| *c != 0.0).unwrap_or(p.len());
    &p[first..]
}

fn horner(p: &[f64], s: Complex<f64>) -> Complex<f64> {
    p.iter().fold(Complex::new(0.0, 0.0), |acc, c| {
        acc * s + Complex::new(*c, 0.0)
    })
}

/// Roots of a polynomial (descending coefficients, leading one nonzero) from the eigenvalues
/// of its companion matrix.
fn polynomial_roots(p: &[f64]) -> Vec<Complex<f64>> {
    let Some((&lead, rest)) = p.split_first() else {
        return Vec::new();
    };
    let n = rest.len();
    match n {
        0 => Vec::new(),
        1 => vec![Complex::new(-rest[0] / lead, 0.0)],
        _ => {
            let mut companion = DMatrix::<f64>::zeros(n, n);
            for (j, c) in rest.iter().enumerate() {
                companion[(0, j)] = -c / lead;
            }
            for i in 1..n {
                companion[(i, i - 1)] = 1.0;
            }
            companion.complex_eigenvalues().iter().copied().collect()
        }
    }
}
