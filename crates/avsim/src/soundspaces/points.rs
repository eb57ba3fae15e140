//! `points.txt`: one node per line, `index<TAB>x<TAB>y<TAB>z` in the mesh frame (z up, metres,
//! at the dataset's points height), as SoundSpaces' `load_metadata` reads it with
//! `np.loadtxt(delimiter="\t")`.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// One row of `points.txt`: the node index and its point in the mesh frame, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Node index (the graph's node id, the RIR files' receiver / source number).
    pub index: i64,
    /// `(x, y, z)` in the mesh frame, metres.
    pub mesh: [f64; 3],
}

/// Reads `points.txt`; errors name the file and line.
pub fn read_points(path: &Path) -> Result<Vec<Point>> {
    let text = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_points(&text, path)
}

/// Parses the bytes of a `points.txt` (read from `path`, which names it in errors). Blank lines
/// are skipped; fields are separated by tabs or spaces; the index may be written as a float
/// (`0.0`), as `np.savetxt` does.
pub fn parse_points(bytes: &[u8], path: &Path) -> Result<Vec<Point>> {
    let bad = |line: usize, message: String| Error::format("points.txt", path, format!("line {line}: {message}"));
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        bad(line, "not UTF-8 text".into())
    })?;
    let mut points = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let fields: Vec<&str> = line.split(['\t', ' ', ',']).filter(|f| !f.is_empty()).collect();
        if fields.is_empty() {
            continue;
        }
        if fields.len() != 4 {
            return Err(bad(line_no, format!("expected 4 fields (index, x, y, z), found {}", fields.len())));
        }
        let mut values = [0.0f64; 4];
        for (k, (field, value)) in fields.iter().zip(values.iter_mut()).enumerate() {
            *value = field
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(line_no, format!("field {} '{field}' is not a finite number", k + 1)))?;
        }
        let index = values[0];
        if index.fract() != 0.0 || !(0.0..=u32::MAX as f64).contains(&index) {
            return Err(bad(line_no, format!("index '{}' is not a non-negative integer", fields[0])));
        }
        let index = index as i64;
        if !seen.insert(index) {
            return Err(bad(line_no, format!("index {index} appears twice")));
        }
        points.push(Point { index, mesh: [values[1], values[2], values[3]] });
    }
    if points.is_empty() {
        return Err(Error::format("points.txt", path, "holds no point"));
    }
    Ok(points)
}

/// Writes `points.txt` as SoundSpaces' files are: tab-separated, the index as an integer.
pub fn write_points(path: &Path, points: &[Point]) -> Result<()> {
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut out = std::io::BufWriter::new(file);
    for p in points {
        writeln!(out, "{}\t{}\t{}\t{}", p.index, p.mesh[0], p.mesh[1], p.mesh[2]).map_err(|e| Error::io(path, e))?;
    }
    out.flush().map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_parse_and_errors_name_the_line() {
        let path = Path::new("points.txt");
        let points = parse_points(b"0\t1.5\t-2.0\t1.55\n\n1.0\t2.0\t-2.0\t1.55\n", path).unwrap();
        assert_eq!(
            points,
            vec![Point { index: 0, mesh: [1.5, -2.0, 1.55] }, Point { index: 1, mesh: [2.0, -2.0, 1.55] }]
        );
        let e = parse_points(b"0\t1\t2\t3\n1\t1\tx\t3\n", path).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("'x'"), "{e}");
        let e = parse_points(b"0\t1\t2\n", path).unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("found 3"), "{e}");
        let e = parse_points(b"0\t1\t2\t3\n0\t1\t2\t3\n", path).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("twice"), "{e}");
        let e = parse_points(b"0.5\t1\t2\t3\n", path).unwrap_err().to_string();
        assert!(e.contains("not a non-negative integer"), "{e}");
        assert!(parse_points(b"\n\n", path).unwrap_err().to_string().contains("no point"));
    }
}
