//! The model trait the solver inverts, and the U-model's polynomial in the input.

use nalgebra::{SMatrix, SVector};

use crate::{InverseError, MAX_DEGREE, MAX_DIM, Matrix, Vector};

/// A model `y = G(u)`, `u ∈ ℝⁿ`, `y ∈ ℝʳ`, that [`crate::Solver`] inverts.
///
/// Vectors and matrices have the fixed capacity [`MAX_DIM`]: only the leading `r` (outputs)
/// and `n` (inputs) entries are meaningful. Implementations write the leading entries of
/// `value` and the leading `r × n` block of `jacobian`; the solver ignores the rest.
pub trait InputModel {
    /// Number of outputs `r` (1..=[`MAX_DIM`]).
    fn output_dim(&self) -> usize;

    /// Number of inputs `n` (1..=[`MAX_DIM`]).
    fn input_dim(&self) -> usize;

    /// Writes `G(u)` into `value`.
    fn value(&self, u: &Vector, value: &mut Vector);

    /// Writes `G(u)` into `value` and the Jacobian `J(u) = ∂G/∂u` (`r × n`) into `jacobian`.
    fn value_and_jacobian(&self, u: &Vector, value: &mut Vector, jacobian: &mut Matrix);

    /// The model as a [`PolynomialModel`], if it is one: the solver then evaluates it at the
    /// problem's exact size (no padding to [`MAX_DIM`], no dynamic call), with the same
    /// arithmetic. An implementation must return `None` (the default) unless the polynomial
    /// gives exactly its values and Jacobians.
    fn as_polynomial(&self) -> Option<&PolynomialModel> {
        None
    }
}

/// The U-model with its parameters frozen, as a polynomial of degree `N` in the input
/// (paper Eqs. 5–6 and 12):
///
/// ```text
/// G(u) = c + Σ_{j=1..N} B_j u^{∘j},        J(u) = Σ_{j=1..N} j B_j diag(u^{∘(j−1)}),
/// ```
///
/// where `u^{∘j} = [u_1^j, …, u_n^j]ᵀ` is the element-wise power (Eq. 6), `B_j ∈ ℝ^{r×n}`
/// (entry `B_j[(ρ, i)]` is the paper's `B_{jρi}` of Eq. 12), and the constant `c ∈ ℝʳ` is the
/// free response `B_0` (Eq. 13: the RBF term `W φ(z)`, known before `u` is chosen).
///
/// Output row `ρ` is `G_ρ(u) = c_ρ + Σ_i p_{ρi}(u_i)` with the scalar polynomials
/// `p_{ρi}(s) = Σ_j B_j[(ρ, i)] sʲ`, which are evaluated by Horner's rule together with their
/// derivatives, on a whole column `i` (all outputs) at a time, with the degree and the
/// number of outputs dispatched to compile-time constants so the loops unroll and
/// vectorise. Refilling the parameters
/// ([`Self::set_constant`], [`Self::set_coefficient`], [`Self::set_row`]) copies
/// fixed-size arrays: no allocation.
#[derive(Debug, Clone, PartialEq)]
pub struct PolynomialModel {
    output_dim: usize,
    input_dim: usize,
    degree: usize,
    constant: Vector,
    /// `columns[j − 1][col]` is column `col` of `B_j` (zero outside the leading `r × n`
    /// block).
    columns: [[[f64; MAX_DIM]; MAX_DIM]; MAX_DEGREE],
}

