//! Two elementary functions for the step loop, inlined and with short
//! dependency chains: the battery voltage (MODEL.md §7) sits on the loop's
//! critical path (energy → voltage → debit → energy), so the latency of
//! `x.powi(n)` (a library call for a run-time `n`) and of libm's `exp`
//! bounds how fast a trip can run. Pure, no state.

/// `x^n` for `n >= 0` by repeated squaring, multiplying in exactly the order
/// of `__powidf2` (compiler-builtins and libgcc alike), which `f64::powi`
/// calls for an exponent known only at run time: the result is
/// bit-identical to `x.powi(n as i32)`, without the call.
#[inline(always)]
pub(crate) fn powi(mut x: f64, n: u32) -> f64 {
    if n == 15 {
        // The voltage model's p7, unrolled: the loop's products in its order.
        let x2 = x * x;
        let x4 = x2 * x2;
        return ((x * x2) * x4) * (x4 * x4);
    }
    let mut r = if n & 1 == 1 { x } else { 1.0 };
    let mut n = n >> 1;
    while n != 0 {
        x *= x;
        if n & 1 == 1 {
            r *= x;
        }
        n >>= 1;
    }
    r
}

/// Where [`exp`] switches from its polynomial to libm.
const NEAR_ZERO: f64 = 1.0 / 16.0;

/// `e^x`. For `|x| <= 1/16` (where the battery voltage model spends most of
/// a trip, and the warm tire) the degree-9 Taylor polynomial: its
/// truncation error is below `(1/16)^10/10! < 3e-19` relative, and the
/// evaluation `(1 + x) + x²·Q(x)`, `Q` by Estrin's scheme, rounds to within
/// about one ulp of the exact value (libm: half an ulp), at about half of
/// libm's latency. Elsewhere libm's `exp`.
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    if x.abs() <= NEAR_ZERO {
        exp_near_zero(x)
    } else {
        exp_libm(x)
    }
}

/// libm's `exp`, out of line and marked cold: a call clobbers every vector
/// register, and the step loop keeps its state in them; this way only the
/// rare path pays for saving them.
#[cold]
#[inline(never)]
fn exp_libm(x: f64) -> f64 {
    x.exp()
}

/// The polynomial of [`exp`], valid for `|x| <= 1/16`.
#[inline(always)]
fn exp_near_zero(x: f64) -> f64 {
    const C2: f64 = 1.0 / 2.0;
    const C3: f64 = 1.0 / 6.0;
    const C4: f64 = 1.0 / 24.0;
    const C5: f64 = 1.0 / 120.0;
    const C6: f64 = 1.0 / 720.0;
    const C7: f64 = 1.0 / 5040.0;
    const C8: f64 = 1.0 / 40320.0;
    const C9: f64 = 1.0 / 362880.0;
    let x2 = x * x;
    let x4 = x2 * x2;
    let q0 = C2 + C3 * x;
    let q1 = C4 + C5 * x;
    let q2 = C6 + C7 * x;
    let q3 = C8 + C9 * x;
    let q = (q0 + q1 * x2) + (q2 + q3 * x2) * x4;
    (1.0 + x) + x2 * q
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in ulps between two finite doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn powi_is_bit_identical_to_std() {
        let mut x = -1.3_f64;
        while x < 1.3 {
            for n in [1u32, 3, 7, 15, 16, 21, 31] {
                assert_eq!(
                    powi(x, n).to_bits(),
                    x.powi(std::hint::black_box(n as i32)).to_bits(),
                    "{x}^{n}"
                );
            }
            x += 0.000_731;
        }
        assert_eq!(powi(2.0, 0), 1.0);
    }

    #[test]
    fn exp_within_one_ulp_of_libm() {
        let mut worst = 0;
        let n = 200_000;
        for i in 0..=n {
            let x = -0.07 + 0.14 * f64::from(i) / f64::from(n);
            let d = ulps(exp(x), x.exp());
            worst = worst.max(d);
        }
        // Against libm (itself within half an ulp of the exact value).
        assert!(worst <= 1, "worst {worst} ulps");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(1.0), 1.0_f64.exp());
        assert_eq!(exp(-3.0), (-3.0_f64).exp());
    }
}
