//! The exponential of the RBF activations (Eq. 14), exp(x) for x ≤ 0, without branches or
//! library calls, so that a loop over the neurons vectorises.
//!
//! The method is the classical one (Cody and Waite's reduction, as in fdlibm):
//!
//! ```text
//! exp(x) = 2ⁿ · exp(r),   n = round(x / ln 2),   r = x − n ln 2,   |r| ≤ ln 2 / 2
//! ```
//!
//! with n ln 2 subtracted in two parts (the first, [`LN2_HI`], has 32 significant bits, so
//! n · LN2_HI is exact for |n| < 2²¹), exp(r) by its Taylor polynomial of degree 13 (the
//! truncation error r¹⁴/14! ≤ 4·10⁻¹⁸ is below 0.05 ulp) as 1 + r · (…), the bracket by
//! Estrin's scheme, and 2ⁿ built from the bits of the rounded quotient. Results below the
//! smallest normal number come from one final scaling by 2⁻⁶⁴, the only rounding into the
//! subnormal range, so underflow is gradual and ends in 0 below about −745.13, as the
//! correctly rounded exponential does. The error is within 2 ulp of exp(x) everywhere,
//! subnormal results included (in their ulp): the tests below check it against the standard
//! library's exponential over the whole range (at most 1 ulp on a grid of 768,001
//! arguments), and `tests/rbf.rs` the activations against Eq. 14.

/// Below this every result is 0 (exp(−745.14) is less than half the smallest subnormal
/// number); clamping here keeps 2ⁿ⁺⁶⁴ a normal number.
const MIN_ARGUMENT: f64 = -746.0;

/// 1.5 · 2⁵²: adding it rounds a number below 2⁵¹ in magnitude to an integer, which then
/// sits in the low bits of the sum.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// The high part of ln 2 (32 significant bits).
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);

/// ln 2 − [`LN2_HI`].
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);

/// 1/k! for k = 0, 1, …, 13: the Taylor coefficients of exp.
const TAYLOR: [f64; 14] = {
    let mut coefficients = [1.0; 14];
    let mut factorial = 1.0;
    let mut k = 1;
    while k < 14 {
        factorial *= k as f64;
        coefficients[k] = 1.0 / factorial;
        k += 1;
    }
    coefficients
};

/// (e^r − 1)/r to degree 12, Σ_{k=0}^{12} r^k/(k+1)!, by Estrin's scheme: pairs
/// c + c' r, then pairs of pairs with r², r⁴ and r⁸, so the longest chain of dependent
/// operations is five multiply-adds instead of Horner's twelve (the sum is latency-bound).
/// The caller adds 1 + r · tail last, so this sum's rounding reaches exp only scaled by
/// |r| ≤ ln 2 / 2.
#[inline(always)]
fn taylor_tail(r: f64) -> f64 {
    let c = &TAYLOR;
    let pair = |k: usize| c[k] + c[k + 1] * r;
    let (r2, q6) = (r * r, c[13]);
    let (q0, q1, q2, q3, q4, q5) = (pair(1), pair(3), pair(5), pair(7), pair(9), pair(11));
    let r4 = r2 * r2;
    let (s0, s1, s2) = (q0 + q1 * r2, q2 + q3 * r2, q4 + q5 * r2);
    let r8 = r4 * r4;
    let (t0, t1) = (s0 + s1 * r4, s2 + q6 * r4);
    t0 + t1 * r8
}

