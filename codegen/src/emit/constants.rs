//! The constants table of a generated module: parameter values, geometric lengths and the
//! constants combined from them, each written once and referred to by name in the bodies.
//!
//! Why: a reviewer diffs the generated code after changing a robot file. With the values
//! written into the bodies, a new tool mass rewrites thousands of lines; with names, it
//! rewrites the few table lines of the parameters that changed, as long as the simplification
//! keeps and drops the same things. The compiler folds named constants (`const` items are
//! evaluated at compile time, in the same IEEE operations the generator used for the values
//! it reasons with), so the names cost nothing at run time.
//!
//! While a module is emitted, the pieces of the emitter ([`crate::emit::graph`], the harmonic
//! bodies, friction) register what they reference here and write a placeholder identifier
//! (`__K7`) in their tokens; [`finish`] merges the combinations equal up to rounding
//! ([`MERGE_ULPS`]), and [`Table::scope`] numbers, for one file, the combinations that file
//! reads in order of first appearance in its text, which is a function of the structure of
//! that file's computation only. A value is never part of a name or of the order, and no file
//! reads another's numbers, so a change in one file renames nothing in another.
//!
//! The registry is per thread and active between [`Collect::start`] and [`finish`]; outside
//! (unit tests lowering a graph on its own) [`symbol`] returns `None` and the callers write
//! the value as a literal.

use std::cell::RefCell;
use std::collections::{BTreeSet, HashMap};

/// A registered constant.
#[derive(Debug, Clone)]
struct Entry {
    /// `Some` for a named input value (a parameter, a length), `None` for a combination.
    leaf: Option<String>,
    /// The combination in Rust syntax over other entries' placeholders and literals.
    definition: String,
    value: f64,
}

#[derive(Debug, Default)]
struct Registry {
    entries: Vec<Entry>,
    by_key: HashMap<String, usize>,
}

thread_local! {
    static ACTIVE: RefCell<Option<Registry>> = const { RefCell::new(None) };
}

/// The placeholder of entry `k` in emitted tokens.
fn placeholder(k: usize) -> String {
    format!("__K{k}")
}

/// Starts collecting constants for one generated file; dropping it without [`finish`] (an
/// early return) discards them.
pub struct Collect(());

impl Collect {
    /// Starts a collection on this thread (replacing any unfinished one).
    pub fn start() -> Collect {
        ACTIVE.with(|a| *a.borrow_mut() = Some(Registry::default()));
        Collect(())
    }
}

impl Drop for Collect {
    fn drop(&mut self) {
        ACTIVE.with(|a| *a.borrow_mut() = None);
    }
}

fn register(key: String, entry: impl FnOnce() -> Entry) -> Option<String> {
    ACTIVE.with(|a| {
        let mut a = a.borrow_mut();
        let reg = a.as_mut()?;
        let k = match reg.by_key.get(&key) {
            Some(&k) => k,
            None => {
                reg.entries.push(entry());
                let k = reg.entries.len() - 1;
                reg.by_key.insert(key, k);
                k
            }
        };
        Some(placeholder(k))
    })
}

/// The placeholder of the named value `name` (a base parameter, a length), registered with
/// `value`; `None` when no table is being collected.
pub fn leaf(name: &str, value: f64) -> Option<String> {
    register(format!("leaf {name}"), || Entry {
        leaf: Some(name.to_string()),
        definition: String::new(),
        value,
    })
}

/// The placeholder of the combination `definition` (Rust syntax over placeholders and
/// literals, evaluated left to right exactly as the generator computed `value`).
pub fn combined(definition: String, value: f64) -> Option<String> {
    register(definition.clone(), || Entry {
        leaf: None,
        definition,
        value,
    })
}

/// Whether a table is being collected.
pub fn active() -> bool {
    ACTIVE.with(|a| a.borrow().is_some())
}

/// A literal in Rust syntax that reads back to `x` exactly (as a term of a definition).
pub fn literal(x: f64) -> String {
    let l = proc_macro2::Literal::f64_unsuffixed(x.abs());
    if x < 0.0 {
        format!("-{l}")
    } else {
        l.to_string()
    }
}

/// A coefficient is written as the shortest decimal within this many units in the last place
/// of the value the generator computed, so that combinations equal up to rounding are one
/// constant: the generator reaches `0.65 * MX3R` and `0.6500000000000001 * MX3R` along two
/// orders of rounding. Two ulps of a coefficient is the relative error of one rounding of the
/// product, which the bounds' rounding allowance (of order 1e-16 relative per operation)
/// covers. The choice depends on the coefficient alone, never on what else a module holds.
pub const MERGE_ULPS: u64 = 2;

