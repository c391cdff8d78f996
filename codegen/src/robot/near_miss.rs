//! Near misses of a known name: what a user most likely meant by a name the reader does not
//! know (`<orgin>`, `lowr`, a joint name with the wrong case), so that a typo is an error
//! that names the fix while an unrelated name is not mistaken for one.

/// The largest number of edits (insertions, deletions, substitutions, transpositions of
/// neighbours) at which a name counts as a misspelling of a known one.
pub(crate) const MAX_EDITS: usize = 2;

/// The known name `name` is a near miss of, if any: the one with the fewest edits, compared
/// ignoring case, when that is a case difference only, or at most [`MAX_EDITS`] edits and
/// fewer than the shorter name's length (two letters of a three-letter name changed are a
/// different name, not a typo). Ties go to the first in `known`.
pub(crate) fn nearest<'a>(name: &str, known: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = name.to_lowercase();
    let mut best: Option<(usize, &'a str)> = None;
    for k in known {
        if k == name {
            continue;
        }
        let d = edits(&lower, &k.to_lowercase());
        let shorter = lower.chars().count().min(k.chars().count());
        let near = d == 0 || (d <= MAX_EDITS && d < shorter);
        if near && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, k));
        }
    }
    best.map(|(_, k)| k)
}

/// The optimal-string-alignment distance of `a` and `b` (Levenshtein's edits plus the
/// transposition of two neighbouring characters), in characters.
pub(crate) fn edits(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // three rows of the dynamic programme: i - 2, i - 1, i
    let mut before: Vec<usize> = vec![0; b.len() + 1];
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    let mut current: Vec<usize> = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        current[0] = i;
        for j in 1..=b.len() {
            let substitution = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (previous[j] + 1)
                .min(current[j - 1] + 1)
                .min(previous[j - 1] + substitution);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(before[j - 2] + 1);
            }
            current[j] = d;
        }
        std::mem::swap(&mut before, &mut previous);
        std::mem::swap(&mut previous, &mut current);
    }
    previous[b.len()]
}

#[cfg(test)]
mod tests {
    use super::{edits, nearest};

    /// The distance by its definition: the fewest edits found by breadth-first search over
    /// every string one edit away, for short words.
    fn edits_by_search(a: &str, b: &str) -> usize {
        let alphabet: Vec<char> = a.chars().chain(b.chars()).collect();
        let mut frontier = vec![a.to_string()];
        let mut seen = std::collections::BTreeSet::from([a.to_string()]);
        for d in 0.. {
            if frontier.iter().any(|s| s == b) {
                return d;
            }
            let mut next = Vec::new();
            for s in &frontier {
                let c: Vec<char> = s.chars().collect();
                let mut out: Vec<Vec<char>> = Vec::new();
                for i in 0..=c.len() {
                    for &x in &alphabet {
                        let mut t = c.clone();
                        t.insert(i, x);
                        out.push(t);
                    }
                }
                for i in 0..c.len() {
                    let mut t = c.clone();
                    t.remove(i);
                    out.push(t);
                    for &x in &alphabet {
                        let mut t = c.clone();
                        t[i] = x;
                        out.push(t);
                    }
                    if i + 1 < c.len() {
                        let mut t = c.clone();
                        t.swap(i, i + 1);
                        out.push(t);
                    }
                }
                for t in out {
                    let t: String = t.into_iter().collect();
                    if seen.insert(t.clone()) {
                        next.push(t);
                    }
                }
            }
            frontier = next;
        }
        unreachable!()
    }

    #[test]
    fn distance_agrees_with_search_for_single_and_double_edits() {
        // OSA equals the true restricted distance for these (no edit of a transposed pair)
        for (a, b) in [
            ("orgin", "origin"),
            ("lowr", "lower"),
            ("uppper", "upper"),
            ("dampnig", "damping"),
            ("xzy", "xyz"),
            ("mass", "mass"),
            ("frction", "friction"),
            ("effort", "command_effort"),
            ("rpy", "xyz"),
        ] {
            if b.len() - a.len().min(b.len()) <= 3 {
                assert_eq!(edits(a, b), edits_by_search(a, b), "{a} {b}");
            }
        }
        assert_eq!(edits("effort", "command_effort"), 8);
    }

    #[test]
    fn near_misses_and_unrelated_names() {
        let known = ["origin", "parent", "child", "axis", "limit", "dynamics"];
        assert_eq!(nearest("orgin", known), Some("origin"));
        assert_eq!(nearest("Origin", known), Some("origin"));
        assert_eq!(nearest("oirgin", known), Some("origin"));
        assert_eq!(nearest("dynamcis", known), Some("dynamics"));
        assert_eq!(nearest("limits", known), Some("limit"));
        assert_eq!(nearest("command_effort", known), None);
        assert_eq!(nearest("origin", ["inertial", "visual", "collision"]), None);
        // two of three letters changed: a different word
        assert_eq!(nearest("ab", ["xyz"]), None);
        assert_eq!(nearest("rpy", ["xyz"]), None);
    }
}
