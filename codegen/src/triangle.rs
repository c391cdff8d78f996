//! The lower triangle of a symmetric matrix (the mass matrix) stored row by row, `M11, M21,
//! M22, M31, …`: the layout of every packed `M` in the crate (components, bounds, rounding).

/// The position of `M_ij` (either order, 0-based) in the packed lower triangle.
pub fn packed_index(i: usize, j: usize) -> usize {
    let (i, j) = (i.max(j), i.min(j));
    i * (i + 1) / 2 + j
}

/// The entry `(i, j)`, `i ≥ j`, at position `k` of the packed lower triangle.
pub fn packed_entry(k: usize) -> (usize, usize) {
    let mut i = 0;
    while (i + 1) * (i + 2) / 2 <= k {
        i += 1;
    }
    (i, k - i * (i + 1) / 2)
}

/// The full `n × n` matrix, row by row, from its packed lower triangle (mirrored above the
/// diagonal).
pub fn unpacked<T: Copy>(lower: &[T], n: usize) -> Vec<T> {
    (0..n * n)
        .map(|k| lower[packed_index(k / n, k % n)])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_and_entry_are_inverse_row_by_row() {
        let mut k = 0;
        for i in 0..9 {
            for j in 0..=i {
                assert_eq!(packed_index(i, j), k);
                assert_eq!(packed_index(j, i), k);
                assert_eq!(packed_entry(k), (i, j));
                k += 1;
            }
        }
        let lower = [1, 2, 3, 4, 5, 6];
        assert_eq!(unpacked(&lower, 3), [1, 2, 4, 2, 3, 5, 4, 5, 6]);
    }
}
