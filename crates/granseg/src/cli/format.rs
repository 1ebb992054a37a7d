//! Output tables (aligned text, CSV, JSON) and parameter-list parsing, shared by
//! the subcommands of the `granseg` binary.
//!
//! # Parameter values
//!
//! A numeric flag takes a comma-separated list of items, each of which is
//!
//! * a single value: `0.9`, `1/8` (a fraction `p/q` is accepted);
//! * a linear range `a:b:n`: `n` equally spaced values from `a` to `b` inclusive;
//! * a geometric range `a:b:log:n`: `n` values from `a` to `b` inclusive with a
//!   constant ratio (`a, b > 0`).
//!
//! For example `--mu 0.125:8:log:7` gives `1/8, 1/4, ..., 8`, and
//! `--alpha 0.5,0.6:1:5` gives `0.5, 0.6, 0.7, 0.8, 0.9, 1`. A range must have
//! `a < b` and `n >= 2`, or `a = b` and `n = 1`; reversed or empty ranges are
//! errors. The values of each parameter are checked against the parameter's
//! [`Domain`], and the error message names the parameter, the value and the
//! valid range.
//!
//! # Tables
//!
//! A [`Table`] has named columns and rows of [`Value`]s, rendered by
//! [`Table::render`] as an aligned text table (numbers to 6 significant digits),
//! as CSV (header line with the column names, numbers in full precision), or as
//! a JSON array with one object per row whose keys are the column names
//! (non-finite numbers become `null`).

use std::fmt::Write as _;

/// Output format of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum OutputFormat {
    /// Aligned text table for humans (6 significant digits).
    #[default]
    Table,
    /// Comma-separated values with a header line (full precision).
    Csv,
    /// JSON array, one object per row keyed by the column names.
    Json,
}

/// An error in a parameter list: names the parameter, the value and the valid form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamError(pub String);

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParamError {}

/// The valid set of a numeric parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Domain {
    /// A coefficient of normal restitution, in `(0, 1]`.
    Restitution,
    /// A finite, strictly positive number (mass or diameter ratio, ...).
    Positive,
    /// A finite number `>= 0` (volume fraction, ...).
    NonNegative,
    /// A finite number `< 1` and `>= 0` (a solid volume fraction).
    VolumeFraction,
    /// Any finite number.
    Finite,
    /// The spatial dimension: 2 or 3.
    Dimension,
    /// A positive integer count.
    Count,
}

impl Domain {
    /// Human-readable description of the valid range.
    pub fn describe(self) -> &'static str {
        match self {
            Domain::Restitution => "in (0, 1]",
            Domain::Positive => "finite and > 0",
            Domain::NonNegative => "finite and >= 0",
            Domain::VolumeFraction => "in [0, 1)",
            Domain::Finite => "finite",
            Domain::Dimension => "2 (disks) or 3 (spheres)",
            Domain::Count => "a positive integer",
        }
    }

    /// Whether `x` lies in the domain.
    pub fn contains(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Domain::Restitution => x > 0.0 && x <= 1.0,
                Domain::Positive => x > 0.0,
                Domain::NonNegative => x >= 0.0,
                Domain::VolumeFraction => (0.0..1.0).contains(&x),
                Domain::Finite => true,
                Domain::Dimension => x == 2.0 || x == 3.0,
                Domain::Count => x >= 1.0 && x.fract() == 0.0,
            }
    }
}

fn parse_number(name: &str, item: &str, whole: &str) -> Result<f64, ParamError> {
    let t = item.trim();
    let parsed = if let Some((p, q)) = t.split_once('/') {
        match (p.trim().parse::<f64>(), q.trim().parse::<f64>()) {
            (Ok(p), Ok(q)) if q != 0.0 => Some(p / q),
            _ => None,
        }
    } else {
        t.parse::<f64>().ok()
    };
    parsed.ok_or_else(|| {
        ParamError(format!(
            "invalid --{name} '{whole}': '{t}' is not a number (expected a value like 0.9 or \
             1/8, a list like 1,2,4, or a range a:b:n or a:b:log:n)"
        ))
    })
}

fn parse_count(name: &str, item: &str, whole: &str) -> Result<usize, ParamError> {
    item.trim().parse::<usize>().map_err(|_| {
        ParamError(format!(
            "invalid --{name} range '{whole}': the number of points '{}' must be a \
             non-negative integer (range syntax a:b:n or a:b:log:n)",
            item.trim()
        ))
    })
}

/// Largest number of values of one parameter list, and of a Cartesian product of lists.
pub const MAX_POINTS: usize = 1_000_000;

