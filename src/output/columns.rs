//! Parameter (axis) columns: their Arrow types and builders (pure, no IO).

use super::{OutputError, Result};
use crate::sweep::cell::ParamValue;
use arrow_array::types::Int32Type;
use arrow_array::{
    ArrayRef, BooleanArray, DictionaryArray, Float64Array, Int32Array, Int64Array, StringArray,
};
use arrow_schema::DataType;
use std::collections::HashMap;
use std::sync::Arc;

/// The Arrow type of a parameter column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// Names and paths: `Dictionary(Int32, Utf8)` (few distinct values).
    Str,
    /// Integers: `Int64`.
    Int,
    /// Numbers, and columns that mix integers and numbers: `Float64`.
    Float,
    /// Switches: `Boolean`.
    Bool,
}

impl ColumnKind {
    /// The kind of one value.
    pub fn of(v: &ParamValue) -> Self {
        match v {
            ParamValue::Str(_) => ColumnKind::Str,
            ParamValue::Int(_) => ColumnKind::Int,
            ParamValue::Float(_) => ColumnKind::Float,
            ParamValue::Bool(_) => ColumnKind::Bool,
        }
    }

    /// The column's Arrow type.
    pub fn data_type(self) -> DataType {
        match self {
            ColumnKind::Str => dict_utf8(),
            ColumnKind::Int => DataType::Int64,
            ColumnKind::Float => DataType::Float64,
            ColumnKind::Bool => DataType::Boolean,
        }
    }

    fn name(self) -> &'static str {
        match self {
            ColumnKind::Str => "string",
            ColumnKind::Int => "integer",
            ColumnKind::Float => "float",
            ColumnKind::Bool => "boolean",
        }
    }

    /// The kind of a column holding values of kinds `self` and `other`, if
    /// they can share one: only integers and floats mix (into floats).
    fn merge(self, other: ColumnKind) -> Option<ColumnKind> {
        use ColumnKind::*;
        match (self, other) {
            (a, b) if a == b => Some(a),
            (Int, Float) | (Float, Int) => Some(Float),
            _ => None,
        }
    }
}

/// `Dictionary(Int32, Utf8)`, the type of every string column.
pub(crate) fn dict_utf8() -> DataType {
    DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
}

/// Infers the kind of each of the `names.len()` columns from all `rows`:
/// the kind of its values, `Float` where integers and floats mix, `Str`
/// for a column without rows. Fails on a row of the wrong width or a
/// column mixing other kinds.
///
/// Files of one table must agree on their schema, so the run infers kinds
/// once from the whole grid (or the first chunk the spec fixes) and passes
/// them to every chunk via [`AxisColumns::with_kinds`]; otherwise a chunk
/// whose values of a mixed axis happen to be all integers would write
/// `Int64` where the others write `Float64`.
pub fn infer_kinds<'a, I>(names: &[Arc<str>], rows: I) -> Result<Vec<ColumnKind>>
where
    I: IntoIterator<Item = &'a [ParamValue]>,
{
    let mut kinds: Vec<Option<ColumnKind>> = vec![None; names.len()];
    for (row, values) in rows.into_iter().enumerate() {
        check_width(row, names.len(), values.len())?;
        for ((k, v), name) in kinds.iter_mut().zip(values).zip(names) {
            let found = ColumnKind::of(v);
            *k = Some(match *k {
                None => found,
                Some(have) => have.merge(found).ok_or_else(|| OutputError::ColumnType {
                    column: name.to_string(),
                    row,
                    expected: have.name(),
                    found: found.name(),
                })?,
            });
        }
    }
    Ok(kinds
        .into_iter()
        .map(|k| k.unwrap_or(ColumnKind::Str))
        .collect())
}

/// The error for value `v` in column `column` (of kind `expected`) at `row`.
pub(crate) fn kind_mismatch(
    expected: ColumnKind,
    v: &ParamValue,
    column: &str,
    row: usize,
) -> OutputError {
    OutputError::ColumnType {
        column: column.to_string(),
        row,
        expected: expected.name(),
        found: ColumnKind::of(v).name(),
    }
}

pub(crate) fn check_width(row: usize, expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(OutputError::RowWidth {
            row,
            expected,
            found,
        })
    }
}

/// The parameter columns a sweep's summary and time series carry: every
/// axis by name, which of them partition the output, and optionally their
/// kinds fixed for the whole sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisColumns {
    /// Axis names (dotted parameter paths), in the order of the row values.
    pub names: Vec<Arc<str>>,
    /// Indices into `names` of the partition keys, outermost directory
    /// first. Partition columns live in the directory names, not the files.
    pub partition_by: Vec<usize>,
    /// Column kinds for every name, fixed for the whole sweep (see
    /// [`infer_kinds`]); `None` infers them from each batch's rows.
    pub kinds: Option<Vec<ColumnKind>>,
}

