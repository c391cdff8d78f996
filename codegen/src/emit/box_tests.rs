//! The box test of a generated module, one emitter for every precision.

use proc_macro2::TokenStream;
use quote::quote;

/// `in_box_q`, `in_box_q_qd`, `in_box` over states of `scalar` against the module's
/// `BOX_POSITION`, `BOX_VELOCITY`, `BOX_ACCELERATION`, with `docs` (one line an entry) for
/// each: the same test in every precision.
pub(super) fn box_tests(
    scalar: &TokenStream,
    dof: &TokenStream,
    docs: [&[&str]; 3],
) -> TokenStream {
    let [dq, dqqd, dall] = docs;
    quote! {
        #(#[doc = #dq])*
        pub fn in_box_q(q: &[#scalar; #dof]) -> bool {
            within(q, &BOX_POSITION)
        }
        #(#[doc = #dqqd])*
        pub fn in_box_q_qd(q: &[#scalar; #dof], qd: &[#scalar; #dof]) -> bool {
            within(q, &BOX_POSITION) && within(qd, &BOX_VELOCITY)
        }
        #(#[doc = #dall])*
        pub fn in_box(q: &[#scalar; #dof], qd: &[#scalar; #dof], qdd: &[#scalar; #dof]) -> bool {
            in_box_q_qd(q, qd) && within(qdd, &BOX_ACCELERATION)
        }
        fn within(x: &[#scalar; #dof], range: &[[#scalar; 2]; #dof]) -> bool {
            x.iter().zip(range).all(|(v, r)| *v >= r[0] && *v <= r[1])
        }
    }
}