/// Round to 12 significant digits, so that range points land on the decimal values a
/// user expects (`0.125`, not `0.12500000000000003`).
fn round12(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// Expand one range item `a:b:n` or `a:b:log:n`.
fn parse_range(name: &str, item: &str, whole: &str) -> Result<Vec<f64>, ParamError> {
    let parts: Vec<&str> = item.split(':').collect();
    let (a, b, log, n) = match parts.as_slice() {
        [a, b, n] => (a, b, false, n),
        [a, b, kind, n] if kind.trim().eq_ignore_ascii_case("log") => (a, b, true, n),
        [a, b, kind, n] if kind.trim().eq_ignore_ascii_case("lin") => (a, b, false, n),
        _ => {
            return Err(ParamError(format!(
                "invalid --{name} range '{item}': expected a:b:n (linear) or a:b:log:n \
                 (geometric), for example 0.5:1:6 or 0.125:8:log:7"
            )));
        }
    };
    let a = parse_number(name, a, whole)?;
    let b = parse_number(name, b, whole)?;
    let n = parse_count(name, n, whole)?;
    if !a.is_finite() || !b.is_finite() {
        return Err(ParamError(format!(
            "invalid --{name} range '{item}': the end points must be finite"
        )));
    }
    if n == 0 {
        return Err(ParamError(format!(
            "invalid --{name} range '{item}': empty range (n = 0 points); n must be >= 1"
        )));
    }
    if n > MAX_POINTS {
        return Err(ParamError(format!(
            "invalid --{name} range '{item}': n = {n} points; at most {MAX_POINTS} are allowed"
        )));
    }
    if a > b {
        return Err(ParamError(format!(
            "invalid --{name} range '{item}': reversed range (start {a} > end {b}); \
             write it with start <= end"
        )));
    }
    if a == b && n > 1 {
        return Err(ParamError(format!(
            "invalid --{name} range '{item}': empty range (start = end = {a} with n = {n}); \
             use a single value {a} or start < end"
        )));
    }
    if a < b && n == 1 {
        return Err(ParamError(format!(
            "invalid --{name} range '{item}': n = 1 point cannot span [{a}, {b}]; use n >= 2"
        )));
    }
    if log && (a <= 0.0 || b <= 0.0) {
        return Err(ParamError(format!(
            "invalid --{name} range '{item}': a geometric (log) range needs end points > 0"
        )));
    }
    if n == 1 {
        return Ok(vec![a]);
    }
    let last = (n - 1) as f64;
    let values = (0..n)
        .map(|i| {
            if i == n - 1 {
                b
            } else if log {
                round12((a.ln() + (b.ln() - a.ln()) * i as f64 / last).exp())
            } else {
                round12(a + (b - a) * i as f64 / last)
            }
        })
        .collect();
    Ok(values)
}

/// Parse a parameter list (values, fractions, `a:b:n`, `a:b:log:n`, comma-separated)
/// for the flag `--name` and check every value against `domain`.
///
/// Errors name the parameter, the offending value and the valid range.
pub fn parse_list(name: &str, spec: &str, domain: Domain) -> Result<Vec<f64>, ParamError> {
    if spec.trim().is_empty() {
        return Err(ParamError(format!(
            "invalid --{name}: empty value; give a value, a list 1,2,4 or a range a:b:n"
        )));
    }
    let mut out = Vec::new();
    for item in spec.split(',') {
        if item.trim().is_empty() {
            return Err(ParamError(format!(
                "invalid --{name} '{spec}': empty item in the list"
            )));
        }
        if item.contains(':') {
            out.extend(parse_range(name, item, spec)?);
        } else {
            out.push(parse_number(name, item, spec)?);
        }
    }
    for &x in &out {
        if !domain.contains(x) {
            return Err(ParamError(format!(
                "invalid {name} = {x}: must be {}",
                domain.describe()
            )));
        }
    }
    Ok(out)
}

/// Parse a list of spatial dimensions (`2`, `3`, `2,3`).
pub fn parse_dims(spec: &str) -> Result<Vec<u32>, ParamError> {
    Ok(parse_list("dim", spec, Domain::Dimension)?
        .into_iter()
        .map(|x| x as u32)
        .collect())
}

/// One cell of a [`Table`].
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A real number (NaN/infinite are shown as `nan`/`inf`, `null` in JSON).
    Num(f64),
    /// An integer (dimension, counts).
    Int(i64),
    /// Text (a case name, a Sonine level, an error message).
    Text(String),
    /// No value (not applicable or not computed): empty in CSV, `-` in tables,
    /// `null` in JSON.
    Missing,
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Num(x)
    }
}