/// Every constant registered while a module was emitted, near-twins merged.
#[derive(Debug, Clone)]
pub struct Table {
    entries: Vec<Entry>,
    /// Entry index → the entry that stands for it (itself unless merged into an earlier twin).
    canonical: Vec<usize>,
}

/// Ends the collection, writes each coefficient as its shortest decimal within
/// [`MERGE_ULPS`] and merges the combinations that are then the same.
pub fn finish(collect: Collect) -> Table {
    let reg = ACTIVE.with(|a| a.borrow_mut().take()).unwrap_or_default();
    drop(collect);
    let mut table = Table {
        canonical: (0..reg.entries.len()).collect(),
        entries: reg.entries,
    };
    // a definition reads only earlier entries, so one pass in registration order sees every
    // definition with its operands already merged
    let mut seen: HashMap<String, usize> = HashMap::new();
    for k in 0..table.entries.len() {
        if table.entries[k].leaf.is_some() {
            continue;
        }
        let def = shortest_coefficients(&table.canonical_text(&table.entries[k].definition));
        match seen.get(&def) {
            Some(&twin) => table.canonical[k] = twin,
            None => {
                seen.insert(def.clone(), k);
                table.entries[k].definition = def;
            }
        }
    }
    table
}

/// The shortest literal within [`MERGE_ULPS`] of `x` (`x` itself on a tie).
fn shortest_literal(x: f64) -> String {
    let bits = x.to_bits();
    let mut best = literal(x);
    for d in 1..=MERGE_ULPS {
        for b in [bits.checked_sub(d), bits.checked_add(d)]
            .into_iter()
            .flatten()
        {
            let y = f64::from_bits(b);
            if y.is_finite() && y.is_sign_negative() == x.is_sign_negative() {
                let l = literal(y);
                if l.len() < best.len() {
                    best = l;
                }
            }
        }
    }
    best
}

/// `def` with each numeric literal written by [`shortest_literal`] (names and placeholders,
/// which hold digits too, left as they are).
fn shortest_coefficients(def: &str) -> String {
    let mut out = String::with_capacity(def.len());
    let chars: Vec<char> = def.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let starts_word = i == 0 || !(chars[i - 1].is_ascii_alphanumeric() || chars[i - 1] == '_');
        if c.is_ascii_digit() && starts_word {
            let mut j = i;
            while j < chars.len()
                && (chars[j].is_ascii_digit()
                    || matches!(chars[j], '.' | 'e' | 'E')
                    || (matches!(chars[j], '-' | '+') && matches!(chars[j - 1], 'e' | 'E')))
            {
                j += 1;
            }
            let text: String = chars[i..j].iter().collect();
            match text.parse::<f64>() {
                Ok(x) => out.push_str(&shortest_literal(x)),
                Err(_) => out.push_str(&text),
            }
            i = j;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// The placeholders of `text`, in order of appearance: where each starts and ends, and its
/// entry index.
fn scan(text: &str) -> Vec<(usize, usize, Option<usize>)> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let mut at = 0;
    while let Some(p) = text[at..].find("__K") {
        let start = at + p + 3;
        let end = start
            + bytes[start..]
                .iter()
                .take_while(|b| b.is_ascii_digit())
                .count();
        out.push((at + p, end, text[start..end].parse().ok()));
        at = end;
    }
    out
}

/// `text` with each placeholder replaced by `name(entry)` (left as it is for `None`).
fn substitute(text: &str, mut name: impl FnMut(usize) -> Option<String>) -> String {
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for (start, end, k) in scan(text) {
        out.push_str(&text[at..start]);
        match k.and_then(&mut name) {
            Some(n) => out.push_str(&n),
            None => out.push_str(&text[start..end]),
        }
        at = end;
    }
    out.push_str(&text[at..]);
    out
}

/// A combined constant of one file: its name, its definition and its doc line.
#[derive(Debug, Clone, PartialEq)]
pub struct Definition {
    /// `K1`, `K2`, …
    pub name: String,
    /// In Rust syntax over the file's names.
    pub definition: String,
    /// The definition over named values only (combinations expanded), `·` for products.
    pub doc: String,
}

/// The names of one file: its combinations numbered `K1, K2, …` in order of first appearance
/// in the file's text (then in the definitions of those), independently of every other file,
/// so that a change in one file's computation renames nothing in another.
#[derive(Debug, Clone)]
pub struct Scope<'a> {
    table: &'a Table,
    /// Canonical entry index → its number in this file.
    numbers: HashMap<usize, usize>,
    /// Canonical combinations in number order.
    order: Vec<usize>,
    /// Leaves the file reads, directly or through its combinations, in registration order.
    leaves: Vec<usize>,
    /// Entries the file's text reads directly (not through a definition).
    direct: BTreeSet<usize>,
}

