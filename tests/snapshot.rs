//! The generated code of every model in models/, formatted with prettyplease and pinned.

#![cfg(feature = "symbolic")]

use robot_sim::symbolic::codegen::expand::ExpandOptions;
use robot_sim::symbolic::codegen::{ItemInfo, expand_model};
use robot_sim::symbolic::model::Model;

fn generated(file: &str, folded: bool) -> String {
    let path = format!("models/{file}");
    let src = std::fs::read_to_string(&path).unwrap();
    let model = Model::parse(&src, &path).unwrap().model;
    let name = proc_macro2::Ident::new("Arm", proc_macro2::Span::call_site());
    let item = ItemInfo {
        attrs: Default::default(),
        vis: quote_pub(),
        ident: name,
    };
    let opts = ExpandOptions {
        folded: folded.then(Default::default),
        shown_path: path.clone(),
        include_path: path.clone(),
        strategy: Default::default(),
    };
    let tokens = expand_model(&model, &item, &opts).unwrap();
    prettyplease::unparse(&syn::parse2(tokens).unwrap())
}

fn quote_pub() -> proc_macro2::TokenStream {
    "pub".parse().unwrap()
}

#[test]
fn generated_code() {
    insta::glob!("../models", "*.toml", |path| {
        let file = path.file_name().unwrap().to_str().unwrap();
        insta::assert_snapshot!("params", generated(file, false));
        insta::assert_snapshot!("folded", generated(file, true));
    });
}