impl PolynomialModel {
    /// A model with `r = output_dim` outputs, `n = input_dim` inputs and degree `N = degree`,
    /// with all parameters zero.
    ///
    /// # Errors
    ///
    /// [`InverseError::DimensionOutOfRange`] unless `1 ≤ r, n ≤ MAX_DIM`;
    /// [`InverseError::DegreeOutOfRange`] unless `1 ≤ N ≤ MAX_DEGREE`.
    pub fn new(output_dim: usize, input_dim: usize, degree: usize) -> Result<Self, InverseError> {
        check_dim("output dimension r", output_dim)?;
        check_dim("input dimension n", input_dim)?;
        if !(1..=MAX_DEGREE).contains(&degree) {
            return Err(InverseError::DegreeOutOfRange {
                got: degree,
                max: MAX_DEGREE,
            });
        }
        Ok(Self {
            output_dim,
            input_dim,
            degree,
            constant: Vector::zeros(),
            columns: [[[0.0; MAX_DIM]; MAX_DIM]; MAX_DEGREE],
        })
    }

    /// The polynomial degree `N`.
    #[must_use]
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The constant term `c` (the free response `B_0`); entries beyond `r` are zero.
    #[must_use]
    pub fn constant(&self) -> &Vector {
        &self.constant
    }

    /// The coefficient matrix `B_j`, `1 ≤ j ≤ N` (entries beyond `r × n` are zero), or `None`
    /// for any other `j`.
    #[must_use]
    pub fn coefficient(&self, j: usize) -> Option<Matrix> {
        let index = j.checked_sub(1).filter(|&index| index < self.degree)?;
        let columns = self.columns.get(index)?;
        Some(Matrix::from_fn(|row, col| columns[col][row]))
    }