impl Table {
    fn canonical_text(&self, text: &str) -> String {
        substitute(text, |k| Some(placeholder(self.canonical[k])))
    }

    /// The names of the file whose texts (placeholders unresolved) are `texts`.
    pub fn scope(&self, texts: &[&str]) -> Scope<'_> {
        let mut scope = Scope {
            table: self,
            numbers: HashMap::new(),
            order: Vec::new(),
            leaves: Vec::new(),
            direct: BTreeSet::new(),
        };
        let mut leaves = BTreeSet::new();
        let mut visit = |k: usize, scope: &mut Scope| {
            let k = self.canonical[k];
            if self.entries[k].leaf.is_some() {
                leaves.insert(k);
            } else if !scope.numbers.contains_key(&k) {
                scope.order.push(k);
                scope.numbers.insert(k, scope.order.len());
            }
        };
        for text in texts {
            for (_, _, k) in scan(text) {
                if let Some(k) = k {
                    scope.direct.insert(self.canonical[k]);
                    visit(k, &mut scope);
                }
            }
        }
        // combinations that only other combinations read
        let mut i = 0;
        while i < scope.order.len() {
            let def = &self.entries[scope.order[i]].definition;
            for (_, _, k) in scan(def) {
                if let Some(k) = k {
                    visit(k, &mut scope);
                }
            }
            i += 1;
        }
        scope.leaves = leaves.into_iter().collect();
        scope
    }

    /// The leaves registered, `(name, value)`, in registration order.
    pub fn leaves(&self) -> Vec<(String, f64)> {
        self.entries
            .iter()
            .filter_map(|e| Some((e.leaf.clone()?, e.value)))
            .collect()
    }

    /// Entry `k` over leaves only, `·` for products, sums read inside a product
    /// parenthesised; `None` when that is longer than [`DOC_EXPANSION_LIMIT`].
    fn expanded(&self, k: usize, inside_product: bool) -> Option<String> {
        let e = &self.entries[k];
        if let Some(name) = &e.leaf {
            return Some(name.clone());
        }
        let text = e.definition.replace(" * ", " · ");
        let is_product = text.contains('·');
        let mut too_long = false;
        let body = substitute(&text, |j| {
            let operand = self.expanded(self.canonical[j], is_product);
            too_long |= operand.is_none();
            operand
        });
        let is_sum = text.contains(" + ") || text.contains(" - ");
        let body = if is_sum && inside_product {
            format!("({body})")
        } else {
            body
        };
        (!too_long && body.len() <= DOC_EXPANSION_LIMIT).then_some(body)
    }
}

/// A doc line expands a combination down to named values up to this many characters; a
/// longer one gives its definition, with the names of the file's other combinations.
const DOC_EXPANSION_LIMIT: usize = 100;