impl AxisColumns {
    /// Axis columns whose kinds are inferred per batch.
    pub fn new(names: Vec<Arc<str>>, partition_by: Vec<usize>) -> Self {
        Self {
            names,
            partition_by,
            kinds: None,
        }
    }

    /// Fixes the column kinds (one per name) for every batch.
    pub fn with_kinds(mut self, kinds: Vec<ColumnKind>) -> Self {
        self.kinds = Some(kinds);
        self
    }

    /// Checks `partition_by` (in range, no repeats) and the length of `kinds`.
    pub(crate) fn validate(&self) -> Result<()> {
        let n = self.names.len();
        for (i, &p) in self.partition_by.iter().enumerate() {
            if p >= n || self.partition_by[..i].contains(&p) {
                return Err(OutputError::PartitionIndex {
                    index: p,
                    columns: n,
                });
            }
        }
        if let Some(k) = &self.kinds {
            check_width(0, n, k.len())?;
        }
        Ok(())
    }

    /// Indices of the columns stored in the files (not partition keys), in order.
    pub(crate) fn stored(&self) -> Vec<usize> {
        (0..self.names.len())
            .filter(|i| !self.partition_by.contains(i))
            .collect()
    }

    /// The fixed kinds, or those inferred from `rows`.
    pub(crate) fn kinds_for<'a, I>(&self, rows: I) -> Result<Vec<ColumnKind>>
    where
        I: IntoIterator<Item = &'a [ParamValue]>,
    {
        self.validate()?;
        match &self.kinds {
            Some(k) => Ok(k.clone()),
            None => infer_kinds(&self.names, rows),
        }
    }

    /// The partition values of one row, in `partition_by` order.
    pub(crate) fn partition_values(&self, row: &[ParamValue]) -> Vec<ParamValue> {
        self.partition_by.iter().map(|&i| row[i].clone()).collect()
    }

    /// The `(key, value)` pairs of a partition, for [`super::partition_path`].
    pub(crate) fn partition_keys<'a>(
        &'a self,
        values: &'a [ParamValue],
    ) -> Vec<(&'a str, &'a ParamValue)> {
        self.partition_by
            .iter()
            .map(|&i| &*self.names[i])
            .zip(values)
            .collect()
    }
}

/// Builds one parameter column, each value repeated a given number of
/// times (once per summary row, once per kept step in the time series)
/// without per-row allocation.
pub(crate) enum ColumnBuilder {
    Str {
        index: HashMap<Arc<str>, i32>,
        values: Vec<Arc<str>>,
        keys: Vec<i32>,
    },
    Int(Vec<i64>),
    Float(Vec<f64>),
    Bool(Vec<bool>),
}

impl ColumnBuilder {
    pub(crate) fn new(kind: ColumnKind, capacity: usize) -> Self {
        match kind {
            ColumnKind::Str => ColumnBuilder::Str {
                index: HashMap::new(),
                values: Vec::new(),
                keys: Vec::with_capacity(capacity),
            },
            ColumnKind::Int => ColumnBuilder::Int(Vec::with_capacity(capacity)),
            ColumnKind::Float => ColumnBuilder::Float(Vec::with_capacity(capacity)),
            ColumnKind::Bool => ColumnBuilder::Bool(Vec::with_capacity(capacity)),
        }
    }

    fn kind(&self) -> ColumnKind {
        match self {
            ColumnBuilder::Str { .. } => ColumnKind::Str,
            ColumnBuilder::Int(_) => ColumnKind::Int,
            ColumnBuilder::Float(_) => ColumnKind::Float,
            ColumnBuilder::Bool(_) => ColumnKind::Bool,
        }
    }

    /// Appends `v` `n` times; `column` and `row` name it in errors.
    pub(crate) fn push_n(
        &mut self,
        v: &ParamValue,
        n: usize,
        column: &str,
        row: usize,
    ) -> Result<()> {
        let expected = self.kind();
        match (self, v) {
            (
                ColumnBuilder::Str {
                    index,
                    values,
                    keys,
                },
                ParamValue::Str(s),
            ) => {
                let key = match index.get(&**s) {
                    Some(&k) => k,
                    None => {
                        let k = i32::try_from(values.len()).map_err(|_| OutputError::Overflow {
                            what: "distinct values of a string column",
                            value: values.len() as u64,
                        })?;
                        index.insert(s.clone(), k);
                        values.push(s.clone());
                        k
                    }
                };
                keys.extend(std::iter::repeat_n(key, n));
            }
            (ColumnBuilder::Int(c), ParamValue::Int(i)) => c.extend(std::iter::repeat_n(*i, n)),
            // Integers in a float column: exact below 2^53, which covers
            // every integer a vehicle parameter takes.
            (ColumnBuilder::Float(c), ParamValue::Int(i)) => {
                c.extend(std::iter::repeat_n(*i as f64, n))
            }
            (ColumnBuilder::Float(c), ParamValue::Float(x)) => c.extend(std::iter::repeat_n(*x, n)),
            (ColumnBuilder::Bool(c), ParamValue::Bool(b)) => c.extend(std::iter::repeat_n(*b, n)),
            (_, v) => return Err(kind_mismatch(expected, v, column, row)),
        }
        Ok(())
    }