    /// Sets the constant term `c` from the leading `r` entries of `constant` (the rest are
    /// ignored and stored as zero).
    ///
    /// # Errors
    ///
    /// [`InverseError::NonFiniteVector`] if a leading entry is not finite; the model is then
    /// unchanged.
    pub fn set_constant(&mut self, constant: &Vector) -> Result<(), InverseError> {
        let r = self.output_dim;
        if let Some((index, &value)) = constant
            .iter()
            .take(r)
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(InverseError::NonFiniteVector {
                what: "model constant c",
                index,
                value,
            });
        }
        self.constant = Vector::zeros();
        self.constant.rows_mut(0, r).copy_from(&constant.rows(0, r));
        Ok(())
    }

    /// Sets `B_j` (`1 ≤ j ≤ N`) from the leading `r × n` block of `coefficient` (the rest is
    /// ignored and stored as zero).
    ///
    /// # Errors
    ///
    /// [`InverseError::CoefficientIndexOutOfRange`] unless `1 ≤ j ≤ N`;
    /// [`InverseError::NonFiniteMatrix`] if an entry of the block is not finite. The model is
    /// unchanged on error.
    pub fn set_coefficient(&mut self, j: usize, coefficient: &Matrix) -> Result<(), InverseError> {
        let (r, n) = (self.output_dim, self.input_dim);
        let block = coefficient.view((0, 0), (r, n));
        for col in 0..n {
            for row in 0..r {
                let value = block[(row, col)];
                if !value.is_finite() {
                    return Err(InverseError::NonFiniteMatrix {
                        what: "model coefficient B_j",
                        row,
                        col,
                        value,
                    });
                }
            }
        }
        let index = j
            .checked_sub(1)
            .filter(|&index| index < self.degree)
            .ok_or(InverseError::CoefficientIndexOutOfRange {
                got: j,
                degree: self.degree,
            })?;
        if let Some(columns) = self.columns.get_mut(index) {
            for (col, column) in columns.iter_mut().enumerate() {
                for (row, entry) in column.iter_mut().enumerate() {
                    *entry = if row < r && col < n {
                        coefficient[(row, col)]
                    } else {
                        0.0
                    };
                }
            }
        }
        Ok(())
    }

    /// Sets output row `row` (`0 ≤ row < r`): its constant `c_row` and its coefficients
    /// `B_j[(row, i)]`, given power after power in `coefficients` =
    /// `[B_1[(row, 0..n)] | B_2[(row, 0..n)] | … | B_N[(row, 0..n)]]` (`N·n` entries: the
    /// layout of the input part of a U-model parameter row, Eq. 12). One row at a time is how
    /// a controller reloads the model from its identifier without building matrices.
    ///
    /// # Errors
    ///
    /// [`InverseError::RowIndexOutOfRange`] unless `row < r`;
    /// [`InverseError::Dimension`] unless `coefficients.len() = N·n`;
    /// [`InverseError::NonFiniteVector`] for a non-finite constant and
    /// [`InverseError::NonFiniteMatrix`] for a non-finite coefficient (naming the entry of
    /// `B_j` as `(row, col)`). The model is unchanged on error.
    pub fn set_row(
        &mut self,
        row: usize,
        constant: f64,
        coefficients: &[f64],
    ) -> Result<(), InverseError> {
        let (r, n) = (self.output_dim, self.input_dim);
        if row >= r {
            return Err(InverseError::RowIndexOutOfRange { got: row, rows: r });
        }
        if coefficients.len() != self.degree * n {
            return Err(InverseError::Dimension {
                what: "row coefficients (N·n)",
                expected: self.degree * n,
                got: coefficients.len(),
            });
        }
        if !constant.is_finite() {
            return Err(InverseError::NonFiniteVector {
                what: "model constant c",
                index: row,
                value: constant,
            });
        }
        if let Some((index, &value)) = coefficients
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(InverseError::NonFiniteMatrix {
                what: "model coefficient B_j",
                row,
                col: index % n,
                value,
            });
        }
        self.constant[row] = constant;
        for (columns, power) in self.columns.iter_mut().zip(coefficients.chunks_exact(n)) {
            for (column, &b) in columns.iter_mut().zip(power) {
                column[row] = b;
            }
        }
        Ok(())
    }

    /// The residual `x − G(u)` into `residual` and `J(u)` into `jacobian` at the problem's
    /// exact size `R = r`, `N = n` (for the solver), by the arithmetic of [`Self::evaluate`]
    /// operation for operation, so the results are bit for bit those of
    /// [`InputModel::value_and_jacobian`].
    pub(crate) fn residual_and_jacobian<const R: usize, const N: usize>(
        &self,
        u: &SVector<f64, N>,
        target: &Vector,
        residual: &mut SVector<f64, R>,
        jacobian: &mut SMatrix<f64, R, N>,
    ) {
        match self.degree {
            1 => self.residual_and_jacobian_of_degree::<1, R, N>(u, target, residual, jacobian),
            2 => self.residual_and_jacobian_of_degree::<2, R, N>(u, target, residual, jacobian),
            3 => self.residual_and_jacobian_of_degree::<3, R, N>(u, target, residual, jacobian),
            4 => self.residual_and_jacobian_of_degree::<4, R, N>(u, target, residual, jacobian),
            _ => self
                .residual_and_jacobian_of_degree::<MAX_DEGREE, R, N>(u, target, residual, jacobian),
        }
    }

    /// [`Self::residual_and_jacobian`] with the degree `D` a compile-time constant too.
    fn residual_and_jacobian_of_degree<const D: usize, const R: usize, const N: usize>(
        &self,
        u: &SVector<f64, N>,
        target: &Vector,
        residual: &mut SVector<f64, R>,
        jacobian: &mut SMatrix<f64, R, N>,
    ) {
        let mut value = [0.0; R];
        value.copy_from_slice(&self.constant.as_slice()[..R]);
        for col in 0..N {
            let s = u[col];
            let (q, dq) = self.column_horner::<D, R>(col, s);
            for k in 0..R {
                value[k] += s * q[k];
                jacobian[(k, col)] = q[k] + s * dq[k];
            }
        }
        for k in 0..R {
            residual[k] = target[k] - value[k];
        }
    }

    /// Horner's rule on input `col`'s columns at `s = u_col`: `q = Σ_j B_j[:, col] s^{j−1}`
    /// and its derivative `q′`, for the first `R` outputs and degree `D`.
    #[inline(always)]
    fn column_horner<const D: usize, const R: usize>(
        &self,
        col: usize,
        s: f64,
    ) -> ([f64; R], [f64; R]) {
        let mut q = [0.0; R];
        let mut dq = [0.0; R];
        for j in (0..D).rev() {
            let b = &self.columns[j][col];
            for k in 0..R {
                dq[k] = dq[k] * s + q[k];
                q[k] = q[k] * s + b[k];
            }
        }
        (q, dq)
    }

    /// `G(u)` into `value` and `J(u)` into the first `n` columns of `jacobian`, with the
    /// degree `D` and the number of outputs `R` compile-time constants (so the loops unroll
    /// and vectorise). For each input `i` with `s = u_i`, Horner's rule on the columns gives
    /// `q = Σ_j B_j[:, i] s^{j−1}` and `q′`; then `G += s q` and `J[:, i] = q + s q′`.
    fn evaluate<const D: usize, const R: usize>(
        &self,
        u: &Vector,
        value: &mut Vector,
        jacobian: &mut Matrix,
    ) {
        *value = self.constant;
        let jacobian_columns = jacobian.as_mut_slice().chunks_exact_mut(MAX_DIM);
        for ((col, &s), jacobian_column) in u
            .as_slice()
            .iter()
            .enumerate()
            .zip(jacobian_columns)
            .take(self.input_dim)
        {
            let (q, dq) = self.column_horner::<D, R>(col, s);
            for k in 0..R {
                value[k] += s * q[k];
                jacobian_column[k] = q[k] + s * dq[k];
            }
            for entry in jacobian_column.iter_mut().skip(R) {
                *entry = 0.0;
            }
        }
    }

    /// [`Self::evaluate`] at the model's number of outputs.
    fn evaluate_rows<const D: usize>(&self, u: &Vector, value: &mut Vector, jacobian: &mut Matrix) {
        match self.output_dim {
            1 => self.evaluate::<D, 1>(u, value, jacobian),
            2 => self.evaluate::<D, 2>(u, value, jacobian),
            3 => self.evaluate::<D, 3>(u, value, jacobian),
            4 => self.evaluate::<D, 4>(u, value, jacobian),
            5 => self.evaluate::<D, 5>(u, value, jacobian),
            _ => self.evaluate::<D, MAX_DIM>(u, value, jacobian),
        }
    }
}

