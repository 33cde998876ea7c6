//! Reader for plain numeric CSV matrices: one frame a row, comma separated, no header.
//!
//! This is the exchange format with other GPDM code (e.g. the reference MATLAB code's
//! training matrices), so it is strict: every row must have the same number of finite
//! numbers, and errors name the line and column.

use crate::error::GpdmError;
use nalgebra::DMatrix;
use std::path::Path;

/// Read a CSV matrix file. Blank lines are skipped; `#` starts a comment line.
pub fn read_matrix_csv(path: impl AsRef<Path>) -> Result<DMatrix<f64>, GpdmError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| GpdmError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_matrix_csv(&text, &path.display().to_string())
}

/// Parse CSV text; `origin` names the source in error messages.
pub fn parse_matrix_csv(text: &str, origin: &str) -> Result<DMatrix<f64>, GpdmError> {
    let mut values: Vec<f64> = Vec::new();
    let mut columns: Option<usize> = None;
    let mut rows = 0usize;
    for (index, raw) in text.lines().enumerate() {
        let line_no = index + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut count = 0usize;
        for (c, field) in line.split(',').enumerate() {
            let field = field.trim();
            let value: f64 = field.parse().map_err(|_| GpdmError::Csv {
                path: origin.to_string(),
                line: line_no,
                column: c + 1,
                problem: format!("not a number: {field:?}"),
            })?;
            if !value.is_finite() {
                return Err(GpdmError::Csv {
                    path: origin.to_string(),
                    line: line_no,
                    column: c + 1,
                    problem: format!("not finite: {field:?}"),
                });
            }
            values.push(value);
            count += 1;
        }
        match columns {
            None => columns = Some(count),
            Some(expected) if expected != count => {
                return Err(GpdmError::Csv {
                    path: origin.to_string(),
                    line: line_no,
                    column: count,
                    problem: format!("{count} columns, but the first row has {expected}"),
                });
            }
            Some(_) => {}
        }
        rows += 1;
    }
    let columns = columns.ok_or_else(|| GpdmError::Csv {
        path: origin.to_string(),
        line: 0,
        column: 0,
        problem: "no data rows".to_string(),
    })?;
    Ok(DMatrix::from_row_slice(rows, columns, &values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_rows_and_reports_bad_fields() {
        let m = parse_matrix_csv("1,2,3\n\n4,5,6\n", "t").unwrap();
        assert_eq!((m.nrows(), m.ncols()), (2, 3));
        assert_eq!(m[(1, 0)], 4.0);
        let err = parse_matrix_csv("1,2\n3,x\n", "t").unwrap_err().to_string();
        assert!(err.contains("t:2: column 2"), "{err}");
        let err = parse_matrix_csv("1,2\n3\n", "t").unwrap_err().to_string();
        assert!(err.contains("t:2"), "{err}");
        let err = parse_matrix_csv("1,NaN\n", "t").unwrap_err().to_string();
        assert!(err.contains("not finite"), "{err}");
        assert!(parse_matrix_csv("", "t").is_err());
    }
}
