//! `ln(1 + x)`, the spectrogram's last step, vectorised for the non-negative block means it sees.

/// `ln(1 + x)` of every value in place. Block means of magnitudes (finite, ≥ 0) take
/// [`ln_1p_nonnegative`], which vectorises, where `f32::ln_1p` is one libm call per value (5–6 % of
/// an env step); anything else goes through `f32::ln_1p`.
pub(super) fn ln_1p_in_place(values: &mut [f32]) {
    if values.iter().all(|x| (0.0..=f32::MAX).contains(x)) {
        values.iter_mut().for_each(|x| *x = ln_1p_nonnegative(*x));
    } else {
        values.iter_mut().for_each(|x| *x = x.ln_1p());
    }
}

/// `ln(1 + x)` for finite `x ≥ 0`, evaluated in f64 (relative error ~1e-15 before the final
/// rounding, so the result is the correctly rounded f32 but for near-ties: the unit tests bound it
/// to 1 ulp of `f32::ln_1p`), branch-free so that loops over it vectorise.
///
/// `u = 1 + x` is split as `m · 2^e` with `m ∈ [√½, √2)`; `ln m = 2·atanh(s)`, `s = (m − 1)/(m + 1)`,
/// `|s| ≤ 0.172`, by its odd series to `s¹³`; and `ln(1 + x) = ln u · x / (u − 1)` (Goldberg)
/// recovers what rounding `1 + x` lost for small `x`.
#[inline(always)]
fn ln_1p_nonnegative(x: f32) -> f32 {
    const MANTISSA: u64 = (1 << 52) - 1;
    const ONE_BITS: u64 = 1023 << 52;
    // `bits >> 52` (the biased exponent) read as an f64 without an int → float conversion.
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    let x = x as f64;
    let u = 1.0 + x;
    let bits = u.to_bits();
    let biased = f64::from_bits((bits >> 52) | TWO_52.to_bits()) - TWO_52;
    let m = f64::from_bits((bits & MANTISSA) | ONE_BITS);
    let above = m > std::f64::consts::SQRT_2;
    let (m, e) = if above { (0.5 * m, biased - 1022.0) } else { (m, biased - 1023.0) };
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let series =
        1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0 + s2 * (1.0 / 11.0 + s2 / 13.0)))));
    let ln_u = e * std::f64::consts::LN_2 + 2.0 * s * series;
    let d = u - 1.0;
    (if d == 0.0 { x } else { ln_u * (x / d) }) as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn ln_1p_is_within_one_ulp_of_libm() {
        let ulps = |a: f32, b: f32| (a.to_bits() as i64 - b.to_bits() as i64).abs();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut worst, mut exact, mut rounded) = (0, 0, 0);
        let mut cases =
            vec![0.0f32, f32::MIN_POSITIVE, 1e-30, 1e-8, 1e-7, 0.4142135, 0.5, 1.0, 2.0, 1e6, 3e38, f32::MAX];
        // Log-uniform over 1e-12 … 1e12 (block means of magnitudes lie well inside).
        cases.extend((0..200_000).map(|_| 10f32.powf(rng.random_range(-12.0f32..12.0))));
        for &x in &cases {
            let (fast, libm) = (ln_1p_nonnegative(x), x.ln_1p());
            worst = worst.max(ulps(fast, libm));
            exact += usize::from(fast == libm);
            // f64's ln_1p rounded once to f32: the correctly rounded value but for double rounding.
            rounded += usize::from(fast == (x as f64).ln_1p() as f32);
        }
        assert!(worst <= 1, "worst {worst} ulp from libm");
        assert!(rounded as f64 >= 0.9999 * cases.len() as f64, "{rounded} of {} correctly rounded", cases.len());
        assert!(exact as f64 >= 0.9 * cases.len() as f64, "{exact} of {} equal to libm", cases.len());
        // Anything that is not a finite non-negative value goes through libm.
        let mut odd = [-0.5f32, f32::INFINITY, f32::NAN, 1.0];
        ln_1p_in_place(&mut odd);
        assert_eq!(odd[0], (-0.5f32).ln_1p());
        assert_eq!(odd[1], f32::INFINITY);
        assert!(odd[2].is_nan());
        assert_eq!(odd[3], 1f32.ln_1p());
    }
}
