//! Literals of the emitted code: sizes, bound arrays and box ranges.

use proc_macro2::TokenStream;
use quote::quote;

use super::ir::Float;

pub(super) fn usize_lit(n: usize) -> proc_macro2::Literal {
    proc_macro2::Literal::usize_unsuffixed(n)
}

pub(super) fn f64_array(v: &[f64]) -> TokenStream {
    let items = v.iter().map(|&x| Float::F64.lit_signed(x));
    quote!([#(#items),*])
}

pub(super) fn f64_matrix(rows: &[Vec<f64>]) -> TokenStream {
    let items = rows.iter().map(|r| f64_array(r));
    quote!([#(#items),*])
}

pub(super) fn ranges(rs: &[crate::robot::Range]) -> TokenStream {
    let items = rs.iter().map(|r| {
        let (a, b) = (Float::F64.lit_signed(r.lo), Float::F64.lit_signed(r.hi));
        quote!([#a, #b])
    });
    quote!([#(#items),*])
}

impl Float {
    pub(super) fn lit_signed(self, x: f64) -> TokenStream {
        if x < 0.0 {
            let l = self.lit(-x);
            quote!(-#l)
        } else {
            self.lit(x)
        }
    }
}