impl From<u32> for Value {
    fn from(x: u32) -> Self {
        Value::Int(x as i64)
    }
}

impl From<&str> for Value {
    fn from(s: &str) -> Self {
        Value::Text(s.to_string())
    }
}

impl From<String> for Value {
    fn from(s: String) -> Self {
        Value::Text(s)
    }
}

impl From<Option<f64>> for Value {
    fn from(x: Option<f64>) -> Self {
        x.map_or(Value::Missing, Value::Num)
    }
}

/// Format a number for humans: 6 significant digits, fixed notation when
/// `1e-4 <= |x| < 1e6`, scientific otherwise.
pub fn human_number(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let ax = x.abs();
    if (1e-4..1e6).contains(&ax) {
        let digits_before = ax.log10().floor() as i32 + 1;
        let decimals = (6 - digits_before).max(0) as usize;
        let s = format!("{x:.decimals$}");
        // trim trailing zeros of the decimals, keep at least one digit after the point
        if s.contains('.') {
            let t = s.trim_end_matches('0');
            let t = t.strip_suffix('.').unwrap_or(t);
            if t == "-0" {
                "0".to_string()
            } else {
                t.to_string()
            }
        } else {
            s
        }
    } else {
        format!("{x:.5e}")
    }
}

impl Value {
    fn human(&self) -> String {
        match self {
            Value::Num(x) => human_number(*x),
            Value::Int(i) => i.to_string(),
            Value::Text(s) => s.clone(),
            Value::Missing => "-".to_string(),
        }
    }

    fn csv(&self) -> String {
        match self {
            Value::Num(x) => format!("{}", x + 0.0), // + 0.0 turns -0 into 0
            Value::Int(i) => i.to_string(),
            Value::Text(s) => csv_quote(s),
            Value::Missing => String::new(),
        }
    }

    fn json(&self) -> serde_json::Value {
        match self {
            Value::Num(x) => serde_json::Number::from_f64(x + 0.0)
                .map_or(serde_json::Value::Null, serde_json::Value::Number),
            Value::Int(i) => serde_json::Value::from(*i),
            Value::Text(s) => serde_json::Value::String(s.clone()),
            Value::Missing => serde_json::Value::Null,
        }
    }

    fn is_text(&self) -> bool {
        matches!(self, Value::Text(_))
    }
}

fn csv_quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A table of results: named columns, rows of values, an optional title and notes
/// (shown only in the aligned text format).
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Title printed above the aligned table.
    pub title: Option<String>,
    /// Column names (also the CSV header and the JSON keys).
    pub columns: Vec<String>,
    /// Rows, each with one value per column.
    pub rows: Vec<Vec<Value>>,
    /// Notes printed below the aligned table (legend, sources).
    pub notes: Vec<String>,
    /// Number of leading columns that are inputs: in the aligned text format, an input
    /// column with the same value on every row (of two or more) is shown once above the
    /// table instead (`with d = 3, alpha = 0.9`). CSV and JSON always have every column.
    pub inputs: usize,
}

impl Table {
    /// An empty table with the given column names.
    pub fn new<S: Into<String>>(columns: impl IntoIterator<Item = S>) -> Self {
        Table {
            title: None,
            columns: columns.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
            notes: Vec::new(),
            inputs: 0,
        }
    }

    /// Mark the first `n` columns as inputs (see [`Table::inputs`]).
    pub fn with_inputs(mut self, n: usize) -> Self {
        self.inputs = n;
        self
    }

    /// Set the title (aligned text format only).
    pub fn with_title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Add a note (aligned text format only).
    pub fn note(&mut self, note: impl Into<String>) {
        self.notes.push(note.into());
    }

    /// Append a row; it must have one value per column.
    pub fn push(&mut self, row: Vec<Value>) {
        debug_assert_eq!(row.len(), self.columns.len(), "row length != column count");
        self.rows.push(row);
    }

    /// Render in the given format (the result ends with a newline).
    pub fn render(&self, format: OutputFormat) -> String {
        match format {
            OutputFormat::Table => self.render_aligned(),
            OutputFormat::Csv => self.render_csv(),
            OutputFormat::Json => self.render_json(),
        }
    }

