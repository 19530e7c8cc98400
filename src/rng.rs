//! Portable, seeded random numbers and stable hashing (no OS or thread-local source).
//!
//! Everything here is a named, published algorithm implemented in plain
//! integer arithmetic, so the same seed gives the same stream on every
//! platform, Rust version and thread count:
//!
//! - [`SplitMix64`] (Steele, Lea & Flood 2014; reference C code by S. Vigna,
//!   <https://prng.di.unimi.it/splitmix64.c>) expands one `u64` seed into
//!   well-mixed words;
//! - [`Xoshiro256`] is xoshiro256** 1.0 (Blackman & Vigna 2018,
//!   <https://prng.di.unimi.it/xoshiro256starstar.c>), the generator;
//! - [`StableHasher`] hashes ids and seeds: FNV-1a 64 over bytes, then the
//!   SplitMix64 finaliser to spread FNV's weak low bits.
//!
//! No IO.

/// The SplitMix64 increment (the golden-ratio "Weyl" constant).
const SPLITMIX_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// The SplitMix64 output function (a bijection on `u64`), also used as the
/// finaliser of [`StableHasher`].
#[inline]
fn splitmix_mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// SplitMix64: a tiny 64-bit generator used to seed [`Xoshiro256`].
///
/// Follows Vigna's reference `splitmix64.c` exactly.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// Starts the generator at `seed` (any value, including 0, is fine).
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// Returns the next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(SPLITMIX_GAMMA);
        splitmix_mix(self.state)
    }
}

/// The xoshiro256** 1.0 generator: 256 bits of state, period 2²⁵⁶ − 1.
///
/// Follows Vigna's reference `xoshiro256starstar.c` exactly.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Xoshiro256 {
    s: [u64; 4],
}

impl Xoshiro256 {
    /// Seeds the state with four consecutive [`SplitMix64`] outputs from
    /// `seed`, as the xoshiro authors recommend.
    ///
    /// The all-zero state (the one state xoshiro must avoid) cannot arise:
    /// SplitMix64's output function is a bijection, so at most one of four
    /// distinct consecutive internal states maps to 0.
    pub fn seed_from_u64(seed: u64) -> Self {
        let mut sm = SplitMix64::new(seed);
        Self {
            s: [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()],
        }
    }

    /// Builds a generator from a raw state (for reference-vector tests).
    #[cfg(test)]
    fn from_state(s: [u64; 4]) -> Self {
        Self { s }
    }

    /// Returns the next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Returns a uniform `f64` in `[0, 1)` built from the top 53 bits of
    /// [`next_u64`](Self::next_u64) (the high bits are the best ones).
    pub fn next_f64(&mut self) -> f64 {
        // 2^-53: every value k·2^-53, k < 2^53, is exactly representable.
        const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
        (self.next_u64() >> 11) as f64 * SCALE
    }

    /// Returns a uniform `f64` in `[lo, hi)` (for `lo < hi`), as
    /// `lo + (hi − lo)·u` with `u` from [`next_f64`](Self::next_f64).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// FNV-1a 64-bit offset basis.
const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a 64-bit prime.
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// A stable 64-bit hasher for ids and seeds.
///
/// Unlike `std`'s `DefaultHasher`, whose algorithm may change between Rust
/// versions, this is fixed: FNV-1a 64 over the written bytes, then the
/// SplitMix64 finaliser. Integers are written little-endian, so the hash is
/// the same on every platform. Not meant to resist adversarial inputs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StableHasher {
    state: u64,
}

impl Default for StableHasher {
    fn default() -> Self {
        Self::new()
    }
}

impl StableHasher {
    /// Starts an empty hash.
    pub fn new() -> Self {
        Self { state: FNV_OFFSET }
    }

    /// Feeds raw bytes.
    pub fn write_bytes(&mut self, b: &[u8]) {
        for &byte in b {
            self.state ^= u64::from(byte);
            self.state = self.state.wrapping_mul(FNV_PRIME);
        }
    }

    /// Feeds a string, prefixed by its byte length so that
    /// `("ab", "c")` and `("a", "bc")` hash differently.
    pub fn write_str(&mut self, s: &str) {
        self.write_u64(s.len() as u64);
        self.write_bytes(s.as_bytes());
    }

    /// Feeds a `u64` as 8 little-endian bytes.
    pub fn write_u64(&mut self, v: u64) {
        self.write_bytes(&v.to_le_bytes());
    }

    /// Feeds an `f64` by its bit pattern, with `-0.0` normalised to `0.0`
    /// (they compare equal, so they must hash equal) and every NaN
    /// normalised to the canonical `f64::NAN`.
    pub fn write_f64(&mut self, v: f64) {
        let v = if v == 0.0 {
            0.0
        } else if v.is_nan() {
            f64::NAN
        } else {
            v
        };
        self.write_u64(v.to_bits());
    }

