//! What `mod lanes` defines before its functions: the lane type `V` and its arithmetic, the
//! lane kernel `lane` (the `mul_add` and `sincos` the scalar bodies call, lane by lane), the
//! conversion of results back to arrays, and the moves between the lane layout and one array
//! per state that the slice drivers and the per-state parts use.
//!
//! Every operation of `V` is the scalar operation on each lane, in the same order, so that a
//! statement of a scalar body computes in each lane the bits the scalar function computes.
//! Nothing here indexes out of a range (iterators and `get`), so nothing can panic.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The items, for `lanes` states at once.
pub(super) fn support_items(lanes: usize) -> TokenStream {
    let l = proc_macro2::Literal::usize_unsuffixed(lanes);
    let ops = arithmetic();
    quote! {
        /// How many states each function of this module evaluates at once.
        pub const LANES: usize = #l;

        /// One value per lane: the same quantity of `LANES` states.
        #[derive(Clone, Copy)]
        struct V([f64; LANES]);

        impl V {
            #[inline(always)]
            fn zip(self, other: V, f: impl Fn(f64, f64) -> f64) -> V {
                let mut out = self.0;
                for (a, b) in out.iter_mut().zip(other.0) {
                    *a = f(*a, b);
                }
                V(out)
            }
        }

        impl From<f64> for V {
            #[inline(always)]
            fn from(x: f64) -> V {
                V([x; LANES])
            }
        }

        impl core::ops::Neg for V {
            type Output = V;
            #[inline(always)]
            fn neg(self) -> V {
                V(self.0.map(|a| -a))
            }
        }

        #ops

        /// The lane versions of the scalar kernel's functions, which the bodies call by the
        /// same names.
        mod lane {
            use super::V;

            /// `kernel::mul_add` lane by lane (one fused multiply-add where the build has
            /// FMA, as in the scalar code).
            #[inline(always)]
            pub(super) fn mul_add(a: impl Into<V>, b: impl Into<V>, c: impl Into<V>) -> V {
                let (a, b, c) = (a.into(), b.into(), c.into());
                let mut out = c.0;
                for ((o, x), y) in out.iter_mut().zip(a.0).zip(b.0) {
                    *o = super::kernel::mul_add(x, y, *o);
                }
                V(out)
            }

            /// `kernel::sincos` of every lane: the scalar kernel's elementwise results, the
            /// lanes side by side in its vector path.
            #[inline(always)]
            pub(super) fn sincos(x: V) -> (V, V) {
                let (s, c) = super::kernel::sincos_all(x.0);
                (V(s), V(c))
            }

            /// `kernel::sincos_all` of every lane, joint by joint.
            #[inline(always)]
            pub(super) fn sincos_all<const N: usize>(x: [V; N]) -> ([V; N], [V; N]) {
                let both = x.map(sincos);
                (both.map(|p| p.0), both.map(|p| p.1))
            }
        }

        /// A result of lane values as arrays of `[f64; LANES]`.
        trait Unlane {
            type Out;
            fn unlane(self) -> Self::Out;
        }

        impl Unlane for V {
            type Out = [f64; LANES];
            #[inline(always)]
            fn unlane(self) -> [f64; LANES] {
                self.0
            }
        }

        impl<T: Unlane, const N: usize> Unlane for [T; N] {
            type Out = [T::Out; N];
            #[inline(always)]
            fn unlane(self) -> [T::Out; N] {
                self.map(T::unlane)
            }
        }

        impl<A: Unlane, B: Unlane> Unlane for (A, B) {
            type Out = (A::Out, B::Out);
            #[inline(always)]
            fn unlane(self) -> (A::Out, B::Out) {
                (self.0.unlane(), self.1.unlane())
            }
        }

        /// Up to `LANES` states (one array each) in the lane layout; missing lanes are 0.
        #[inline(always)]
        fn gather<const N: usize>(states: &[[f64; N]]) -> [[f64; LANES]; N] {
            let mut out = [[0.0; LANES]; N];
            for (l, state) in states.iter().enumerate() {
                for (row, &x) in out.iter_mut().zip(state) {
                    if let Some(slot) = row.get_mut(l) {
                        *slot = x;
                    }
                }
            }
            out
        }

        /// The first `count` lanes of a vector (at most `out.len()`), one array per state.
        #[inline(always)]
        fn scatter_vector<const N: usize>(v: &[[f64; LANES]; N], out: &mut [[f64; N]], count: usize) {
            for (l, state) in out.iter_mut().take(count).enumerate() {
                for (x, row) in state.iter_mut().zip(v) {
                    if let Some(&value) = row.get(l) {
                        *x = value;
                    }
                }
            }
        }

        /// The first `count` lanes of a matrix (at most `out.len()`), one matrix per state.
        #[inline(always)]
        fn scatter_matrix<const N: usize>(
            m: &[[[f64; LANES]; N]; N],
            out: &mut [[[f64; N]; N]],
            count: usize,
        ) {
            for (l, state) in out.iter_mut().take(count).enumerate() {
                for (state_row, rows) in state.iter_mut().zip(m) {
                    for (x, row) in state_row.iter_mut().zip(rows) {
                        if let Some(&value) = row.get(l) {
                            *x = value;
                        }
                    }
                }
            }
        }
    }
}

/// `+ − · /` between lanes, and between lanes and a scalar on either side (a constant or a
/// literal of the scalar body, the same in every lane).
fn arithmetic() -> TokenStream {
    let mut out = TokenStream::new();
    for (name, op) in [
        ("Add", quote!(+)),
        ("Sub", quote!(-)),
        ("Mul", quote!(*)),
        ("Div", quote!(/)),
    ] {
        let tr = format_ident!("{name}");
        let method = format_ident!("{}", name.to_lowercase());
        out.extend(quote! {
            impl core::ops::#tr for V {
                type Output = V;
                #[inline(always)]
                fn #method(self, o: V) -> V {
                    self.zip(o, |a, b| a #op b)
                }
            }
            impl core::ops::#tr<f64> for V {
                type Output = V;
                #[inline(always)]
                fn #method(self, o: f64) -> V {
                    self.zip(V::from(o), |a, b| a #op b)
                }
            }
            impl core::ops::#tr<V> for f64 {
                type Output = V;
                #[inline(always)]
                fn #method(self, o: V) -> V {
                    V::from(self).zip(o, |a, b| a #op b)
                }
            }
        });
    }
    out
}
