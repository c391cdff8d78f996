//! The `f32` module's box test and bounds in single precision, so that firmware on a core
//! with only a single-precision FPU checks the box and compares against the bounds without
//! software double-precision code.
//!
//! Directions of rounding, so that neither can claim more than the double-precision values:
//! - the box's ends are rounded *inward* (its low ends up, its high ends down): an `f32`
//!   state that `in_box` accepts lies in the real box. Since the rounded ends are the `f32`
//!   values nearest the real ends from inside, every `f32` state inside the real box is
//!   accepted too: for `f32` inputs the test is exact.
//! - the bounds are rounded *outward* (up): each `*_ERROR_BOUND_F32` entry is at least its
//!   double-precision `*_ERROR_BOUND` entry.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::ir::Float;
use crate::robot::{Range, StateBox};

/// The smallest `f32` at or above `x`.
fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x {
        f.next_up()
    } else {
        f
    }
}

/// The largest `f32` at or below `x`.
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x {
        f.next_down()
    } else {
        f
    }
}

fn lit(x: f32) -> TokenStream {
    Float::F32.lit_signed(f64::from(x))
}

fn inward(ranges: &[Range]) -> TokenStream {
    let items = ranges.iter().map(|r| {
        let (lo, hi) = (lit(f32_up(r.lo)), lit(f32_down(r.hi)));
        quote!([#lo, #hi])
    });
    quote!([#(#items),*])
}

fn upward(v: &[f64]) -> TokenStream {
    let items = v.iter().map(|&x| lit(f32_up(x)));
    quote!([#(#items),*])
}

/// `NAME_F32`, the bound `NAME` rounded up: a vector, or a matrix given by its rows.
fn bound_const(name: &str, rows: &[Vec<f64>], matrix: bool) -> TokenStream {
    let ident = format_ident!("{name}_F32");
    let doc = format!(
        "`{name}` rounded up to `f32` (never below it): to compare against without \
         double-precision arithmetic."
    );
    if matrix {
        let rows = rows.iter().map(|r| upward(r));
        quote! {
            #[doc = #doc]
            pub const #ident: [[f32; super::DOF]; super::DOF] = [#(#rows),*];
        }
    } else {
        let values = upward(&rows.concat());
        quote! {
            #[doc = #doc]
            pub const #ident: [f32; super::DOF] = #values;
        }
    }
}

/// The items: `BOX_POSITION`, `BOX_VELOCITY`, `BOX_ACCELERATION` as `[[f32; 2]; DOF]`,
/// `in_box_q`, `in_box_q_qd`, `in_box` over `f32` states, and `NAME_F32` for the module's
/// bounds of `M`, `H`, `Γ`, `G`, and of `C` and friction where the module has them.
pub(super) fn items(
    state_box: &StateBox,
    mass_matrix: &[Vec<f64>],
    h_vector: &[f64],
    torque: &[f64],
    gravity: &[f64],
    coriolis: Option<&[Vec<f64>]>,
    friction: Option<&[f64]>,
) -> TokenStream {
    let (p, v, a) = (
        inward(&state_box.position),
        inward(&state_box.velocity),
        inward(&state_box.acceleration),
    );
    let vector = |name, v: &[f64]| bound_const(name, &[v.to_vec()], false);
    let m = bound_const("MASS_MATRIX_ERROR_BOUND", mass_matrix, true);
    let (h, t, g) = (
        vector("H_VECTOR_ERROR_BOUND", h_vector),
        vector("TORQUE_ERROR_BOUND", torque),
        vector("GRAVITY_ERROR_BOUND", gravity),
    );
    let c = coriolis.map(|c| bound_const("CORIOLIS_ERROR_BOUND", c, true));
    let tests = super::box_tests::box_tests(
        &quote!(f32),
        &quote!(super::DOF),
        [
            &[
                " Whether `q` lies in the box's positions (false for a NaN), in `f32`",
                " comparisons only: the top level's `in_box_q` of the same values.",
            ],
            &[" Whether `q`, `qd` lie in the box's positions and velocities, in `f32`."],
            &[
                " Whether the state lies in the box, where every bound of this module holds, in",
                " `f32`: the top level's `in_box` of the same values.",
            ],
        ],
    );
    let f = friction.map(|f| vector("FRICTION_ERROR_BOUND", f));
    quote! {
        /// Joint position range `[lo, hi]` of the box in `f32`, rounded inward from the
        /// top level's `BOX_POSITION`: exactly the `f32` values inside it.
        #[allow(clippy::approx_constant)] // ranges such as ±π/4 and ±2π, as numbers
        pub const BOX_POSITION: [[f32; 2]; super::DOF] = #p;
        /// Joint velocity range of the box in `f32`, rounded inward.
        #[allow(clippy::approx_constant)] // ranges such as ±π/4 and ±2π, as numbers
        pub const BOX_VELOCITY: [[f32; 2]; super::DOF] = #v;
        /// Joint acceleration range of the box in `f32`, rounded inward.
        #[allow(clippy::approx_constant)] // ranges such as ±π/4 and ±2π, as numbers
        pub const BOX_ACCELERATION: [[f32; 2]; super::DOF] = #a;
        #tests
        #m #h #t #g #c #f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directed_roundings_bracket_the_value() {
        for x in [
            0.1,
            -0.1,
            1.0,
            3.228_859_116_189_509_5,
            -2.268_928,
            1e-40,
            0.0,
            1e39,
        ] {
            let (u, d) = (f32_up(x), f32_down(x));
            assert!(f64::from(u) >= x && f64::from(d) <= x, "{x}");
            // adjacent (or equal) floats: nothing in between
            assert!(u == d || d.next_up() == u, "{x}: {d} {u}");
        }
    }
}