/// exp(x) for x ≤ 0 (within 2 ulp; 0 below about −745.13; NaN for NaN). A positive `x` is
/// outside its domain (the result is then not exp(x)).
#[inline(always)]
pub(crate) fn exp_non_positive(x: f64) -> f64 {
    debug_assert!(x <= 0.0 || x.is_nan(), "exp_non_positive({x})");
    // Not `max`: NaN must stay NaN.
    let x = if x < MIN_ARGUMENT { MIN_ARGUMENT } else { x };
    let rounded = x * core::f64::consts::LOG2_E + ROUNDER;
    let n = rounded - ROUNDER;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let p = 1.0 + r * taylor_tail(r);
    // The low bits of `rounded` are n (two's complement, |n| ≤ 1077): 2ⁿ⁺⁶⁴ has the biased
    // exponent n + 64 + 1023 ≥ 10, a normal number; the product with 2⁻⁶⁴ is exact unless
    // the result is subnormal.
    let scale = f64::from_bits(rounded.to_bits().wrapping_add(EXPONENT_BIAS) << 52);
    // Below ZERO_BELOW the product would round to 0 anyway; a scale of 0 gives that 0
    // without a product that underflows (on x86 an underflowing product costs a microcode
    // assist of some hundred cycles, and activations far from every centre are 0).
    let scale = if x < ZERO_BELOW { 0.0 } else { scale };
    p * scale * TWO_TO_MINUS_64
}

/// Below this exp(x) is less than half the smallest subnormal number (exp(−745.1332…) is
/// exactly half), so it rounds to 0.
const ZERO_BELOW: f64 = -745.14;

/// What turns the bits of `ROUNDER + n` into the biased exponent of 2ⁿ⁺⁶⁴.
const EXPONENT_BIAS: u64 = (64 + 1023u64).wrapping_sub(ROUNDER.to_bits());

/// 2⁻⁶⁴.
const TWO_TO_MINUS_64: f64 = 1.0 / 18_446_744_073_709_551_616.0;

#[cfg(test)]
mod tests {
    use super::exp_non_positive;
    use proptest::prelude::*;

    /// The distance in units in the last place between two non-negative numbers (the
    /// difference of their bit patterns: consecutive doubles, subnormal ones included,
    /// differ by one).
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    /// Checks `exp_non_positive(x)` against the standard library's `exp` (itself within
    /// 1 ulp of the exact value).
    fn check(x: f64) -> Result<(), TestCaseError> {
        let (got, want) = (exp_non_positive(x), x.exp());
        prop_assert!(
            got >= 0.0 && ulps(got, want) <= 2,
            "exp({x:e}) = {got:e}, std {want:e}: {} ulp",
            ulps(got, want)
        );
        Ok(())
    }

    /// Every 2⁻¹⁰ from −750 to 0 (768,000 arguments): normal, subnormal and zero results.
    #[test]
    fn a_dense_grid_is_within_two_ulp() {
        let mut worst = (0, 0.0);
        for i in 0..=768_000 {
            let x = -f64::from(i) / 1024.0;
            let distance = ulps(exp_non_positive(x), x.exp());
            if distance > worst.0 {
                worst = (distance, x);
            }
        }
        assert!(worst.0 <= 2, "{} ulp at x = {:e}", worst.0, worst.1);
    }

    #[test]
    fn special_arguments() {
        assert_eq!(exp_non_positive(0.0), 1.0);
        assert_eq!(exp_non_positive(-0.0), 1.0);
        assert_eq!(exp_non_positive(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp_non_positive(-746.0), 0.0);
        assert_eq!(exp_non_positive(-1e300), 0.0);
        assert!(exp_non_positive(f64::NAN).is_nan());
        // The smallest subnormal number, 2⁻¹⁰⁷⁴ ≈ exp(−744.44).
        assert_eq!(exp_non_positive(-744.44), f64::from_bits(1));
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 4096, ..ProptestConfig::default() })]

        /// Anywhere in the domain.
        #[test]
        fn within_two_ulp_of_exp(x in -750.0f64..=0.0) {
            check(x)?;
        }

        /// Where the result is subnormal or underflows to 0.
        #[test]
        fn within_two_ulp_where_the_result_is_subnormal(x in -746.0f64..-708.0) {
            check(x)?;
        }

        /// Arguments near 0 over many decades (results within an ulp or two of 1).
        #[test]
        fn within_two_ulp_near_zero(exponent in -320.0f64..0.0) {
            check(-(10f64.powf(exponent)))?;
        }
    }
}
