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
//! (`__K7`) in their tokens; [`finish`] then numbers the combined constants in order of first
//! appearance in the module's text, which is a function of the structure of the computation
//! only, and renders the table. A value is never part of a name or of the order.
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

/// The table's names, found in the module texts.
#[derive(Debug, Clone)]
pub struct Table {
    entries: Vec<Entry>,
    /// Entry index → its name in the generated code.
    names: Vec<Option<String>>,
    /// Combined constants in order of their numbers.
    combined_order: Vec<usize>,
}

/// Ends the collection: numbers the combined constants by first appearance in `texts` (in
/// that order), then in the definitions of those, and returns the table.
pub fn finish(collect: Collect, texts: &[&str]) -> Table {
    let reg = ACTIVE.with(|a| a.borrow_mut().take()).unwrap_or_default();
    drop(collect);
    let mut table = Table {
        names: vec![None; reg.entries.len()],
        entries: reg.entries,
        combined_order: Vec::new(),
    };
    for (k, e) in table.entries.iter().enumerate() {
        if let Some(name) = &e.leaf {
            table.names[k] = Some(name.clone());
        }
    }
    let mut pending: Vec<usize> = Vec::new();
    for text in texts {
        for k in placeholders_in(text) {
            table.number(k, &mut pending);
        }
    }
    // combinations that only other combinations read
    let mut i = 0;
    while i < pending.len() {
        let def = table.entries[pending[i]].definition.clone();
        for k in placeholders_in(&def) {
            table.number(k, &mut pending);
        }
        i += 1;
    }
    table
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

/// The entry indices of the placeholders in `text`, in order of appearance.
fn placeholders_in(text: &str) -> Vec<usize> {
    scan(text).into_iter().filter_map(|(_, _, k)| k).collect()
}

impl Table {
    fn number(&mut self, k: usize, pending: &mut Vec<usize>) {
        if self.names[k].is_none() {
            self.combined_order.push(k);
            self.names[k] = Some(format!("K{}", self.combined_order.len()));
            pending.push(k);
        }
    }

    /// `text` with every placeholder replaced by its name.
    pub fn resolve(&self, text: &str) -> String {
        let mut out = String::with_capacity(text.len());
        let mut at = 0;
        for (start, end, k) in scan(text) {
            out.push_str(&text[at..start]);
            match k.and_then(|k| self.names.get(k).cloned().flatten()) {
                Some(name) => out.push_str(&name),
                None => out.push_str(&text[start..end]),
            }
            at = end;
        }
        out.push_str(&text[at..]);
        out
    }

    /// The names `text` reads directly (it must still hold placeholders), leaves and
    /// combinations, in table order: what an `f32` module declares in single precision.
    pub fn used_in(&self, text: &str) -> Vec<String> {
        let mut used = vec![false; self.entries.len()];
        for k in placeholders_in(text) {
            used[k] = true;
        }
        self.order()
            .into_iter()
            .filter(|&k| used[k])
            .filter_map(|k| self.names[k].clone())
            .collect()
    }

    /// The combinations `text` reads (it must still hold placeholders), with every
    /// combination their definitions read, by entry index.
    pub fn combinations_in(&self, text: &str) -> BTreeSet<usize> {
        let mut set = BTreeSet::new();
        let mut todo: Vec<usize> = placeholders_in(text);
        while let Some(k) = todo.pop() {
            if self.entries[k].leaf.is_none() && set.insert(k) {
                todo.extend(placeholders_in(&self.entries[k].definition));
            }
        }
        set
    }

    /// Leaves in registration order, then the combinations by number.
    fn order(&self) -> Vec<usize> {
        let leaves = (0..self.entries.len()).filter(|&k| self.entries[k].leaf.is_some());
        leaves.chain(self.combined_order.iter().copied()).collect()
    }

    /// The combinations of `set`, `(name, definition with names)`, in number order.
    pub fn combinations(&self, set: &BTreeSet<usize>) -> Vec<(String, String)> {
        self.combined_order
            .iter()
            .filter(|k| set.contains(k))
            .filter_map(|&k| {
                let name = self.names[k].clone()?;
                Some((name, self.resolve(&self.entries[k].definition)))
            })
            .collect()
    }

    /// The leaves registered, `(name, value)`, in registration order.
    pub fn leaves(&self) -> Vec<(String, f64)> {
        self.entries
            .iter()
            .filter_map(|e| Some((e.leaf.clone()?, e.value)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_are_numbered_by_first_appearance_and_definitions_resolve() {
        let c = Collect::start();
        let m6 = leaf("M6", 5.0).unwrap();
        let l5 = leaf("L5", 0.235).unwrap();
        let a = combined(format!("{m6} * {l5}"), 5.0 * 0.235).unwrap();
        let b = combined(format!("{a} + {m6}"), 5.0 * 0.235 + 5.0).unwrap();
        // the same definition is one entry
        assert_eq!(combined(format!("{m6} * {l5}"), 1.175), Some(a.clone()));
        // b appears first in the text, a only inside b's definition
        let text = format!("let x = {b} * q1; let y = {m6} * q2;");
        let t = finish(c, &[&text]);
        assert_eq!(t.resolve(&text), "let x = K1 * q1; let y = M6 * q2;");
        let all = t.combinations_in(&text);
        assert_eq!(all.len(), 2);
        assert_eq!(
            t.combinations(&all),
            vec![
                ("K1".to_string(), "K2 + M6".to_string()),
                ("K2".to_string(), "M6 * L5".to_string())
            ]
        );
        assert_eq!(t.used_in(&text), vec!["M6".to_string(), "K1".to_string()]);
        assert!(!active());
    }

    #[test]
    fn nothing_is_registered_outside_a_collection() {
        assert_eq!(leaf("M6", 1.0), None);
    }
}
