//! The one reader of evsweep's comma-separated input files: cycles
//! (`time_s,speed_kmh`), road profiles, motor maps, fuel-cell curves and the
//! charging model's tables. Pure (text in).
//!
//! The dialect every input shares: a header line of column names, then one
//! row per line; fields split at commas and trimmed; blank lines skipped;
//! `\r\n` line ends and a leading UTF-8 byte-order mark (what spreadsheet
//! programs write) accepted; no quoting (no input has a comma inside a
//! field). Every error has one form, `file:line: field: message`, with
//! the 1-based line an editor shows.

use std::fmt;

/// A malformed input: where (source, line, field) and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsvError {
    /// Name of the source, e.g. the file's path.
    pub source_name: String,
    /// 1-based line.
    pub line: usize,
    /// Column name, or `header` / `row` for the line as a whole.
    pub field: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}: {}: {}",
            self.source_name, self.line, self.field, self.message
        )
    }
}

impl std::error::Error for CsvError {}

/// A parsed file: its header and its data rows, borrowed from the text.
#[derive(Debug, Clone)]
pub struct Csv<'a> {
    source_name: &'a str,
    header_line: usize,
    header: Vec<&'a str>,
    /// Every data row's fields, row after row (`header.len()` per row):
    /// one allocation for the file, not one per row.
    fields: Vec<&'a str>,
    /// Each data row's 1-based line.
    lines: Vec<usize>,
}

/// One data row of a [`Csv`].
#[derive(Debug, Clone, Copy)]
pub struct Row<'c, 'a> {
    csv: &'c Csv<'a>,
    line: usize,
    fields: &'c [&'a str],
}

impl<'a> Csv<'a> {
    /// Splits `text` into header and rows; every row must have as many
    /// fields as the header. `source_name` labels errors.
    pub fn parse(text: &'a str, source_name: &'a str) -> Result<Self, CsvError> {
        Self::read(text, source_name, None)
    }

    /// [`Csv::parse`] of a file whose header must be exactly `columns`.
    pub fn with_header(
        text: &'a str,
        source_name: &'a str,
        columns: &[&str],
    ) -> Result<Self, CsvError> {
        Self::read(text, source_name, Some(columns))
    }

