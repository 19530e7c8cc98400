//! A small comma-separated table reader for the charging inputs (mobility
//! tables, weather year, signal): a header of column names and rows of
//! fields, every error as `file:line: field: …`. Pure (text in).

use crate::charging::ChargingError;

/// A parsed table: the header and the data rows with their 1-based lines.
#[derive(Debug, Clone)]
pub struct Table {
    /// Name of the source, for messages.
    pub source: String,
    /// Column names, trimmed.
    pub header: Vec<String>,
    /// `(line, fields)` of each non-empty data row.
    pub rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// Parses `text`; every row must have as many fields as the header.
    pub fn parse(text: &str, source: &str) -> Result<Self, ChargingError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty());
        let Some((_, header)) = lines.next() else {
            return Err(ChargingError::input(
                source,
                1,
                "header",
                "the file is empty",
            ));
        };
        let header: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (line, l) in lines {
            let fields: Vec<String> = l.split(',').map(|s| s.trim().to_string()).collect();
            if fields.len() != header.len() {
                return Err(ChargingError::input(
                    source,
                    line,
                    "row",
                    format!(
                        "{} fields, the header has {} ({})",
                        fields.len(),
                        header.len(),
                        header.join(",")
                    ),
                ));
            }
            rows.push((line, fields));
        }
        Ok(Self {
            source: source.to_string(),
            header,
            rows,
        })
    }

    /// Index of column `name`, or an error naming the columns required.
    pub fn column(&self, name: &str) -> Result<usize, ChargingError> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            ChargingError::input(
                &self.source,
                1,
                name,
                format!("missing column (found: {})", self.header.join(",")),
            )
        })
    }

    /// The number in row `r`, column `c`: finite, else an error.
    pub fn number(&self, r: usize, c: usize) -> Result<f64, ChargingError> {
        let (line, fields) = &self.rows[r];
        let text = &fields[c];
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(ChargingError::input(
                &self.source,
                *line,
                &self.header[c],
                format!("'{text}' is not a finite number"),
            )),
        }
    }

    /// A non-negative number (a share or a bin bound).
    pub fn non_negative(&self, r: usize, c: usize) -> Result<f64, ChargingError> {
        let x = self.number(r, c)?;
        if x < 0.0 {
            let (line, _) = &self.rows[r];
            return Err(ChargingError::input(
                &self.source,
                *line,
                &self.header[c],
                format!("{x} is negative; allowed: ≥ 0"),
            ));
        }
        Ok(x)
    }

    /// The 1-based line of row `r`.
    pub fn line(&self, r: usize) -> usize {
        self.rows[r].0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_and_errors_name_file_line_and_field() {
        let t = Table::parse("a,b\n1,2\n\n3,x\n", "t.csv").unwrap();
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.number(0, 1).unwrap(), 2.0);
        let e = t.number(1, 1).unwrap_err().to_string();
        assert!(e.contains("t.csv:4: b:"), "{e}");
        let e = Table::parse("a,b\n1\n", "t.csv").unwrap_err().to_string();
        assert!(e.contains("t.csv:2: row:"), "{e}");
        let e = t.column("c").unwrap_err().to_string();
        assert!(e.contains("t.csv:1: c: missing column"), "{e}");
        let n = Table::parse("a\n-1\n", "n.csv").unwrap();
        assert!(n
            .non_negative(0, 0)
            .unwrap_err()
            .to_string()
            .contains("negative"));
    }
}