    /// Returns the hash of everything written so far (does not reset).
    pub fn finish(&self) -> u64 {
        splitmix_mix(self.state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_known_answers() {
        // Published reference values for seed 1234567 (also reproduced with
        // Vigna's splitmix64.c compiled with gcc).
        let mut sm = SplitMix64::new(1_234_567);
        assert_eq!(sm.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(sm.next_u64(), 3_203_168_211_198_807_973);
        assert_eq!(sm.next_u64(), 9_817_491_932_198_370_423);
    }

    #[test]
    fn xoshiro256starstar_reference_state_1234() {
        // Provenance: Vigna's xoshiro256starstar.c, transcribed verbatim into
        // a C program, compiled with gcc and run from s = {1, 2, 3, 4}; the
        // same vector appears in the rand_xoshiro crate's tests.
        let mut x = Xoshiro256::from_state([1, 2, 3, 4]);
        let expected: [u64; 6] = [
            11_520,
            0,
            1_509_978_240,
            1_215_971_899_390_074_240,
            1_216_172_134_540_287_360,
            607_988_272_756_665_600,
        ];
        for e in expected {
            assert_eq!(x.next_u64(), e);
        }
    }

    #[test]
    fn xoshiro256starstar_seeded_via_splitmix() {
        // Provenance: the same C program, seeding s[0..4] with four
        // consecutive splitmix64.c outputs from x = 42 (and x = 0).
        let mut x = Xoshiro256::seed_from_u64(42);
        let expected: [u64; 6] = [
            1_546_998_764_402_558_742,
            6_990_951_692_964_543_102,
            12_544_586_762_248_559_009,
            17_057_574_109_182_124_193,
            18_295_552_978_065_317_476,
            14_199_186_830_065_750_584,
        ];
        for e in expected {
            assert_eq!(x.next_u64(), e);
        }
        let mut z = Xoshiro256::seed_from_u64(0);
        assert_eq!(z.next_u64(), 11_091_344_671_253_066_420);
        assert_eq!(z.next_u64(), 13_793_997_310_169_335_082);
        assert_eq!(z.next_u64(), 1_900_383_378_846_508_768);
    }

    #[test]
    fn next_f64_uses_top_53_bits() {
        // First output from seed 42 is 1546998764402558742; >> 11 then ·2^-53.
        let mut x = Xoshiro256::seed_from_u64(42);
        let expected = (1_546_998_764_402_558_742u64 >> 11) as f64 / 9_007_199_254_740_992.0;
        assert_eq!(x.next_f64(), expected);
        // State {1,2,3,4} gives 11520 first; 11520 >> 11 = 5, so 5·2^-53.
        let mut y = Xoshiro256::from_state([1, 2, 3, 4]);
        assert_eq!(y.next_f64(), 5.0 / 9_007_199_254_740_992.0);
        // The second output is 0, the smallest value.
        assert_eq!(y.next_f64(), 0.0);
    }

    #[test]
    fn uniform_draws_are_in_range_with_mean_one_half() {
        let mut x = Xoshiro256::seed_from_u64(7);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = x.next_f64();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        let mean = sum / n as f64;
        assert!((mean - 0.5).abs() < 0.01, "mean = {mean}");

        let mut sum = 0.0;
        for _ in 0..n {
            let u = x.uniform(200.0, 1000.0);
            assert!((200.0..1000.0).contains(&u));
            sum += u;
        }
        let mean = sum / n as f64;
        assert!((mean - 600.0).abs() < 8.0, "mean = {mean}");
    }

    #[test]
    fn stable_hasher_regression_values() {
        // FNV-1a of the empty input is the offset basis; the hash is its
        // SplitMix64 finaliser. Hard-coded as regression guards: these must
        // never change, or stored seeds and ids would silently change.
        assert_eq!(StableHasher::new().finish(), splitmix_mix(FNV_OFFSET));
        // FNV-1a 64 of "a" is the published value 0xaf63dc4c8601ec8c.
        let mut h = StableHasher::new();
        h.write_bytes(b"a");
        assert_eq!(h.state, 0xaf63_dc4c_8601_ec8c);

        let mut h = StableHasher::new();
        h.write_str("evsweep");
        h.write_u64(42);
        h.write_f64(0.03);
        assert_eq!(h.finish(), FIXED_INPUT_HASH);
    }

    /// Hash of `write_str("evsweep"); write_u64(42); write_f64(0.03)`,
    /// computed independently by a small C program doing FNV-1a 64 over the
    /// same little-endian bytes followed by the SplitMix64 mix.
    const FIXED_INPUT_HASH: u64 = 12_327_939_690_389_810_196;

    #[test]
    fn stable_hasher_distinguishes_inputs() {
        let hash = |f: &dyn Fn(&mut StableHasher)| {
            let mut h = StableHasher::new();
            f(&mut h);
            h.finish()
        };
        let a = hash(&|h| {
            h.write_str("ab");
            h.write_str("c");
        });
        let b = hash(&|h| {
            h.write_str("a");
            h.write_str("bc");
        });
        assert_ne!(a, b);
        assert_ne!(hash(&|h| h.write_u64(1)), hash(&|h| h.write_u64(2)));
        assert_ne!(hash(&|h| h.write_f64(1.0)), hash(&|h| h.write_f64(-1.0)));
        // -0.0 == 0.0 and must hash the same; all NaNs hash the same.
        assert_eq!(hash(&|h| h.write_f64(-0.0)), hash(&|h| h.write_f64(0.0)));
        assert_eq!(
            hash(&|h| h.write_f64(f64::NAN)),
            hash(&|h| h.write_f64(-f64::NAN))
        );
        // Same input, same hash (no per-process randomness).
        assert_eq!(hash(&|h| h.write_str("x")), hash(&|h| h.write_str("x")));
    }
}