    /// The header, checked against `columns` if given before any row is
    /// (so that a file of another format is named as such), then the rows.
    fn read(
        text: &'a str,
        source_name: &'a str,
        columns: Option<&[&str]>,
    ) -> Result<Self, CsvError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty());
        let Some((header_line, header)) = lines.next() else {
            return Err(CsvError {
                source_name: source_name.to_string(),
                line: 1,
                field: "header".into(),
                message: "the file is empty".into(),
            });
        };
        let mut csv = Self {
            source_name,
            header_line,
            header: header.split(',').map(str::trim).collect(),
            fields: Vec::new(),
            lines: Vec::new(),
        };
        if let Some(want) = columns.filter(|want| csv.header != *want) {
            return Err(csv.error(
                header_line,
                "header",
                format!("`{header}` is not allowed; expected `{}`", want.join(",")),
            ));
        }
        let width = csv.header.len();
        // At most one row per remaining line: sized once.
        let most = text.bytes().filter(|&b| b == b'\n').count() + 1;
        csv.fields.reserve(most * width);
        csv.lines.reserve(most);
        for (line, l) in lines {
            let start = csv.fields.len();
            csv.fields.extend(l.split(',').map(str::trim));
            let found = csv.fields.len() - start;
            if found != width {
                return Err(csv.error(
                    line,
                    "row",
                    format!(
                        "{found} field(s), the header has {width} ({})",
                        csv.header.join(",")
                    ),
                ));
            }
            csv.lines.push(line);
        }
        Ok(csv)
    }

    /// The column names.
    pub fn header(&self) -> &[&'a str] {
        &self.header
    }

    /// Name of the source.
    pub fn source_name(&self) -> &'a str {
        self.source_name
    }

    /// The data rows, in file order.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = Row<'_, 'a>> {
        (0..self.lines.len()).map(move |r| self.row(r))
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// Whether there are no data rows.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Row `r` (0-based, in file order).
    pub fn row(&self, r: usize) -> Row<'_, 'a> {
        let width = self.header.len();
        Row {
            csv: self,
            line: self.lines[r],
            fields: &self.fields[r * width..(r + 1) * width],
        }
    }

    /// Index of column `name`, or an error naming the columns found.
    pub fn column(&self, name: &str) -> Result<usize, CsvError> {
        self.header.iter().position(|h| *h == name).ok_or_else(|| {
            self.error(
                self.header_line,
                name,
                format!("missing column (found: {})", self.header.join(",")),
            )
        })
    }

    /// An error at `line` in `field` of this file.
    pub fn error(&self, line: usize, field: &str, message: impl Into<String>) -> CsvError {
        CsvError {
            source_name: self.source_name.to_string(),
            line,
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// An error about the file as a whole (too few rows, an incomplete
    /// grid), at its header's line.
    pub fn file_error(&self, message: impl Into<String>) -> CsvError {
        self.error(self.header_line, "rows", message)
    }
}

impl<'a> Row<'_, 'a> {
    /// The row's 1-based line.
    pub fn line(&self) -> usize {
        self.line
    }

    /// The text of column `c`.
    pub fn text(&self, c: usize) -> &'a str {
        self.fields[c]
    }

    /// The number in column `c`: finite, else an error naming the column.
    pub fn number(&self, c: usize) -> Result<f64, CsvError> {
        let text = self.fields[c];
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            // Rust parses "inf" and "NaN"; neither is a usable value.
            Ok(_) => Err(self.error(c, format!("`{text}` is not a finite number"))),
            Err(_) => Err(self.error(c, format!("`{text}` is not a number"))),
        }
    }

    /// The number in column `c`, which `ok` must accept; else an error
    /// saying what is `allowed`.
    pub fn number_in(
        &self,
        c: usize,
        ok: impl Fn(f64) -> bool,
        allowed: &str,
    ) -> Result<f64, CsvError> {
        match self.number(c) {
            Ok(x) if ok(x) => Ok(x),
            Ok(x) => Err(self.error(c, format!("{x} is not allowed (allowed: {allowed})"))),
            Err(e) => Err(CsvError {
                message: format!("{} (allowed: {allowed})", e.message),
                ..e
            }),
        }
    }

    /// An error in column `c` of this row.
    pub fn error(&self, c: usize, message: impl Into<String>) -> CsvError {
        self.csv.error(self.line, self.csv.header[c], message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_and_errors_name_file_line_and_field() {
        let t = Csv::parse("\u{feff}a, b\r\n1,2\n\n3,x\n", "t.csv").unwrap();
        assert_eq!(t.header(), ["a", "b"]);
        assert_eq!(t.len(), 2);
        assert_eq!(t.row(0).number(1).unwrap(), 2.0);
        assert_eq!(t.row(1).line(), 4);
        let e = t.row(1).number(1).unwrap_err().to_string();
        assert_eq!(e, "t.csv:4: b: `x` is not a number");
        let e = Csv::parse("a,b\n1\n", "t.csv").unwrap_err().to_string();
        assert_eq!(e, "t.csv:2: row: 1 field(s), the header has 2 (a,b)");
        let e = t.column("c").unwrap_err().to_string();
        assert_eq!(e, "t.csv:1: c: missing column (found: a,b)");
        let e = Csv::parse(" \n\n", "e.csv").unwrap_err().to_string();
        assert_eq!(e, "e.csv:1: header: the file is empty");
    }

    #[test]
    fn numbers_are_finite_and_in_range() {
        let t = Csv::parse("x\ninf\n-1\n0.5\n", "n.csv").unwrap();
        let e = t.row(0).number(0).unwrap_err().to_string();
        assert_eq!(e, "n.csv:2: x: `inf` is not a finite number");
        let e = t.row(1).number_in(0, |v| v >= 0.0, ">= 0").unwrap_err();
        assert_eq!(
            e.to_string(),
            "n.csv:3: x: -1 is not allowed (allowed: >= 0)"
        );
        assert_eq!(t.row(2).number_in(0, |v| v >= 0.0, ">= 0").unwrap(), 0.5);
        let e = t.row(0).number_in(0, |v| v >= 0.0, ">= 0").unwrap_err();
        assert_eq!(
            e.to_string(),
            "n.csv:2: x: `inf` is not a finite number (allowed: >= 0)"
        );
    }

    #[test]
    fn a_fixed_header_is_checked_first() {
        let e = Csv::with_header("\nx,y,z\n1,2\n", "h.csv", &["time_s", "speed_kmh"])
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "h.csv:2: header: `x,y,z` is not allowed; expected `time_s,speed_kmh`"
        );
        let t = Csv::with_header(
            "time_s , speed_kmh\n0,1\n",
            "h.csv",
            &["time_s", "speed_kmh"],
        )
        .unwrap();
        assert_eq!(t.rows().count(), 1);
        assert_eq!(
            t.file_error("too few").to_string(),
            "h.csv:1: rows: too few"
        );
    }
}
