//! Cells of a sweep grid: typed parameter values and stable ids (pure).

use crate::rng::StableHasher;
use std::fmt;
use std::sync::Arc;

/// A parameter value of a cell: what one axis (or base entry) sets.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A name or path (`small_car`, `winter`, `my.csv`).
    Str(Arc<str>),
    /// An integer (`seed`, `month`).
    Int(i64),
    /// A number (`vehicle.battery.capacity_kwh`).
    Float(f64),
    /// A switch (`cabin_climate`).
    Bool(bool),
}

impl ParamValue {
    /// Converts to a TOML value, to be merged into a trip config or vehicle tree.
    pub fn to_toml(&self) -> toml::Value {
        match self {
            ParamValue::Str(s) => toml::Value::String(s.to_string()),
            ParamValue::Int(i) => toml::Value::Integer(*i),
            ParamValue::Float(f) => toml::Value::Float(*f),
            ParamValue::Bool(b) => toml::Value::Boolean(*b),
        }
    }

    /// Converts a TOML scalar; `None` for tables, arrays and datetimes.
    pub fn from_toml(v: &toml::Value) -> Option<Self> {
        Some(match v {
            toml::Value::String(s) => ParamValue::Str(Arc::from(s.as_str())),
            toml::Value::Integer(i) => ParamValue::Int(*i),
            toml::Value::Float(f) => ParamValue::Float(*f),
            toml::Value::Boolean(b) => ParamValue::Bool(*b),
            _ => return None,
        })
    }

    /// The bytes [`ParamValue::hash_into`] feeds the hasher, appended to
    /// `out` (the grid precomputes the id hash from them; a test keeps the
    /// two in step).
    pub fn stable_bytes(&self, out: &mut Vec<u8>) {
        let f64_bits = |v: f64| {
            // As `StableHasher::write_f64`: -0.0 → 0.0, every NaN → NAN.
            let v = if v == 0.0 {
                0.0
            } else if v.is_nan() {
                f64::NAN
            } else {
                v
            };
            v.to_bits().to_le_bytes()
        };
        match self {
            ParamValue::Str(s) => {
                out.extend_from_slice(&1u64.to_le_bytes());
                out.extend_from_slice(&(s.len() as u64).to_le_bytes());
                out.extend_from_slice(s.as_bytes());
            }
            ParamValue::Int(i) => {
                out.extend_from_slice(&3u64.to_le_bytes());
                out.extend_from_slice(&f64_bits(*i as f64));
            }
            ParamValue::Float(f) => {
                out.extend_from_slice(&3u64.to_le_bytes());
                out.extend_from_slice(&f64_bits(*f));
            }
            ParamValue::Bool(b) => {
                out.extend_from_slice(&4u64.to_le_bytes());
                out.extend_from_slice(&(*b as u64).to_le_bytes());
            }
        }
    }

    /// Feeds the value, with its type, into a stable hasher.
    pub fn hash_into(&self, h: &mut StableHasher) {
        match self {
            ParamValue::Str(s) => {
                h.write_u64(1);
                h.write_str(s);
            }
            ParamValue::Int(i) => {
                // Integers and floats that are equal hash alike, so `2020`
                // and `2020.0` name the same cell.
                h.write_u64(3);
                h.write_f64(*i as f64);
            }
            ParamValue::Float(f) => {
                h.write_u64(3);
                h.write_f64(*f);
            }
            ParamValue::Bool(b) => {
                h.write_u64(4);
                h.write_u64(*b as u64);
            }
        }
    }
}

impl fmt::Display for ParamValue {
    /// The value as it appears in partition directory names and listings.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Str(s) => f.write_str(s),
            ParamValue::Int(i) => write!(f, "{i}"),
            ParamValue::Float(x) => write!(f, "{x}"),
            ParamValue::Bool(b) => write!(f, "{b}"),
        }
    }
}

/// A cell's id: a stable 64-bit hash of its resolved parameters, printed as
/// 16 hex digits. It does not depend on the cell's position in the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct CellId(pub u64);

impl fmt::Display for CellId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

/// Computes the id of a cell from its resolved parameters (every base entry
/// and axis value, by dotted path) and the sweep seed. The order of `params`
/// does not matter: they are hashed sorted by path.
pub fn cell_id(seed: u64, params: &[(Arc<str>, ParamValue)]) -> CellId {
    let mut sorted: Vec<&(Arc<str>, ParamValue)> = params.iter().collect();
    sorted.sort_by(|a, b| a.0.cmp(&b.0));
    let mut h = StableHasher::new();
    h.write_u64(seed);
    for (k, v) in sorted {
        h.write_str(k);
        v.hash_into(&mut h);
    }
    CellId(h.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(k: &str, v: ParamValue) -> (Arc<str>, ParamValue) {
        (Arc::from(k), v)
    }

    #[test]
    fn id_ignores_order_and_sees_values() {
        let a = vec![
            p("vehicle", ParamValue::Str("small_car".into())),
            p("technology_year", ParamValue::Int(2020)),
        ];
        let b = vec![a[1].clone(), a[0].clone()];
        assert_eq!(cell_id(1, &a), cell_id(1, &b));
        let c = vec![a[0].clone(), p("technology_year", ParamValue::Int(2030))];
        assert_ne!(cell_id(1, &a), cell_id(1, &c));
        assert_ne!(cell_id(1, &a), cell_id(2, &a));
        let d = vec![
            a[0].clone(),
            p("technology_year", ParamValue::Float(2020.0)),
        ];
        assert_eq!(cell_id(1, &a), cell_id(1, &d));
        assert_eq!(format!("{}", CellId(255)), "00000000000000ff");
    }

    #[test]
    fn stable_bytes_are_what_hash_into_writes() {
        for v in [
            ParamValue::Str("small_car".into()),
            ParamValue::Str("".into()),
            ParamValue::Int(-5),
            ParamValue::Int(0),
            ParamValue::Float(-0.0),
            ParamValue::Float(f64::NAN),
            ParamValue::Float(0.935),
            ParamValue::Bool(true),
        ] {
            let mut a = StableHasher::new();
            v.hash_into(&mut a);
            let mut bytes = Vec::new();
            v.stable_bytes(&mut bytes);
            let mut b = StableHasher::new();
            b.write_bytes(&bytes);
            assert_eq!(a.finish(), b.finish(), "{v:?}");
        }
    }
}
