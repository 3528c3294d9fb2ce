//! `#[cohort::plugin]`: a plugin's name and signal contract, written once, on the impl of its
//! spec trait.
//!
//! ```ignore
//! #[cohort::plugin("PointMass", contract = POINT_MASS_SIGNALS)]
//! impl PlantSpec for PointMassSpec {
//!     fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Plant>, BuildError> { … }
//! }
//! ```
//!
//! expands, inside an anonymous `const _: () = { … };` that brings cohort's copy of typetag into
//! scope (typetag's generated code names `typetag::…` relative to where it expands), to
//!
//! - the impl, under `#[typetag::serde(name = "PointMass")]`, so that RON can name the spec;
//! - with a contract, `build` renamed to a hidden inherent method and a `build` that calls it and
//!   then checks what it declared against the contract (`cohort::__private::ContractScope`), so
//!   that a contract that differs from the code fails the assembly;
//! - the registry entry (`cohort::registry::PluginInfo`), whose kind is the trait's
//!   (`<dyn PlantSpec as cohort::registry::PluginTrait>::KIND`).
//!
//! The framework re-exports the attribute as `cohort::plugin`; this crate is not used directly.

use proc_macro::TokenStream;
use proc_macro2::{Span, TokenStream as TokenStream2};
use quote::{format_ident, quote};
use syn::parse::{Parse, ParseStream};
use syn::spanned::Spanned;
use syn::{Expr, FnArg, ImplItem, ItemImpl, LitStr, Token};

/// The attribute's arguments: the name, then `contract = EXPR` if there is one.
struct Args {
    name: LitStr,
    contract: Option<Expr>,
}

impl Parse for Args {
    fn parse(input: ParseStream<'_>) -> syn::Result<Self> {
        let name: LitStr = input.parse()?;
        if name.value().is_empty() {
            return Err(syn::Error::new(name.span(), "a plugin's name may not be empty"));
        }
        let mut contract = None;
        while !input.is_empty() {
            input.parse::<Token![,]>()?;
            if input.is_empty() {
                break;
            }
            let key: syn::Ident = input.parse()?;
            if key != "contract" {
                return Err(syn::Error::new(key.span(), "expected `contract = CONST`"));
            }
            if contract.is_some() {
                return Err(syn::Error::new(key.span(), "`contract` is given twice"));
            }
            input.parse::<Token![=]>()?;
            contract = Some(input.parse()?);
        }
        Ok(Args { name, contract })
    }
}

/// Registers the spec type of an impl block as a plugin of the trait's kind, under a name,
/// optionally with its signal contract (see the crate documentation).
#[proc_macro_attribute]
pub fn plugin(attr: TokenStream, item: TokenStream) -> TokenStream {
    let args = syn::parse_macro_input!(attr as Args);
    let item = syn::parse_macro_input!(item as ItemImpl);
    expand(args, item).unwrap_or_else(syn::Error::into_compile_error).into()
}

fn expand(args: Args, mut item: ItemImpl) -> syn::Result<TokenStream2> {
    let Some((None, trait_path, _)) = &item.trait_ else {
        return Err(syn::Error::new(
            item.impl_token.span,
            "#[cohort::plugin] goes on the impl of a spec trait: `impl PlantSpec for MySpec { … }`",
        ));
    };
    let trait_path = trait_path.clone();
    if !item.generics.params.is_empty() {
        return Err(syn::Error::new(item.generics.span(), "a plugin's spec type may not be generic"));
    }
    let self_ty = item.self_ty.clone();
    let name = &args.name;

    let mut helper = TokenStream2::new();
    let contract = match &args.contract {
        None => quote!(::core::option::Option::None),
        Some(contract) => {
            helper = checked_build(&mut item, &trait_path, name, contract)?;
            quote!(::core::option::Option::Some(#contract))
        }
    };

    Ok(quote! {
        const _: () = {
            use ::cohort::__private::typetag;

            #[typetag::serde(name = #name)]
            #item

            #helper

            ::cohort::__private::inventory::submit! {
                ::cohort::registry::PluginInfo {
                    kind: <dyn #trait_path as ::cohort::registry::PluginTrait>::KIND,
                    name: #name,
                    schema: || ::cohort::__private::schemars::schema_for!(#self_ty),
                    module: ::core::module_path!(),
                    contract: #contract,
                }
            }
        };
    })
}

/// Moves the impl's `build` into a hidden inherent method and puts in its place a `build` that
/// calls it and checks its declarations against the contract; returns the inherent impl.
fn checked_build(
    item: &mut ItemImpl,
    trait_path: &syn::Path,
    name: &LitStr,
    contract: &Expr,
) -> syn::Result<TokenStream2> {
    let self_ty = item.self_ty.clone();
    let position = item.items.iter().position(|i| matches!(i, ImplItem::Fn(f) if f.sig.ident == "build"));
    let Some(position) = position else {
        return Err(syn::Error::new(
            item.impl_token.span,
            "a plugin with a contract needs its `build` in this impl block, where the contract is checked",
        ));
    };
    let ImplItem::Fn(user) = &item.items[position] else { unreachable!("found as a fn above") };
    let mut inner = user.clone();
    let trait_ident = trait_path.segments.last().map(|s| s.ident.to_string()).unwrap_or_default();
    inner.sig.ident = format_ident!("__cohort_build_{}", trait_ident.to_lowercase());
    inner.vis = syn::Visibility::Inherited;
    let inner_ident = &inner.sig.ident;

    // build(&self, scope: T) -> R: the wrapper takes the same types under names of its own
    let mut inputs = user.sig.inputs.iter();
    let receiver = match inputs.next() {
        Some(FnArg::Receiver(r)) if r.reference.is_some() && r.mutability.is_none() => r,
        _ => return Err(syn::Error::new(user.sig.span(), "`build` takes `&self` first")),
    };
    let (Some(FnArg::Typed(scope)), None) = (inputs.next(), inputs.next()) else {
        return Err(syn::Error::new(user.sig.span(), "`build` takes `&self` and its build context"));
    };
    let scope_ty = &scope.ty;
    let output = &user.sig.output;
    let attrs = user.attrs.iter().filter(|a| !a.path().is_ident("inline"));
    let span = Span::call_site();
    let scope_ident = syn::Ident::new("__cohort_scope", span);
    let wrapper: ImplItem = syn::parse_quote! {
        #(#attrs)*
        fn build(#receiver, #scope_ident: #scope_ty) #output {
            let __cohort_mark = ::cohort::__private::ContractScope::mark(&*#scope_ident);
            let __cohort_built = Self::#inner_ident(self, #scope_ident);
            if __cohort_built.is_ok() {
                ::cohort::__private::ContractScope::check(
                    &*#scope_ident,
                    __cohort_mark,
                    <dyn #trait_path as ::cohort::registry::PluginTrait>::KIND,
                    #name,
                    #contract,
                )?;
            }
            __cohort_built
        }
    };
    item.items[position] = wrapper;
    Ok(quote! {
        impl #self_ty {
            #[doc(hidden)]
            #[inline]
            #inner
        }
    })
}
