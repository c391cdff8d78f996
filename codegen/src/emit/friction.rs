//! The friction of Eq. (1) in the emitted module: `friction(qd)` and `torque` as the
//! rigid-body torque plus it.

use proc_macro2::TokenStream;
use quote::quote;

use super::ir::{ident, Float};
use crate::interval::Interval;
use crate::params::{BaseModel, FrictionKind, FrictionParameter};
use crate::robot::StateBox;
use crate::simplify::Simplified;

/// The `p_<name>` local or the magnitude of a friction parameter, and whether it is
/// subtracted.
fn coefficient(p: &FrictionParameter, float: Float, runtime: bool) -> (bool, TokenStream) {
    if runtime {
        let local = ident(&format!("p_{}", p.name.to_lowercase()));
        (false, quote!(#local))
    } else if let Some(name) = super::constants::leaf(&p.name, p.value) {
        let name = ident(&name);
        (false, quote!(#name))
    } else {
        (p.value < 0.0, float.lit(p.value.abs()))
    }
}

/// `a ± b ± c`.
fn signed_sum(items: &[(bool, TokenStream)]) -> TokenStream {
    let mut out = TokenStream::new();
    for (k, (neg, t)) in items.iter().enumerate() {
        out.extend(match (k, neg) {
            (0, false) => quote!(#t),
            (0, true) => quote!(-#t),
            (_, false) => quote!(+ #t),
            (_, true) => quote!(- #t),
        });
    }
    out
}

/// `friction(qd [, p])`: the terms `kept` says (by index into `params`), per joint.
pub fn friction_fn(
    params: &[FrictionParameter],
    kept: &dyn Fn(usize) -> bool,
    dof: usize,
    float: Float,
    runtime: bool,
    doc: &str,
) -> TokenStream {
    let f = float.ty();
    let n = super::literals::usize_lit(dof);
    let (zero, one) = (float.lit(0.0), float.lit(1.0));
    let mut read = std::collections::BTreeSet::new();
    let mut uses_sign = false;
    let outs: Vec<TokenStream> = (0..dof)
        .map(|j| {
            let v = ident(&format!("qd{}", j + 1));
            let items: Vec<(bool, TokenStream)> = params
                .iter()
                .enumerate()
                .filter(|(k, p)| p.joint == j && kept(*k) && (runtime || p.value != 0.0))
                .map(|(_, p)| {
                    let (neg, c) = coefficient(p, float, runtime);
                    if runtime {
                        read.insert(p.name.to_lowercase());
                    }
                    let term = match p.kind {
                        FrictionKind::Viscous => quote!(#c * #v),
                        FrictionKind::Coulomb => {
                            uses_sign = true;
                            quote!(#c * sign(#v))
                        }
                        FrictionKind::Offset => c,
                    };
                    (neg, term)
                })
                .collect();
            if items.is_empty() {
                zero.clone()
            } else {
                signed_sum(&items)
            }
        })
        .collect();
    let names: Vec<TokenStream> = (1..=dof)
        .map(|j| {
            let v = ident(&format!("qd{j}"));
            quote!(#v)
        })
        .collect();
    let sign = if uses_sign {
        quote! {
            // sign(0) = 0 (and NaN gives 0): no Coulomb torque at rest
            #[inline(always)]
            fn sign(x: #f) -> #f {
                if x > #zero { #one } else if x < #zero { -#one } else { #zero }
            }
        }
    } else {
        quote!()
    };
    let (pa, pd) = if runtime {
        let fields = read.iter().map(|name| {
            let field = ident(name);
            let local = ident(&format!("p_{name}"));
            quote!(#field: #local)
        });
        (
            quote!(, p: &Params),
            quote!(let Params { #(#fields,)* .. } = *p;),
        )
    } else {
        (quote!(), quote!())
    };
    let doc = format!(" {doc}");
    quote! {
        #[doc = #doc]
        #[inline]
        #[allow(unused_variables)]
        pub fn friction(qd: &[#f; #n] #pa) -> [#f; #n] {
            #sign
            let [#(#names),*] = *qd;
            #pd
            [#(#outs),*]
        }
    }
}

/// `torque` = `rigid_body_torque` (the given function, renamed) `+ friction(qd)`.
pub fn with_friction(torque: &TokenStream, dof: usize, float: Float, runtime: bool) -> TokenStream {
    let mut item: syn::ItemFn = match syn::parse2(torque.clone()) {
        Ok(f) => f,
        // built by this crate as one function item
        Err(e) => unreachable!("the torque function does not parse: {e}"),
    };
    let doc_text = " `M q̈ + H`: the torque without friction (see `torque`).";
    item.attrs.retain(|a| !a.path().is_ident("doc"));
    item.attrs.insert(0, syn::parse_quote!(#[doc = #doc_text]));
    item.sig.ident = syn::Ident::new("rigid_body_torque", proc_macro2::Span::call_site());
    let f = float.ty();
    let n = super::literals::usize_lit(dof);
    let (pa, pc) = if runtime {
        (quote!(, p: &Params), quote!(, p))
    } else {
        (quote!(), quote!())
    };
    let sums = (0..dof).map(|i| {
        let i = proc_macro2::Literal::usize_unsuffixed(i);
        quote!(t[#i] + fr[#i])
    });
    let doc = torque_doc(torque);
    quote! {
        #item
        #(#doc)*
        #[inline]
        pub fn torque(q: &[#f; #n], qd: &[#f; #n], qdd: &[#f; #n] #pa) -> [#f; #n] {
            let t = rigid_body_torque(q, qd, qdd #pc);
            let fr = friction(qd #pc);
            [#(#sums),*]
        }
    }
}

/// The doc attributes of a function, extended by the friction it now includes.
fn torque_doc(torque: &TokenStream) -> Vec<syn::Attribute> {
    let item: Option<syn::ItemFn> = syn::parse2(torque.clone()).ok();
    let mut docs: Vec<syn::Attribute> = item
        .map(|f| {
            f.attrs
                .into_iter()
                .filter(|a| a.path().is_ident("doc"))
                .collect()
        })
        .unwrap_or_default();
    let extra = " Includes the joint friction `friction(qd)` (Eq. (1)'s `F_fr`).";
    docs.push(syn::parse_quote!(#[doc = #extra]));
    docs
}

/// The friction parameters a module keeps, and those it leaves out.
pub type FrictionSplit<'a> = (Vec<&'a FrictionParameter>, Vec<&'a FrictionParameter>);

/// The friction of one emission: its parameters and what the simplification kept.
pub struct Friction<'a> {
    base: &'a BaseModel,
    s: &'a Simplified,
    /// Per parameter (index into `base.friction`), whether its term was kept.
    kept: Vec<bool>,
}

impl<'a> Friction<'a> {
    pub fn new(base: &'a BaseModel, s: &'a Simplified) -> Friction<'a> {
        let mut kept = vec![true; base.friction.len()];
        for t in s.friction.iter().flat_map(|c| &c.terms) {
            kept[t.index] = t.kept;
        }
        Friction { base, s, kept }
    }

    /// The parameters a module's friction keeps and those it leaves out: the simplified
    /// friction's, or (`simplified` false) every term kept.
    pub fn split(&self, simplified: bool) -> FrictionSplit<'a> {
        let (mut kept, mut left_out) = (Vec::new(), Vec::new());
        let base: &'a BaseModel = self.base;
        for (p, &k) in base.friction.iter().zip(&self.kept) {
            if k || !simplified {
                kept.push(p);
            } else {
                left_out.push(p);
            }
        }
        (kept, left_out)
    }

    pub fn is_modelled(&self) -> bool {
        !self.base.friction.is_empty()
    }

    /// `torque` with friction, or unchanged for a robot without.
    pub fn wrap(
        &self,
        torque: &TokenStream,
        dof: usize,
        float: Float,
        runtime: bool,
    ) -> TokenStream {
        if self.is_modelled() {
            with_friction(torque, dof, float, runtime)
        } else {
            torque.clone()
        }
    }

    /// `friction(qd)`, of the simplified model (`simplified`) or the exact one.
    pub fn function(
        &self,
        dof: usize,
        float: Float,
        runtime: bool,
        simplified: bool,
    ) -> TokenStream {
        if !self.is_modelled() {
            return quote!();
        }
        let doc = match (simplified, float) {
            (false, _) => "The joint friction `F_fr(q̇) = FV q̇ + FS sign(q̇) + OFF` per joint, every term (`sign(0) = 0`).".to_string(),
            (true, Float::F64) => "The simplified joint friction `F_fr,s(q̇)`: the terms of `FV q̇ + FS sign(q̇) + OFF` the simplification kept (`sign(0) = 0`); `|F_fr,i − F_fr,s,i| ≤ FRICTION_ERROR_BOUND[i]` over the box.".to_string(),
            (true, Float::F32) => "`F_fr,s(q̇)` in single precision; `|F_fr,i − F_fr,s,i| ≤ FRICTION_ERROR_BOUND[i]` over the box, f32 rounding included.".to_string(),
        };
        let kept = |k: usize| !simplified || self.kept[k];
        friction_fn(&self.base.friction, &kept, dof, float, runtime, &doc)
    }

    /// The f64 bounds of the simplified friction (dropped terms).
    pub fn bounds(&self) -> Vec<f64> {
        self.s.friction.iter().map(|c| c.error_bound()).collect()
    }

    /// `max |FV q̇ + FS + OFF|` of joint `i`'s kept terms over the box.
    pub fn max(&self, i: usize, bx: &StateBox) -> f64 {
        let v = bx.velocity[i].lo.abs().max(bx.velocity[i].hi.abs());
        self.base
            .friction
            .iter()
            .zip(&self.kept)
            .filter(|(p, &k)| p.joint == i && k)
            .map(|(p, _)| match p.kind {
                FrictionKind::Viscous => p.value.abs() * v,
                _ => p.value.abs(),
            })
            .sum()
    }

    /// The f32 bounds: the simplification's and the rounding of `a q̇ + b sign(q̇) + c`
    /// (coefficients rounded to f32, two products, two sums: γ(5) of the magnitude).
    pub fn f32_bounds(&self, bx: &StateBox) -> Vec<f64> {
        let u = f64::from(f32::EPSILON) / 2.0;
        let gamma = 5.0 * u / (1.0 - 5.0 * u);
        self.bounds()
            .iter()
            .enumerate()
            .map(|(i, b)| b + gamma * self.max(i, bx) * 1.01)
            .collect()
    }

    /// `max |M q̈ + H|` of the rigid-body torque over the box, from the full components'
    /// enclosures (for the rounding of `torque`'s final sum).
    pub fn rigid_torque_max(&self, s: &Simplified, bx: &StateBox) -> Vec<f64> {
        (0..s.dof)
            .map(|i| {
                let mut t = s.h[i].compressed_interval;
                for j in 0..s.dof {
                    let a = &bx.acceleration[j];
                    let qdd = Interval::new(a.lo, a.hi).unwrap_or(Interval::ENTIRE);
                    t += s.m_entry(i, j).compressed_interval * qdd;
                }
                t.norm()
            })
            .collect()
    }

    /// `FRICTION_ERROR_BOUND` and `NEGLIGIBLE_PARAMETERS_FRICTION`, for a robot with friction.
    pub fn constants(&self) -> TokenStream {
        if !self.is_modelled() {
            return quote!();
        }
        let b = self.bounds();
        let items = b.iter().map(|&x| Float::F64.lit_signed(x));
        let n = super::literals::usize_lit(b.len());
        let neg = &self.s.negligible_friction;
        let nn = super::literals::usize_lit(neg.len());
        quote! {
            /// Guaranteed bound on `|F_fr,i − F_fr,s,i|` (joint friction) over the box.
            pub const FRICTION_ERROR_BOUND: [f64; #n] = [#(#items),*];
            /// Friction parameters whose term the simplification dropped.
            pub const NEGLIGIBLE_PARAMETERS_FRICTION: [&str; #nn] = [#(#neg),*];
        }
    }
}