    fn render_aligned(&self) -> String {
        // input columns constant over all rows are shown once, above the table
        let constant = |j: usize| {
            j < self.inputs
                && self.rows.len() > 1
                && self.rows.iter().all(|r| r.get(j) == self.rows[0].get(j))
        };
        let shown: Vec<usize> = (0..self.columns.len()).filter(|&j| !constant(j)).collect();
        let fixed: Vec<String> = (0..self.columns.len())
            .filter(|&j| constant(j))
            .map(|j| format!("{} = {}", self.columns[j], self.rows[0][j].human()))
            .collect();
        let columns: Vec<&String> = shown.iter().map(|&j| &self.columns[j]).collect();
        let raw_rows: Vec<Vec<&Value>> = self
            .rows
            .iter()
            .map(|r| shown.iter().map(|&j| &r[j]).collect())
            .collect();
        let cells: Vec<Vec<String>> = raw_rows
            .iter()
            .map(|r| r.iter().map(|v| v.human()).collect())
            .collect();
        let widths: Vec<usize> = (0..columns.len())
            .map(|j| {
                cells
                    .iter()
                    .map(|r| r.get(j).map_or(0, |c| c.chars().count()))
                    .chain(std::iter::once(columns[j].chars().count()))
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        if let Some(t) = &self.title {
            let _ = writeln!(out, "{t}");
        }
        if !fixed.is_empty() {
            let _ = writeln!(out, "with {}", fixed.join(", "));
        }
        let header: Vec<String> = columns
            .iter()
            .zip(&widths)
            .map(|(c, &w)| format!("{c:>w$}"))
            .collect();
        let _ = writeln!(out, "{}", header.join("  ").trim_end());
        let rule: Vec<String> = widths.iter().map(|&w| "-".repeat(w)).collect();
        let _ = writeln!(out, "{}", rule.join("  "));
        for (row, raw) in cells.iter().zip(&raw_rows) {
            let line: Vec<String> = row
                .iter()
                .zip(&widths)
                .zip(raw)
                .map(|((c, &w), v)| {
                    if v.is_text() {
                        format!("{c:<w$}")
                    } else {
                        format!("{c:>w$}")
                    }
                })
                .collect();
            let _ = writeln!(out, "{}", line.join("  ").trim_end());
        }
        for n in &self.notes {
            let _ = writeln!(out, "{n}");
        }
        out
    }

    fn render_csv(&self) -> String {
        let mut out = String::new();
        let header: Vec<String> = self.columns.iter().map(|c| csv_quote(c)).collect();
        let _ = writeln!(out, "{}", header.join(","));
        for row in &self.rows {
            let line: Vec<String> = row.iter().map(Value::csv).collect();
            let _ = writeln!(out, "{}", line.join(","));
        }
        out
    }

    /// JSON array, one object per line, keys in column order.
    fn render_json(&self) -> String {
        let mut out = String::from("[");
        for (i, row) in self.rows.iter().enumerate() {
            out.push_str(if i == 0 { "\n  {" } else { ",\n  {" });
            for (j, (c, v)) in self.columns.iter().zip(row).enumerate() {
                if j > 0 {
                    out.push_str(", ");
                }
                let key = serde_json::to_string(c).unwrap_or_else(|_| "\"?\"".to_string());
                let val = serde_json::to_string(&v.json()).unwrap_or_else(|_| "null".into());
                let _ = write!(out, "{key}: {val}");
            }
            out.push('}');
        }
        out.push_str(if self.rows.is_empty() { "]\n" } else { "\n]\n" });
        out
    }
}

/// Check that the Cartesian product of lists of these lengths has at most [`MAX_POINTS`]
/// points.
pub fn check_product_size(lengths: &[usize]) -> Result<usize, ParamError> {
    let mut n: usize = 1;
    for &l in lengths {
        n = n.saturating_mul(l);
    }
    if n > MAX_POINTS {
        Err(ParamError(format!(
            "too many parameter points: the lists give {n} combinations; at most {MAX_POINTS} \
             are allowed"
        )))
    } else {
        Ok(n)
    }
}

/// The Cartesian product of lists, in row-major order (the last list varies fastest).
pub fn cartesian<T: Clone>(lists: &[Vec<T>]) -> Vec<Vec<T>> {
    let mut out: Vec<Vec<T>> = vec![Vec::new()];
    for list in lists {
        let mut next = Vec::with_capacity(out.len() * list.len());
        for prefix in &out {
            for x in list {
                let mut p = prefix.clone();
                p.push(x.clone());
                next.push(p);
            }
        }
        out = next;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_lists() {
        assert_eq!(parse_list("mu", "2", Domain::Positive).unwrap(), vec![2.0]);
        assert_eq!(
            parse_list("mu", "1/8", Domain::Positive).unwrap(),
            vec![0.125]
        );
        assert_eq!(
            parse_list("mu", "1,2,4", Domain::Positive).unwrap(),
            vec![1.0, 2.0, 4.0]
        );
        let v = parse_list("alpha", "0.5:1:6", Domain::Restitution).unwrap();
        assert_eq!(v.len(), 6);
        assert!((v[1] - 0.6).abs() < 1e-15 && v[5] == 1.0);
        let v = parse_list("mu", "0.125:8:log:7", Domain::Positive).unwrap();
        assert_eq!(v, vec![0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0]);
        let v = parse_list("alpha", "0.5:1:6", Domain::Restitution).unwrap();
        assert_eq!(v, vec![0.5, 0.6, 0.7, 0.8, 0.9, 1.0]);
        assert_eq!(
            parse_list("mu", "3:3:1", Domain::Positive).unwrap(),
            vec![3.0]
        );
    }

    #[test]
    fn bad_lists_name_the_parameter() {
        let e = parse_list("alpha", "1.2", Domain::Restitution)
            .unwrap_err()
            .0;
        assert!(e.contains("alpha = 1.2") && e.contains("(0, 1]"), "{e}");
        let e = parse_list("mu", "8:1:5", Domain::Positive).unwrap_err().0;
        assert!(e.contains("--mu") && e.contains("reversed"), "{e}");
        let e = parse_list("mu", "1:8:0", Domain::Positive).unwrap_err().0;
        assert!(e.contains("empty"), "{e}");
        let e = parse_list("mu", "1:8", Domain::Positive).unwrap_err().0;
        assert!(e.contains("a:b:n"), "{e}");
        let e = parse_list("mu", "abc", Domain::Positive).unwrap_err().0;
        assert!(e.contains("'abc' is not a number"), "{e}");
        let e = parse_list("mu", "-1:2:log:3", Domain::Positive)
            .unwrap_err()
            .0;
        assert!(e.contains("log"), "{e}");
        let e = parse_list("omega", "nan", Domain::Positive).unwrap_err().0;
        assert!(e.contains("omega = NaN"), "{e}");
        let e = parse_list("mu", "1:2:100000000000", Domain::Positive)
            .unwrap_err()
            .0;
        assert!(e.contains("at most"), "{e}");
        assert!(check_product_size(&[1000, 1000, 2]).is_err());
        let e = parse_dims("4").unwrap_err().0;
        assert!(e.contains("dim = 4") && e.contains("2 (disks) or 3"), "{e}");
    }

    #[test]
    fn numbers_for_humans() {
        assert_eq!(human_number(1.0), "1");
        assert_eq!(human_number(0.125), "0.125");
        assert_eq!(human_number(1.0 / 3.0), "0.333333");
        assert_eq!(human_number(-12.3456789), "-12.3457");
        assert_eq!(human_number(1.5e-7), "1.50000e-7");
    }

    #[test]
    fn renders_three_formats() {
        let mut t = Table::new(["mu", "chi_I", "case"]);
        t.push(vec![0.5.into(), 0.9.into(), "I".into()]);
        t.push(vec![2.0.into(), Value::Missing, "I".into()]);
        let csv = t.render(OutputFormat::Csv);
        assert_eq!(csv, "mu,chi_I,case\n0.5,0.9,I\n2,,I\n");
        let json: serde_json::Value = serde_json::from_str(&t.render(OutputFormat::Json)).unwrap();
        assert_eq!(json[0]["chi_I"], 0.9);
        assert!(json[1]["chi_I"].is_null());
        let txt = t.render(OutputFormat::Table);
        assert!(txt.lines().count() == 4, "{txt}");
    }

    #[test]
    fn constant_inputs_move_above_the_table() {
        let mut t = Table::new(["d", "mu", "chi"]).with_inputs(2);
        t.push(vec![3u32.into(), 0.5.into(), 0.9.into()]);
        t.push(vec![3u32.into(), 2.0.into(), 1.1.into()]);
        let txt = t.render(OutputFormat::Table);
        assert!(txt.starts_with("with d = 3\n"), "{txt}");
        assert!(
            txt.lines().nth(1).unwrap().trim_start().starts_with("mu"),
            "{txt}"
        );
        assert!(t.render(OutputFormat::Csv).starts_with("d,mu,chi"));
    }

    #[test]
    fn product_order() {
        let p = cartesian(&[vec![1, 2], vec![3, 4, 5]]);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], vec![1, 3]);
        assert_eq!(p[1], vec![1, 4]);
    }
}
