//! `gravity(q)` and `coriolis_matrix(q, qd)` from their harmonic forms: the functions a
//! gravity-compensation or passivity-based controller calls next to `M` and `H`.

use proc_macro2::TokenStream;
use quote::quote;

use super::functions::{body, eliminate_dead, Wanted};
use super::harmonic_fns::{arg_names, destructure, entry, Variant};
use super::ir::{Float, Ops};
use super::literals::usize_lit;
use crate::harmonic::HarmonicForm;

impl Variant<'_> {
    /// `gravity(q [, p]) -> [f; n]` from one form per joint.
    pub(super) fn gravity(
        &self,
        forms: &[HarmonicForm],
        float: Float,
        doc: &str,
    ) -> (TokenStream, Ops) {
        let (outs, stmts, ops, live) = self.outputs(forms, float);
        let f = float.ty();
        let nl = usize_lit(self.dof);
        let q = destructure("q", &arg_names("q", self.dof), &live);
        let (pa, pd) = self.params_arg(&live);
        let out = outs.iter().map(|h| entry(h, float));
        let doc = format!(" {doc}");
        let code = quote! {
            #[doc = #doc]
            #[inline]
            pub fn gravity(q: &[#f; #nl] #pa) -> [#f; #nl] {
                #q
                #pd
                #stmts
                [#(#out),*]
            }
        };
        (code, ops)
    }

    /// `coriolis_matrix(q, qd [, p]) -> [[f; n]; n]` from one form per entry, row-major.
    pub(super) fn coriolis(
        &self,
        forms: &[HarmonicForm],
        float: Float,
        doc: &str,
    ) -> (TokenStream, Ops) {
        let n = self.dof;
        let (outs, stmts, ops, live) = self.outputs(forms, float);
        let f = float.ty();
        let nl = usize_lit(n);
        let q = destructure("q", &arg_names("q", n), &live);
        let qd = destructure("qd", &arg_names("qd", n), &live);
        let (pa, pd) = self.params_arg(&live);
        let rows = (0..n).map(|i| {
            let cols = (0..n).map(|j| entry(&outs[i * n + j], float));
            quote!([#(#cols),*])
        });
        let doc = format!(" {doc}");
        let code = quote! {
            #[doc = #doc]
            #[inline]
            pub fn coriolis_matrix(q: &[#f; #nl], qd: &[#f; #nl] #pa) -> [[#f; #nl]; #nl] {
                #q
                #qd
                #pd
                #stmts
                [#(#rows),*]
            }
        };
        (code, ops)
    }

    /// The statements computing `forms`, their output names and the inputs they read.
    fn outputs(
        &self,
        forms: &[HarmonicForm],
        float: Float,
    ) -> (
        Vec<Option<String>>,
        TokenStream,
        Ops,
        std::collections::BTreeSet<String>,
    ) {
        let mut b = body(
            &self.base.model.chain,
            &self.params(),
            &Wanted {
                m: None,
                h: Some(forms),
            },
        );
        let outputs: Vec<String> = b.h_names.iter().flatten().cloned().collect();
        let live = eliminate_dead(&mut b.block, &outputs);
        (b.h_names, b.block.tokens(float), b.block.ops(), live)
    }
}