impl Scope<'_> {
    fn name(&self, k: usize) -> Option<String> {
        let k = self.table.canonical[k];
        match &self.table.entries[k].leaf {
            Some(name) => Some(name.clone()),
            None => self.numbers.get(&k).map(|n| format!("K{n}")),
        }
    }

    /// `text` with every placeholder replaced by its name in this file.
    pub fn resolve(&self, text: &str) -> String {
        substitute(text, |k| self.name(k))
    }

    /// The file's combinations in number order.
    pub fn definitions(&self) -> Vec<Definition> {
        self.order
            .iter()
            .map(|&k| Definition {
                name: format!("K{}", self.numbers[&k]),
                definition: self.resolve(&self.table.entries[k].definition),
                doc: self.table.expanded(k, false).unwrap_or_else(|| {
                    self.resolve(&self.table.entries[k].definition)
                        .replace(" * ", " · ")
                }),
            })
            .collect()
    }

    /// The leaves the file reads, directly or through its combinations, in registration
    /// order: what it imports from the constants table.
    #[cfg(test)]
    pub fn leaves(&self) -> Vec<String> {
        self.leaves
            .iter()
            .filter_map(|&k| self.table.entries[k].leaf.clone())
            .collect()
    }

    /// The names the file's text reads directly, leaves (registration order) then
    /// combinations (number order): what an `f32` module declares in single precision.
    pub fn read_directly(&self) -> Vec<String> {
        let leaves = self.leaves.iter().filter(|k| self.direct.contains(k));
        let combined = self.order.iter().filter(|k| self.direct.contains(k));
        leaves
            .chain(combined)
            .filter_map(|&k| self.name(k))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_file_numbers_its_own_combinations_and_definitions_resolve() {
        let c = Collect::start();
        let m6 = leaf("M6", 5.0).unwrap();
        let l5 = leaf("L5", 0.235).unwrap();
        let a = combined(format!("{m6} * {l5}"), 5.0 * 0.235).unwrap();
        let b = combined(format!("{a} + {m6}"), 5.0 * 0.235 + 5.0).unwrap();
        let other = combined(format!("2.0 * {l5}"), 0.47).unwrap();
        // the same definition is one entry
        assert_eq!(combined(format!("{m6} * {l5}"), 1.175), Some(a.clone()));
        // b appears first in the text, a only inside b's definition
        let text = format!("let x = {b} * q1; let y = {m6} * q2;");
        let second = format!("let z = {other} * {a};");
        let t = finish(c);
        let scope = t.scope(&[&text]);
        assert_eq!(scope.resolve(&text), "let x = K1 * q1; let y = M6 * q2;");
        assert_eq!(
            scope.definitions(),
            vec![
                Definition {
                    name: "K1".into(),
                    definition: "K2 + M6".into(),
                    doc: "M6 · L5 + M6".into()
                },
                Definition {
                    name: "K2".into(),
                    definition: "M6 * L5".into(),
                    doc: "M6 · L5".into()
                },
            ]
        );
        assert_eq!(
            scope.read_directly(),
            vec!["M6".to_string(), "K1".to_string()]
        );
        assert_eq!(scope.leaves(), vec!["M6".to_string(), "L5".to_string()]);
        // another file's numbers start again at 1, whatever the first file holds
        let scope = t.scope(&[&second]);
        assert_eq!(scope.resolve(&second), "let z = K1 * K2;");
        assert_eq!(scope.leaves(), vec!["M6".to_string(), "L5".to_string()]);
        assert!(!active());
    }

    #[test]
    fn combinations_equal_up_to_rounding_are_one_constant() {
        let c = Collect::start();
        let mx = leaf("MX3R", 2.0).unwrap();
        let my = leaf("MY3R", 3.0).unwrap();
        // 0.65 and the double after it, as two orders of rounding reach it
        let near: f64 = 0.65;
        let other = f64::from_bits(near.to_bits() + 1);
        assert_eq!(literal(other), "0.6500000000000001");
        let b = combined(format!("{} * {mx}", literal(other)), other * 2.0).unwrap();
        let a = combined(format!("{} * {mx}", literal(near)), near * 2.0).unwrap();
        // a coefficient farther than MERGE_ULPS, another operand: other constants
        let far = f64::from_bits(near.to_bits() + MERGE_ULPS + 1);
        let c3 = combined(format!("{} * {mx}", literal(far)), far * 2.0).unwrap();
        let d = combined(format!("{} * {my}", literal(other)), other * 3.0).unwrap();
        // what reads the twins is merged too
        let ua = combined(format!("{a} + {my}"), 0.0).unwrap();
        let ub = combined(format!("{b} + {my}"), 0.0).unwrap();
        let text = format!("{b} {a} {c3} {d} {ua} {ub}");
        let t = finish(c);
        let scope = t.scope(&[&text]);
        assert_eq!(scope.resolve(&text), "K1 K1 K2 K3 K4 K4");
        let defs: Vec<String> = scope
            .definitions()
            .into_iter()
            .map(|d| format!("{} = {}", d.name, d.definition))
            .collect();
        // the shortest decimal within MERGE_ULPS, whichever came first
        assert_eq!(
            defs,
            [
                "K1 = 0.65 * MX3R".to_string(),
                format!("K2 = {} * MX3R", literal(far)),
                "K3 = 0.65 * MY3R".to_string(),
                "K4 = K1 + MY3R".to_string(),
            ]
        );
        // the choice does not depend on the twin being registered
        let c = Collect::start();
        let mx = leaf("MX3R", 2.0).unwrap();
        let alone = combined(format!("{} * {mx}", literal(other)), other * 2.0).unwrap();
        let t = finish(c);
        let scope = t.scope(&[&alone]);
        assert_eq!(scope.definitions()[0].definition, "0.65 * MX3R");
    }

    #[test]
    fn only_literals_are_rewritten() {
        assert_eq!(
            shortest_coefficients("1.3000000000000003 * __K12 + 1e-7 * X2 - 2.5e-3 * __K3"),
            "1.3 * __K12 + 0.0000001 * X2 - 0.0025 * __K3"
        );
    }

    #[test]
    fn nothing_is_registered_outside_a_collection() {
        assert_eq!(leaf("M6", 1.0), None);
    }
}
