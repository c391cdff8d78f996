//! The sine/cosine kernel's items, read from `sincos_kernel.rs`.

use quote::ToTokens;

/// The items of the sine/cosine kernel every function calls (`sincos_kernel.rs`, tested on
/// its own by `tests/sincos_kernel.rs`). Without `fma`, only its portable items: no
/// intrinsics and no `unsafe`, the same bits on every target.
pub(super) fn kernel_items(fma: bool) -> Vec<syn::Item> {
    const KERNEL: &str = include_str!("sincos_kernel.rs");
    let file: syn::File = match syn::parse_file(KERNEL) {
        Ok(f) => f,
        // a source file of this crate, compiled and tested as Rust
        Err(e) => unreachable!("sincos_kernel.rs does not parse: {e}"),
    };
    let mut items = file.items;
    if !fma {
        items.retain(|item| !fma_only(item));
        for item in &mut items {
            if let syn::Item::Fn(f) = item {
                f.attrs.retain(|a| !a.path().is_ident("cfg"));
            }
        }
    }
    items
}

/// Whether a kernel item is compiled only for FMA targets (`cfg(all(target_arch =
/// "x86_64", target_feature = "fma", …))`); its portable counterpart has `cfg(not(…))`.
pub(super) fn fma_only(item: &syn::Item) -> bool {
    let syn::Item::Fn(f) = item else {
        return false;
    };
    f.attrs.iter().any(|a| {
        let text = a.meta.to_token_stream().to_string();
        a.path().is_ident("cfg")
            && text.contains("target_feature = \"fma\"")
            && !text.contains("not (")
    })
}
