//! Hive partition paths and grouping rows by partition (pure, no IO).

use crate::sweep::cell::ParamValue;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Whether a byte must be percent-encoded in a partition directory name:
/// the path separator, Hive's key/value separator, the escape itself, space
/// (shell- and URL-hostile), and control characters. Everything else,
/// non-ASCII UTF-8 included, is kept as is so directories stay readable.
fn needs_escape(b: u8) -> bool {
    matches!(b, b'/' | b'=' | b'%' | b' ' | b'\\') || b < 0x20 || b == 0x7f
}

/// Percent-encodes `s` for use as a partition key or value.
fn encode_into(out: &mut String, s: &str) {
    for ch in s.chars() {
        if ch.is_ascii() && needs_escape(ch as u8) {
            // Writing to a String cannot fail.
            let _ = write!(out, "%{:02X}", ch as u8);
        } else {
            out.push(ch);
        }
    }
}

/// The directory name `k=v` of one partition key and value.
fn segment(key: &str, value: &ParamValue) -> String {
    let mut s = String::with_capacity(key.len() + 16);
    encode_into(&mut s, key);
    s.push('=');
    encode_into(&mut s, &value.to_string());
    s
}

/// The partition directory of a row, e.g. `vehicle=small_car/season=winter`
/// for `[("vehicle", small_car), ("season", winter)]`.
///
/// Values are written with `ParamValue`'s `Display` (so `Float(40.0)` is
/// `40`, as `Int(40)`), keys and values percent-encoded (`%2F`) where they
/// contain `/`, `=`, `%`, space, `\` or control characters. Pure: no IO.
pub fn partition_path(keys: &[(&str, &ParamValue)]) -> PathBuf {
    keys.iter().map(|(k, v)| segment(k, v)).collect()
}

/// Reverses the percent-encoding of [`partition_path`] for one key or
/// value. A `%` not followed by two hex digits is kept literally (a
/// directory someone else named).
pub fn decode_partition_value(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = |c: u8| (c as char).to_digit(16);
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                // Two hex digits are at most 255: fits a byte.
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    // Decoding only replaces ASCII escapes, so invalid UTF-8 can only come
    // from an escaped byte ≥ 0x80 in a foreign directory name.
    String::from_utf8_lossy(&out).into_owned()
}

/// Groups row indices by their partition values, in order of first
/// appearance (stable: indices within a group ascend). Rows whose values
/// render to the same directory (`Int(40)` and `Float(40.0)`) share a
/// group, since they would share a file. Pure: no IO (cf. delta-rs
/// `divide_by_partition_values`).
pub fn divide_by_partition(
    partition_values: &[Vec<ParamValue>],
) -> Vec<(Vec<ParamValue>, Vec<usize>)> {
    let mut groups: Vec<(Vec<ParamValue>, Vec<usize>)> = Vec::new();
    let mut index: HashMap<Vec<String>, usize> = HashMap::new();
    for (row, values) in partition_values.iter().enumerate() {
        let key: Vec<String> = values.iter().map(ToString::to_string).collect();
        let g = *index.entry(key).or_insert_with(|| {
            groups.push((values.clone(), Vec::new()));
            groups.len() - 1
        });
        groups[g].1.push(row);
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;
    use std::sync::Arc;

    fn s(v: &str) -> ParamValue {
        ParamValue::Str(Arc::from(v))
    }

    #[test]
    fn partition_path_plain_and_encoded() {
        let (a, b) = (s("small_car"), s("winter"));
        assert_eq!(
            partition_path(&[("vehicle", &a), ("season", &b)]),
            Path::new("vehicle=small_car/season=winter")
        );
        let odd = s("a/b=c%d e\tf\u{7f}ü");
        let p = partition_path(&[("cycle", &odd)]);
        assert_eq!(p, Path::new("cycle=a%2Fb%3Dc%25d%20e%09f%7Fü"));
        assert_eq!(p.components().count(), 1);
        let v = p.to_str().unwrap().split_once('=').unwrap().1;
        assert_eq!(decode_partition_value(v), "a/b=c%d e\tf\u{7f}ü");
        // Keys are encoded too; dots are kept.
        let x = ParamValue::Float(40.5);
        assert_eq!(
            partition_path(&[
                ("vehicle.battery.capacity_kwh", &x),
                ("k=1", &ParamValue::Bool(true))
            ]),
            Path::new("vehicle.battery.capacity_kwh=40.5/k%3D1=true")
        );
        assert_eq!(
            partition_path(&[("y", &ParamValue::Int(-3)), ("f", &ParamValue::Float(40.0))]),
            Path::new("y=-3/f=40")
        );
        assert_eq!(partition_path(&[]), PathBuf::new());
        // A stray `%` that is not an escape survives decoding.
        assert_eq!(decode_partition_value("100%"), "100%");
        assert_eq!(decode_partition_value("%zz%4"), "%zz%4");
    }

    #[test]
    fn divide_groups_in_first_appearance_order() {
        let rows = vec![
            vec![s("car"), ParamValue::Int(1)],
            vec![s("truck"), ParamValue::Int(1)],
            vec![s("car"), ParamValue::Int(1)],
            vec![s("car"), ParamValue::Int(2)],
            vec![s("truck"), ParamValue::Int(1)],
            vec![s("car"), ParamValue::Float(2.0)],
        ];
        let g = divide_by_partition(&rows);
        assert_eq!(g.len(), 3);
        assert_eq!(g[0], (vec![s("car"), ParamValue::Int(1)], vec![0, 2]));
        assert_eq!(g[1], (vec![s("truck"), ParamValue::Int(1)], vec![1, 4]));
        // Float(2.0) lands in the same directory as Int(2): same group.
        assert_eq!(g[2], (vec![s("car"), ParamValue::Int(2)], vec![3, 5]));
        // No partition keys: one group with every row.
        let g = divide_by_partition(&[vec![], vec![], vec![]]);
        assert_eq!(g, vec![(vec![], vec![0, 1, 2])]);
        assert!(divide_by_partition(&[]).is_empty());
    }
}
