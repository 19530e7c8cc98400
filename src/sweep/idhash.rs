//! Fast cell ids: the same value as [`crate::sweep::cell_id`], in O(axes)
//! multiply-adds instead of one FNV step per byte. Pure.
//!
//! [`StableHasher`](crate::rng::StableHasher) is FNV-1a 64: per byte,
//! `s ← (s ⊕ b)·P mod 2⁶⁴`. Since `s ⊕ b = s + b − 2(s ∧ b)` and `b < 256`,
//! each step adds a term that depends only on the low 8 bits of `s`; and
//! the low 8 bits of `(s ⊕ b)·P` depend only on those of `s`. By induction,
//! hashing a fixed byte string of length n from any state `s` gives
//!
//! `s ↦ s·Pⁿ + C(s mod 256)`  (mod 2⁶⁴)
//!
//! with a 256-entry table C. A cell's id hash is a fixed prefix (seed and
//! leading base entries) followed, in path order, by one fixed byte string
//! per axis value (path, value, and any base entries up to the next axis),
//! so it is one such jump per axis, then the SplitMix64 finaliser.
//! Tests check the result against `cell_id` and `StableHasher`.

use super::cell::{CellId, ParamValue};
use std::sync::Arc;

/// FNV-1a 64 offset basis and prime (as in `rng::StableHasher`).
const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// Grids with more axis values in all than this fall back to byte-wise
/// hashing: the tables take 2 KiB per value (here at most 32 MiB).
pub(crate) const MAX_TABLED_VALUES: usize = 16_384;

/// Grids with more axes than this fall back (the digits live on the stack).
pub(crate) const MAX_TABLED_AXES: usize = 64;

fn fnv(mut s: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        s ^= u64::from(b);
        s = s.wrapping_mul(FNV_PRIME);
    }
    s
}

/// The SplitMix64 finaliser (`StableHasher::finish`).
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// FNV-1a over one fixed byte string, as a jump `s ↦ s·mul + add[s mod 256]`.
#[derive(Debug, Clone)]
struct Jump {
    mul: u64,
    add: Box<[u64; 256]>,
}

impl Jump {
    fn new(bytes: &[u8]) -> Self {
        let mut mul = 1u64;
        for _ in 0..bytes.len() {
            mul = mul.wrapping_mul(FNV_PRIME);
        }
        let mut add = Box::new([0u64; 256]);
        for (low, slot) in add.iter_mut().enumerate() {
            let s0 = low as u64;
            *slot = fnv(s0, bytes).wrapping_sub(s0.wrapping_mul(mul));
        }
        Self { mul, add }
    }

    #[inline]
    fn apply(&self, s: u64) -> u64 {
        s.wrapping_mul(self.mul)
            .wrapping_add(self.add[(s & 0xff) as usize])
    }
}

/// A part of the id hash in path order.
#[derive(Debug, Clone)]
pub(crate) enum Part {
    /// A base entry.
    Base(Arc<str>, ParamValue),
    /// Axis `a`.
    Axis(usize),
}

fn key_bytes(k: &str, out: &mut Vec<u8>) {
    out.extend_from_slice(&(k.len() as u64).to_le_bytes());
    out.extend_from_slice(k.as_bytes());
}

/// One jump per value of one axis.
#[derive(Debug, Clone)]
struct Segment {
    axis: usize,
    jumps: Vec<Jump>,
}

/// The precomputed id hash of a grid.
#[derive(Debug, Clone)]
pub(crate) struct FastIds {
    prefix: u64,
    segments: Vec<Segment>,
}

impl FastIds {
    /// Precomputes the id hash for `parts` (sorted by path, as `cell_id`
    /// hashes them); `None` when the grid is too large for tables.
    pub(crate) fn new(
        seed: u64,
        parts: &[Part],
        names: &[Arc<str>],
        values: &[Vec<ParamValue>],
    ) -> Option<Self> {
        let total: usize = values.iter().map(Vec::len).sum();
        if total > MAX_TABLED_VALUES || names.len() > MAX_TABLED_AXES {
            return None;
        }
        let mut prefix_bytes = seed.to_le_bytes().to_vec();
        let mut i = 0;
        while let Some(Part::Base(k, v)) = parts.get(i) {
            key_bytes(k, &mut prefix_bytes);
            v.stable_bytes(&mut prefix_bytes);
            i += 1;
        }
        let mut segments = Vec::new();
        while let Some(Part::Axis(a)) = parts.get(i) {
            let a = *a;
            i += 1;
            // The base entries up to the next axis are the same for every value.
            let mut trailing = Vec::new();
            while let Some(Part::Base(k, v)) = parts.get(i) {
                key_bytes(k, &mut trailing);
                v.stable_bytes(&mut trailing);
                i += 1;
            }
            let jumps = values[a]
                .iter()
                .map(|v| {
                    let mut b = Vec::new();
                    key_bytes(&names[a], &mut b);
                    v.stable_bytes(&mut b);
                    b.extend_from_slice(&trailing);
                    Jump::new(&b)
                })
                .collect();
            segments.push(Segment { axis: a, jumps });
        }
        Some(Self {
            prefix: fnv(FNV_OFFSET, &prefix_bytes),
            segments,
        })
    }

    /// The id of the cell whose axis `a` has value index `digits[a]`.
    #[inline]
    pub(crate) fn id(&self, digits: &[u32]) -> CellId {
        let mut s = self.prefix;
        for seg in &self.segments {
            s = seg.jumps[digits[seg.axis] as usize].apply(s);
        }
        CellId(mix(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{SplitMix64, StableHasher};

    #[test]
    fn fnv_and_mix_are_stable_hasher() {
        let mut h = StableHasher::new();
        h.write_bytes(b"vehicle.battery.capacity_kwh");
        assert_eq!(
            mix(fnv(FNV_OFFSET, b"vehicle.battery.capacity_kwh")),
            h.finish()
        );
    }

    #[test]
    fn jump_equals_bytewise_fnv_from_any_state() {
        let mut rng = SplitMix64::new(1);
        for len in [0usize, 1, 7, 8, 33, 100] {
            let bytes: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
            let j = Jump::new(&bytes);
            for _ in 0..200 {
                let s = rng.next_u64();
                assert_eq!(j.apply(s), fnv(s, &bytes), "len {len}");
            }
        }
    }
}