    pub(crate) fn finish(self) -> Result<ArrayRef> {
        Ok(match self {
            ColumnBuilder::Str { values, keys, .. } => {
                let dict = StringArray::from_iter_values(values.iter().map(|s| &**s));
                Arc::new(DictionaryArray::<Int32Type>::try_new(
                    Int32Array::from(keys),
                    Arc::new(dict),
                )?)
            }
            ColumnBuilder::Int(c) => Arc::new(Int64Array::from(c)),
            ColumnBuilder::Float(c) => Arc::new(Float64Array::from(c)),
            ColumnBuilder::Bool(c) => Arc::new(BooleanArray::from(c)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::Array;

    fn names(n: &[&str]) -> Vec<Arc<str>> {
        n.iter().map(|s| Arc::from(*s)).collect()
    }

    #[test]
    fn kinds_mix_int_and_float_only() {
        let n = names(&["a", "b", "c", "d"]);
        let r1 = vec![
            ParamValue::Str("x".into()),
            ParamValue::Int(1),
            ParamValue::Float(1.5),
            ParamValue::Bool(true),
        ];
        let r2 = vec![
            ParamValue::Str("y".into()),
            ParamValue::Int(2),
            ParamValue::Int(2),
            ParamValue::Bool(false),
        ];
        let k = infer_kinds(&n, [r1.as_slice(), r2.as_slice()]).unwrap();
        assert_eq!(
            k,
            vec![
                ColumnKind::Str,
                ColumnKind::Int,
                ColumnKind::Float,
                ColumnKind::Bool
            ]
        );
        let r3 = vec![
            ParamValue::Int(3),
            ParamValue::Int(2),
            ParamValue::Int(2),
            ParamValue::Bool(false),
        ];
        let e = infer_kinds(&n, [r1.as_slice(), r3.as_slice()]).unwrap_err();
        assert!(
            matches!(e, OutputError::ColumnType { ref column, row: 1, expected: "string", found: "integer" } if column == "a"),
            "{e}"
        );
        let e = infer_kinds(&n, [&r1[..2]]).unwrap_err();
        assert!(matches!(
            e,
            OutputError::RowWidth {
                row: 0,
                expected: 4,
                found: 2
            }
        ));
        assert_eq!(infer_kinds(&n, []).unwrap(), vec![ColumnKind::Str; 4]);
    }

    #[test]
    fn builder_repeats_and_dictionary_dedups() {
        let mut b = ColumnBuilder::new(ColumnKind::Str, 5);
        b.push_n(&ParamValue::Str("w".into()), 2, "s", 0).unwrap();
        b.push_n(&ParamValue::Str("v".into()), 1, "s", 1).unwrap();
        b.push_n(&ParamValue::Str("w".into()), 2, "s", 2).unwrap();
        let a = b.finish().unwrap();
        let d = a
            .as_any()
            .downcast_ref::<DictionaryArray<Int32Type>>()
            .unwrap();
        assert_eq!(d.keys().values().to_vec(), vec![0, 0, 1, 0, 0]);
        assert_eq!(d.values().len(), 2);
        let mut f = ColumnBuilder::new(ColumnKind::Float, 3);
        f.push_n(&ParamValue::Int(2), 2, "f", 0).unwrap();
        f.push_n(&ParamValue::Float(0.5), 1, "f", 1).unwrap();
        let a = f.finish().unwrap();
        let a = a.as_any().downcast_ref::<Float64Array>().unwrap();
        assert_eq!(a.values().to_vec(), vec![2.0, 2.0, 0.5]);
        let mut i = ColumnBuilder::new(ColumnKind::Int, 1);
        assert!(i.push_n(&ParamValue::Float(1.0), 1, "i", 7).is_err());
    }

    #[test]
    fn partition_indices_are_checked() {
        let a = AxisColumns::new(names(&["a", "b"]), vec![1, 1]);
        assert!(matches!(
            a.validate(),
            Err(OutputError::PartitionIndex {
                index: 1,
                columns: 2
            })
        ));
        let a = AxisColumns::new(names(&["a", "b"]), vec![2]);
        assert!(a.validate().is_err());
        let a = AxisColumns::new(names(&["a", "b", "c"]), vec![1]);
        assert_eq!(a.stored(), vec![0, 2]);
    }
}
