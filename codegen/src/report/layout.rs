//! The paper's layout of component-wise numbers: `M` as a lower triangle, `H` as a column.

/// Lower-triangular rows (row i has i + 1 entries), right-aligned in columns.
pub fn triangle(rows: &[Vec<String>]) -> Vec<String> {
    let width = rows
        .iter()
        .flatten()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(1);
    rows.iter()
        .map(|row| {
            row.iter()
                .map(|s| format!("{s:>width$}"))
                .collect::<Vec<_>>()
                .join("  ")
        })
        .collect()
}

/// Two triangles side by side, `before ⇒ after` on the middle row.
pub fn side_by_side(left: &[String], right: &[String], arrow: &str) -> Vec<String> {
    let lw = left.iter().map(|s| s.chars().count()).max().unwrap_or(0);
    let mid = left.len() / 2;
    left.iter()
        .zip(right)
        .enumerate()
        .map(|(i, (l, r))| {
            let a = if i == mid {
                arrow
            } else {
                &" ".repeat(arrow.chars().count())
            };
            let a = a.to_string();
            format!("{l:<lw$}  {a}  {r}")
        })
        .collect()
}

/// `v` split into lower-triangle rows.
pub fn rows_of<T: Clone>(lower: &[T], n: usize) -> Vec<Vec<T>> {
    (0..n)
        .map(|i| {
            let start = crate::triangle::packed_index(i, 0);
            lower[start..start + i + 1].to_vec()
        })
        .collect()
}

/// A short human rendering of a number (4 significant digits).
pub fn short(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else if x.abs() >= 1e5 || x.abs() < 1e-3 {
        format!("{x:.3e}")
    } else {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    }
}
