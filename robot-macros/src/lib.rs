//! `#[robot_sim::model("models/arm.toml")]`: the thin proc-macro shell over
//! `robot_symbolic::codegen`. It parses the attribute and the struct, reads the model file
//! (relative to `CARGO_MANIFEST_DIR`), and turns every error into a `compile_error!` that
//! names the model file, line and column, next to harmless items so that no follow-on
//! error buries it. Use it through the `robot-sim` facade: the generated code refers to
//! `::robot_sim::...` paths.

extern crate proc_macro;

use proc_macro2::{Span, TokenStream};
use quote::{ToTokens, quote, quote_spanned};
use robot_symbolic::codegen::expand::ExpandOptions;
use robot_symbolic::codegen::{ItemInfo, Strategy, expand_fallback, expand_model};
use robot_symbolic::model::Model;
use std::collections::HashMap;
use std::path::PathBuf;
use syn::parse::{Parse, ParseStream};
use syn::{Fields, ItemStruct, LitStr, Token};

/// Generates an arm's dynamics from a model file. See the `robot-sim` crate docs.
///
/// `#[model("path.toml")]` on `pub struct Name;` generates `Name { params: NameParams }`
/// and `impl Dynamics<N> for Name`; `#[model("path.toml", folded)]` (optionally
/// `folded(m2 = 1.5, ...)`) bakes the parameters in as constants instead. A URDF file
/// (`"arm.urdf"`) works the same; `tip = "LINK"` chooses its chain's last link where the
/// tree branches.
#[proc_macro_attribute]
pub fn model(
    args: proc_macro::TokenStream,
    item: proc_macro::TokenStream,
) -> proc_macro::TokenStream {
    let item2: TokenStream = item.clone().into();
    let args = match syn::parse::<Args>(args) {
        Ok(a) => a,
        Err(e) => return with_item(e.to_compile_error(), item2).into(),
    };
    let strukt = match syn::parse::<ItemStruct>(item) {
        Ok(s) => s,
        Err(e) => return with_item(e.to_compile_error(), item2).into(),
    };
    expand(args, strukt).into()
}

fn with_item(err: TokenStream, item: TokenStream) -> TokenStream {
    quote!(#err #item)
}

/// The attribute's arguments.
struct Args {
    path: LitStr,
    folded: Option<HashMap<String, f64>>,
    strategy: Strategy,
    tip: Option<LitStr>,
}

impl Parse for Args {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let path: LitStr = input.parse()?;
        let mut folded = None;
        let mut strategy = Strategy::Auto;
        let mut tip = None;
        while input.parse::<Option<Token![,]>>()?.is_some() && !input.is_empty() {
            let kw: syn::Ident = input.parse()?;
            if kw == "tip" {
                input.parse::<Token![=]>()?;
                tip = Some(input.parse::<LitStr>()?);
                continue;
            }
            if kw == "strategy" {
                input.parse::<Token![=]>()?;
                let s: LitStr = input.parse()?;
                strategy = s
                    .value()
                    .parse()
                    .map_err(|e| syn::Error::new(s.span(), e))?;
                continue;
            }
            if kw != "folded" {
                return Err(syn::Error::new(
                    kw.span(),
                    "expected `folded`, `folded(name = value, ...)`, `strategy = \"auto\" | \"closed-form\" | \"recursive\"` or `tip = \"LINK\"`",
                ));
            }
            let mut values = HashMap::new();
            if input.peek(syn::token::Paren) {
                let inner;
                syn::parenthesized!(inner in input);
                while !inner.is_empty() {
                    let name: syn::Ident = inner.parse()?;
                    inner.parse::<Token![=]>()?;
                    let neg = inner.parse::<Option<Token![-]>>()?.is_some();
                    let lit: syn::Lit = inner.parse()?;
                    let v = match &lit {
                        syn::Lit::Float(f) => f.base10_parse::<f64>()?,
                        syn::Lit::Int(i) => i.base10_parse::<f64>()?,
                        _ => return Err(syn::Error::new(lit.span(), "expected a number")),
                    };
                    values.insert(name.to_string(), if neg { -v } else { v });
                    if inner.parse::<Option<Token![,]>>()?.is_none() {
                        break;
                    }
                }
            }
            folded = Some(values);
        }
        if !input.is_empty() {
            return Err(input
                .error("unexpected tokens: expected `\"path.toml\"` or `\"path.toml\", folded`"));
        }
        Ok(Args {
            path,
            folded,
            strategy,
            tip,
        })
    }
}

fn expand(args: Args, s: ItemStruct) -> TokenStream {
    let info = ItemInfo {
        attrs: s.attrs.iter().map(|a| a.to_token_stream()).collect(),
        vis: s.vis.to_token_stream(),
        ident: s.ident.clone(),
    };
    if !matches!(s.fields, Fields::Unit) || !s.generics.params.is_empty() {
        let span = match &s.fields {
            Fields::Unit => syn::spanned::Spanned::span(&s.generics),
            f => syn::spanned::Spanned::span(f),
        };
        let msg = format!(
            "#[robot_sim::model] expects a unit struct without generics (`struct {};`): it generates the fields",
            s.ident
        );
        let err = quote_spanned!(span=> compile_error!(#msg););
        return quote!(#err #s);
    }
    let shown = args.path.value();
    let span = args.path.span();
    // trybuild compiles UI tests in a crate of its own; it sets the override to the real one.
    let root = std::env::var_os("CARGO_MANIFEST_DIR_OVERRIDE")
        .or_else(|| std::env::var_os("CARGO_MANIFEST_DIR"))
        .map(PathBuf::from)
        .unwrap_or_default();
    let abs = root.join(&shown);
    let include = abs.display().to_string();
    let source = match std::fs::read_to_string(&abs) {
        Ok(s) => s,
        Err(e) => {
            let msg = format!(
                "{shown}: error: cannot read the model file (path relative to CARGO_MANIFEST_DIR): {e}"
            );
            return error(span, &msg, &info, None);
        }
    };
    let tip = args.tip.as_ref().map(LitStr::value);
    let parsed = Model::parse_with(&source, &shown, tip.as_deref());
    let model = match parsed {
        Ok(l) => l.model,
        Err(errs) => return error(span, &errs.to_string(), &info, Some(&include)),
    };
    let opts = ExpandOptions {
        folded: args.folded,
        shown_path: shown.clone(),
        include_path: include.clone(),
        strategy: args.strategy,
    };
    match expand_model(&model, &info, &opts) {
        Ok(ts) => ts,
        Err(e) => error(span, &format!("{shown}: error: {e}"), &info, Some(&include)),
    }
}

/// `compile_error!` at the path literal, plus harmless items.
fn error(span: Span, msg: &str, info: &ItemInfo, include: Option<&str>) -> TokenStream {
    let err = quote_spanned!(span=> compile_error!(#msg););
    let items = expand_fallback(info, include);
    quote!(#err #items)
}