// The dispatches in `value_and_jacobian` and `evaluate_rows` cover 1..=MAX_DEGREE and
// 1..=MAX_DIM.
const _: () = assert!(MAX_DEGREE == 5 && MAX_DIM == 6);

impl InputModel for PolynomialModel {
    fn output_dim(&self) -> usize {
        self.output_dim
    }

    fn input_dim(&self) -> usize {
        self.input_dim
    }

    fn value(&self, u: &Vector, value: &mut Vector) {
        self.value_and_jacobian(u, value, &mut Matrix::zeros());
    }

    /// Writes `G(u)` (zero beyond `r`) and the leading `r × n` block of `J(u)`; the rest of
    /// `jacobian` is left as it was.
    fn value_and_jacobian(&self, u: &Vector, value: &mut Vector, jacobian: &mut Matrix) {
        match self.degree {
            1 => self.evaluate_rows::<1>(u, value, jacobian),
            2 => self.evaluate_rows::<2>(u, value, jacobian),
            3 => self.evaluate_rows::<3>(u, value, jacobian),
            4 => self.evaluate_rows::<4>(u, value, jacobian),
            _ => self.evaluate_rows::<MAX_DEGREE>(u, value, jacobian),
        }
    }

    fn as_polynomial(&self) -> Option<&PolynomialModel> {
        Some(self)
    }
}

/// Checks `1 ≤ dim ≤ MAX_DIM`.
pub(crate) fn check_dim(what: &'static str, dim: usize) -> Result<(), InverseError> {
    if (1..=MAX_DIM).contains(&dim) {
        Ok(())
    } else {
        Err(InverseError::DimensionOutOfRange {
            what,
            got: dim,
            max: MAX_DIM,
        })
    }
}
