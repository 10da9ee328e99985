//! The items `#[robot_sim::model("...")]` expands to.
//!
//! Generated code names the runtime by `::robot_sim::...` paths: the macro is meant to be
//! used through the `robot-sim` facade crate, which re-exports the runtime and nalgebra.

use super::recursive::kinematics::KinematicsPrograms;
use super::rust::{Body, emit, emit_lanes, float, ident as rust_ident};
use super::select::{Strategy, choose};
use super::{Program, Programs};
use crate::lowering::LowerError;
use crate::lowering::ParamMode;
use crate::model::Model;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashMap;

/// The annotated struct, as the macro parsed it.
#[derive(Clone, Debug)]
pub struct ItemInfo {
    /// The user's outer attributes (docs, derives), kept on the generated struct.
    pub attrs: TokenStream,
    /// The user's visibility.
    pub vis: TokenStream,
    /// The struct's name.
    pub ident: Ident,
}

/// What to generate.
#[derive(Clone, Debug, Default)]
pub struct ExpandOptions {
    /// Bake the parameters in as constants (`Some(overrides)`; missing ones take the
    /// file's values) instead of generating a parameter struct.
    pub folded: Option<HashMap<String, f64>>,
    /// The model file's path as the user wrote it (for docs).
    pub shown_path: String,
    /// The absolute path, for `include_str!` (so that cargo rebuilds on change).
    pub include_path: String,
    /// Closed form, recursion, or the cheaper of the two per function.
    pub strategy: Strategy,
}

fn doc(text: &str) -> TokenStream {
    quote!(#[doc = #text])
}

/// The struct and a harmless `Dynamics` impl (zeros) for a model that failed, so that the
/// `compile_error!` next to it is the only error the user sees.
pub fn expand_fallback(item: &ItemInfo, include_path: Option<&str>) -> TokenStream {
    let ItemInfo { attrs, vis, ident } = item;
    let params = format_ident!("{}Params", ident);
    let include = include_path.map(|p| {
        quote!(
            const _: &str = include_str!(#p);
        )
    });
    quote! {
        #attrs
        #vis struct #ident {
            /// The parameters (none: the model file has errors).
            pub params: #params,
        }
        /// Parameters of a model file that has errors.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        #vis struct #params {}
        impl #ident {
            /// An arm with these parameters.
            pub const fn new(params: #params) -> Self { Self { params } }
        }
        impl ::core::default::Default for #ident {
            fn default() -> Self { Self { params: #params {} } }
        }
        #include
        impl<const N: usize> ::robot_sim::Dynamics<N> for #ident {
            fn model_name(&self) -> &str { "" }
            fn joint_names(&self) -> [&str; N] { [""; N] }
            fn mass_matrix(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>) -> ::robot_sim::nalgebra::SMatrix<f64, N, N> {
                ::robot_sim::nalgebra::SMatrix::zeros()
            }
            fn other_effects(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>, _qd: &::robot_sim::nalgebra::SVector<f64, N>) -> ::robot_sim::nalgebra::SVector<f64, N> {
                ::robot_sim::nalgebra::SVector::zeros()
            }
            fn coriolis_matrix(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>, _qd: &::robot_sim::nalgebra::SVector<f64, N>) -> ::robot_sim::nalgebra::SMatrix<f64, N, N> {
                ::robot_sim::nalgebra::SMatrix::zeros()
            }
            fn gravity(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>) -> ::robot_sim::nalgebra::SVector<f64, N> {
                ::robot_sim::nalgebra::SVector::zeros()
            }
            fn friction_coefficients(&self) -> (::robot_sim::nalgebra::SVector<f64, N>, ::robot_sim::nalgebra::SVector<f64, N>) {
                (::robot_sim::nalgebra::SVector::zeros(), ::robot_sim::nalgebra::SVector::zeros())
            }
            fn kinetic_energy(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>, _qd: &::robot_sim::nalgebra::SVector<f64, N>) -> f64 { 0.0 }
            fn potential_energy(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>) -> f64 { 0.0 }
            fn joint_positions(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>) -> [::robot_sim::nalgebra::Vector3<f64>; N] {
                [::robot_sim::nalgebra::Vector3::zeros(); N]
            }
        }
        impl<const N: usize> ::robot_sim::BatchDynamics<N> for #ident {}
        impl<const N: usize> ::robot_sim::Kinematics<N> for #ident {
            fn link_poses(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>) -> [(::robot_sim::nalgebra::Matrix3<f64>, ::robot_sim::nalgebra::Vector3<f64>); N] {
                [(::robot_sim::nalgebra::Matrix3::identity(), ::robot_sim::nalgebra::Vector3::zeros()); N]
            }
            fn jacobian(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>) -> ::robot_sim::nalgebra::SMatrix<f64, 6, N> {
                ::robot_sim::nalgebra::SMatrix::zeros()
            }
            fn jacobian_dot_qd(&self, _q: &::robot_sim::nalgebra::SVector<f64, N>, _qd: &::robot_sim::nalgebra::SVector<f64, N>) -> ::robot_sim::nalgebra::SVector<f64, 6> {
                ::robot_sim::nalgebra::SVector::zeros()
            }
        }
    }
}

/// The impl of `Kinematics<N>` from the kinematics programs.
fn kinematics_impl(ident: &Ident, k: &KinematicsPrograms, n: usize) -> TokenStream {
    let n_lit = Literal::usize_unsuffixed(n);
    let sv = quote!(::robot_sim::nalgebra::SVector<f64, #n_lit>);
    let m3 = quote!(::robot_sim::nalgebra::Matrix3<f64>);
    let v3 = quote!(::robot_sim::nalgebra::Vector3<f64>);
    let lp = body(&k.link_poses);
    let (lp_q, lp_stmts) = (&lp.q, &lp.stmts);
    let poses = lp.outputs.chunks(12).map(|o| {
        let (r, p) = (&o[..9], &o[9..]);
        quote!((::robot_sim::nalgebra::Matrix3::new(#(#r),*), ::robot_sim::nalgebra::Vector3::new(#(#p),*)))
    });
    let ee = body(&k.end_effector_pose);
    let (ee_q, ee_stmts) = (&ee.q, &ee.stmts);
    let (ee_r, ee_p) = (&ee.outputs[..9], &ee.outputs[9..]);
    let j = body(&k.jacobian);
    let (j_q, j_stmts, j_out) = (&j.q, &j.stmts, &j.outputs);
    let jd = body(&k.jacobian_dot_qd);
    let (jd_q, jd_qd, jd_stmts, jd_ret) = (&jd.q, &jd.qd, &jd.stmts, vector(&jd.outputs));
    // The Jacobian is built from its columns (nalgebra stores column-major).
    let cols = (0..n).map(|c| {
        let col = (0..6).map(|r| &j_out[r * n + c]);
        quote!([#(#col),*])
    });
    quote! {
        #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]
        impl ::robot_sim::Kinematics<#n_lit> for #ident {
            #[inline]
            fn link_poses(&self, #lp_q: &#sv) -> [(#m3, #v3); #n_lit] { #lp_stmts [#(#poses),*] }
            #[inline]
            fn end_effector_pose(&self, #ee_q: &#sv) -> (#m3, #v3) {
                #ee_stmts
                (::robot_sim::nalgebra::Matrix3::new(#(#ee_r),*), ::robot_sim::nalgebra::Vector3::new(#(#ee_p),*))
            }
            #[inline]
            fn jacobian(&self, #j_q: &#sv) -> ::robot_sim::nalgebra::SMatrix<f64, 6, #n_lit> {
                #j_stmts
                ::robot_sim::nalgebra::SMatrix::<f64, 6, #n_lit>::from([#(#cols),*])
            }
            #[inline]
            fn jacobian_dot_qd(&self, #jd_q: &#sv, #jd_qd: &#sv) -> ::robot_sim::nalgebra::SVector<f64, 6> {
                #jd_stmts #jd_ret
            }
        }
    }
}

/// A generated function body: statements, outputs, and the argument names (`_q` when
/// unused, so that the user's crate gets no warning).
struct Fn {
    stmts: TokenStream,
    outputs: Vec<TokenStream>,
    q: Ident,
    qd: Ident,
    u: Ident,
}

fn body(p: &Program) -> Fn {
    body_with(p, "u")
}

fn body_with(p: &Program, u_name: &str) -> Fn {
    body_over(p, u_name, None)
}

/// A body over `lanes` (see [`emit_lanes`]) or, with `None`, over f64.
fn body_over(p: &Program, u_name: &str, lanes: Option<TokenStream>) -> Fn {
    let names: Vec<Ident> = p.params().iter().map(|n| rust_ident(n)).collect();
    let param = |i: usize| {
        let f = &names[i];
        quote!(p.#f)
    };
    let Body {
        stmts,
        outputs,
        uses_q,
        uses_qd,
        uses_u,
    } = match lanes {
        Some(ty) => emit_lanes(p, &param, u_name, ty),
        None => emit(p, &param, u_name),
    };
    let uses_params = p
        .nodes()
        .iter()
        .any(|n| matches!(n.op, super::Op::Param(_)));
    let bind = uses_params.then(|| quote!(let p = &self.params;));
    Fn {
        stmts: quote!(#bind #stmts),
        outputs,
        q: if uses_q {
            format_ident!("q")
        } else {
            format_ident!("_q")
        },
        qd: if uses_qd {
            format_ident!("qd")
        } else {
            format_ident!("_qd")
        },
        u: if uses_u {
            format_ident!("{u_name}")
        } else {
            format_ident!("_{u_name}")
        },
    }
}

/// `SMatrix::from([[col 0], [col 1], ...])` from row-major outputs.
fn matrix(outs: &[TokenStream], n: usize) -> TokenStream {
    let cols = (0..n).map(|j| {
        let col = (0..n).map(|i| &outs[i * n + j]);
        quote!([#(#col),*])
    });
    let n = Literal::usize_unsuffixed(n);
    quote!(::robot_sim::nalgebra::SMatrix::<f64, #n, #n>::from([#(#cols),*]))
}

fn vector(outs: &[TokenStream]) -> TokenStream {
    let n = Literal::usize_unsuffixed(outs.len());
    quote!(::robot_sim::nalgebra::SVector::<f64, #n>::from([#(#outs),*]))
}

/// Largest forward-dynamics program (in nodes) whose body is repeated, with the energies,
/// in `forward_dynamics_and_energies`: the 7-joint Panda's is well within it; a 20-joint
/// chain's would double a long compile for a few percent of a run.
const FUSED_LIMIT: usize = 2500;

/// Largest `forward_dynamics_and_energies` (in nodes of its three programs) inlined always:
/// the 2R's (about 120).
const FUSED_INLINE_LIMIT: usize = 256;

/// Largest forward-dynamics program (in nodes) generated over lanes as well: the 20-joint
/// chain's (about 7,500) fits. The batched function is generic over the lane count, so it
/// costs compile time only in a crate that calls it.
const BATCH_LIMIT: usize = 10_000;

/// The impl of `BatchDynamics<N>`: forward dynamics over `Lanes<L>` from the same program as
/// the scalar one (beyond [`BATCH_LIMIT`], the trait's loop over lanes).
fn batch_impl(ident: &Ident, fd: &Program, n: usize) -> TokenStream {
    let n_lit = Literal::usize_unsuffixed(n);
    if fd.nodes().len() > BATCH_LIMIT {
        return quote!(impl ::robot_sim::BatchDynamics<#n_lit> for #ident {});
    }
    let ty = quote!(::robot_sim::Lanes::<LANES>);
    let b = body_over(fd, "tau", Some(ty.clone()));
    let lift = |o: &[TokenStream]| -> TokenStream {
        let o = o.iter().map(|x| quote!(#ty::from(#x)));
        quote!([#(#o),*])
    };
    let (stmts, qdd, piv, diag) = (
        &b.stmts,
        lift(&b.outputs[..n]),
        lift(&b.outputs[n..2 * n]),
        lift(&b.outputs[2 * n..]),
    );
    let arr = quote!([::robot_sim::Lanes<LANES>; #n_lit]);
    let ret = quote!(::core::result::Result<#arr, ::robot_sim::batch::LaneError>);
    // One body, inlined into two callers: the default target's (SSE2: two lanes an
    // instruction) and, where the CPU has it, AVX2's (four). Neither uses FMA, so both
    // compute the scalar code's bits.
    quote! {
        // `Lanes::from` lifts an f64 and is the identity on lanes: the code does not track which.
        #[allow(
            clippy::approx_constant,
            clippy::excessive_precision,
            clippy::unreadable_literal,
            clippy::useless_conversion
        )]
        impl #ident {
            #[inline(always)]
            fn __robot_sim_forward_dynamics_lanes<const LANES: usize>(&self, q: &#arr, qd: &#arr, tau: &#arr) -> #ret {
                #stmts
                ::robot_sim::batch::checked_lanes(self, (q, qd, tau), #qdd, #piv, #diag)
            }
            // A function of its own, so that the body's frame is never on the stack twice
            // (an unoptimized build gives every temporary of it a slot).
            #[inline]
            fn __robot_sim_forward_dynamics_lanes_sse2<const LANES: usize>(&self, q: &#arr, qd: &#arr, tau: &#arr) -> #ret {
                self.__robot_sim_forward_dynamics_lanes(q, qd, tau)
            }
        }
        impl ::robot_sim::BatchDynamics<#n_lit> for #ident {
            #[inline]
            fn forward_dynamics_lanes<const LANES: usize>(&self, q: &#arr, qd: &#arr, tau: &#arr) -> #ret {
                #[cfg(target_arch = "x86_64")]
                {
                    #[target_feature(enable = "avx2")]
                    unsafe fn avx2<const LANES: usize>(arm: &#ident, q: &#arr, qd: &#arr, tau: &#arr) -> #ret {
                        arm.__robot_sim_forward_dynamics_lanes(q, qd, tau)
                    }
                    if ::robot_sim::batch::has_avx2() {
                        // SAFETY: the CPU has AVX2 (asked at run time).
                        return unsafe { avx2(self, q, qd, tau) };
                    }
                }
                self.__robot_sim_forward_dynamics_lanes_sse2(q, qd, tau)
            }
        }
    }
}

/// The impl of `Dynamics<N>` from the programs.
fn dynamics_impl(ident: &Ident, ps: &Programs, n: usize) -> TokenStream {
    let n_lit = Literal::usize_unsuffixed(n);
    let sv = quote!(::robot_sim::nalgebra::SVector<f64, #n_lit>);
    let sm = quote!(::robot_sim::nalgebra::SMatrix<f64, #n_lit, #n_lit>);
    let m = body(&ps.mass_matrix);
    let (m_q, m_stmts, m_ret) = (&m.q, &m.stmts, matrix(&m.outputs, n));
    let v = body(&ps.other_effects);
    let (v_q, v_qd, v_stmts, v_ret) = (&v.q, &v.qd, &v.stmts, vector(&v.outputs));
    let c = body(&ps.coriolis_matrix);
    let (c_q, c_qd, c_stmts, c_ret) = (&c.q, &c.qd, &c.stmts, matrix(&c.outputs, n));
    let g = body(&ps.gravity);
    let (g_q, g_stmts, g_ret) = (&g.q, &g.stmts, vector(&g.outputs));
    let f = body(&ps.friction);
    let (f_qd, f_stmts, f_ret) = (&f.qd, &f.stmts, vector(&f.outputs));
    let fc = body(&ps.friction_coefficients);
    let (fc_stmts, fc_b, fc_c) = (
        &fc.stmts,
        vector(&fc.outputs[..n]),
        vector(&fc.outputs[n..]),
    );
    let t = body(&ps.terms);
    let (t_q, t_qd, t_stmts) = (&t.q, &t.qd, &t.stmts);
    let nn = n * n;
    let (t_m, t_v) = (matrix(&t.outputs[..nn], n), vector(&t.outputs[nn..nn + n]));
    let (t_g, t_f) = (
        vector(&t.outputs[nn + n..nn + 2 * n]),
        vector(&t.outputs[nn + 2 * n..]),
    );
    let ke = body(&ps.kinetic_energy);
    let (ke_q, ke_qd, ke_stmts, ke_ret) = (&ke.q, &ke.qd, &ke.stmts, &ke.outputs[0]);
    let pe = body(&ps.potential_energy);
    let (pe_q, pe_stmts, pe_ret) = (&pe.q, &pe.stmts, &pe.outputs[0]);
    let jp = body(&ps.joint_positions);
    let (jp_q, jp_stmts) = (&jp.q, &jp.stmts);
    let id = body_with(&ps.inverse_dynamics, "qdd");
    let (id_q, id_qd, id_u, id_stmts, id_ret) =
        (&id.q, &id.qd, &id.u, &id.stmts, vector(&id.outputs));
    // The program reads q, qd and tau; the check after it reads them too.
    let fd = body_with(&ps.forward_dynamics, "tau");
    let (fd_stmts, fd_qdd) = (&fd.stmts, vector(&fd.outputs[..n]));
    let (fd_piv, fd_diag) = (&fd.outputs[n..2 * n], &fd.outputs[2 * n..]);
    // Forward dynamics and the energies in one body, where it is small enough to repeat:
    // the compiler computes what they share (the trigonometry, link quantities) once.
    let fused_size = [
        &ps.forward_dynamics,
        &ps.kinetic_energy,
        &ps.potential_energy,
    ]
    .iter()
    .map(|p| p.nodes().len())
    .sum::<usize>();
    // A small arm's body goes into the run's loop: there the call and the wait for its
    // result cost more than the body (the 2R's runs some 3 % faster; the Panda's slower).
    let inline = if fused_size <= FUSED_INLINE_LIMIT {
        quote!(#[inline(always)])
    } else {
        quote!(#[inline])
    };
    let fused = (ps.forward_dynamics.nodes().len() <= FUSED_LIMIT).then(|| {
        quote! {
            #inline
            fn forward_dynamics_and_energies(&self, q: &#sv, qd: &#sv, tau: &#sv)
                -> (::core::result::Result<#sv, ::robot_sim::DynamicsError>, (f64, f64))
            {
                let qdd = {
                    #fd_stmts
                    ::robot_sim::forward::checked_accelerations(
                        self, (q, qd, tau), #fd_qdd, [#(#fd_piv),*], [#(#fd_diag),*],
                    )
                };
                let kinetic = { #ke_stmts #ke_ret };
                let potential = { #pe_stmts #pe_ret };
                (qdd, (kinetic, potential))
            }
        }
    });
    let points = jp
        .outputs
        .chunks(3)
        .map(|xyz| quote!(::robot_sim::nalgebra::Vector3::new(#(#xyz),*)));
    quote! {
        // Literals are exact values of the derivation, printed in full.
        #[allow(clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal)]
        impl ::robot_sim::Dynamics<#n_lit> for #ident {
            #[inline]
            fn model_name(&self) -> &str { Self::NAME }
            #[inline]
            fn joint_names(&self) -> [&str; #n_lit] { Self::JOINT_NAMES }
            #[inline]
            fn mass_matrix(&self, #m_q: &#sv) -> #sm { #m_stmts #m_ret }
            #[inline]
            fn other_effects(&self, #v_q: &#sv, #v_qd: &#sv) -> #sv { #v_stmts #v_ret }
            #[inline]
            fn coriolis_matrix(&self, #c_q: &#sv, #c_qd: &#sv) -> #sm { #c_stmts #c_ret }
            #[inline]
            fn gravity(&self, #g_q: &#sv) -> #sv { #g_stmts #g_ret }
            #[inline]
            fn friction_coefficients(&self) -> (#sv, #sv) { #fc_stmts (#fc_b, #fc_c) }
            #[inline]
            fn friction(&self, #f_qd: &#sv) -> #sv { #f_stmts #f_ret }
            #[inline]
            fn kinetic_energy(&self, #ke_q: &#sv, #ke_qd: &#sv) -> f64 { #ke_stmts #ke_ret }
            #[inline]
            fn potential_energy(&self, #pe_q: &#sv) -> f64 { #pe_stmts #pe_ret }
            #[inline]
            fn joint_positions(&self, #jp_q: &#sv) -> [::robot_sim::nalgebra::Vector3<f64>; #n_lit] {
                #jp_stmts
                [#(#points),*]
            }
            #[inline]
            fn inverse_dynamics(&self, #id_q: &#sv, #id_qd: &#sv, #id_u: &#sv) -> #sv { #id_stmts #id_ret }
            #[inline]
            fn forward_dynamics(&self, q: &#sv, qd: &#sv, tau: &#sv)
                -> ::core::result::Result<#sv, ::robot_sim::DynamicsError>
            {
                #fd_stmts
                ::robot_sim::forward::checked_accelerations(
                    self, (q, qd, tau), #fd_qdd, [#(#fd_piv),*], [#(#fd_diag),*],
                )
            }
            #fused
            #[inline]
            fn terms(&self, #t_q: &#sv, #t_qd: &#sv) -> ::robot_sim::Terms<#n_lit> {
                #t_stmts
                ::robot_sim::Terms { mass_matrix: #t_m, other_effects: #t_v, gravity: #t_g, friction: #t_f }
            }
        }
    }
}

/// Everything `#[robot_sim::model]` generates for a valid model: the struct (with a
/// parameter struct, or folded constants), its associated constants and the `Dynamics`
/// impl. Errors only if the derivation fails (e.g. a folded parameter override is unknown).
pub fn expand_model(
    model: &Model,
    item: &ItemInfo,
    opts: &ExpandOptions,
) -> Result<TokenStream, LowerError> {
    let ItemInfo { attrs, vis, ident } = item;
    let mode = match &opts.folded {
        Some(values) => ParamMode::Folded(values.clone()),
        None => ParamMode::Symbolic,
    };
    let choice = choose(model, &mode, opts.strategy)?;
    let n = model.joints.len();
    let ps = &choice.programs;
    let symbols = &choice.symbols;
    let n_lit = Literal::usize_unsuffixed(n);
    let name = &model.name;
    let shown = &opts.shown_path;
    let include = &opts.include_path;
    let joint_names = symbols.joints.iter().map(|j| &j.name);
    let desc = model.description.as_deref().map(|d| doc(&format!(" {d}.")));
    let consts = quote! {
        /// Number of joints.
        pub const DOF: usize = #n_lit;
        /// The model's name, as in the model file.
        pub const NAME: &'static str = #name;
        /// Joint names, base to tip.
        pub const JOINT_NAMES: [&'static str; #n_lit] = [#(#joint_names),*];
        /// The text of the model file (included, so that cargo rebuilds when it changes).
        pub const MODEL_SOURCE: &'static str = include_str!(#include);
    };
    let generated = doc(&format!(
        " Generated by `#[robot_sim::model]` from `{shown}` (`{name}`, {n} joints)."
    ));
    let mut dynamics = dynamics_impl(ident, ps, n);
    dynamics.extend(batch_impl(ident, &ps.forward_dynamics, n));
    dynamics.extend(kinematics_impl(ident, &choice.kinematics, n));
    Ok(match &opts.folded {
        None => {
            let params = format_ident!("{}Params", ident);
            let fields = model.parameters.iter().map(|p| {
                let f = rust_ident(&p.name);
                let text = match &p.doc {
                    Some(d) => format!(" {d}. Default: `{}`.", p.value_text),
                    None => format!(" Parameter `{}`. Default: `{}`.", p.name, p.value_text),
                };
                let d = doc(&text);
                quote!(#d pub #f: f64,)
            });
            let defaults = model.parameters.iter().map(|p| {
                let f = rust_ident(&p.name);
                let v = float(p.value);
                quote!(#f: #v,)
            });
            let np = Literal::usize_unsuffixed(model.parameters.len());
            let pnames = model.parameters.iter().map(|p| &p.name);
            let pfields: Vec<Ident> = model
                .parameters
                .iter()
                .map(|p| rust_ident(&p.name))
                .collect();
            let params_doc = doc(&format!(
                " Parameters of [`{ident}`], with the values of `{shown}` as defaults."
            ));
            quote! {
                #attrs
                #generated
                #desc
                #vis struct #ident {
                    /// The parameters; change them at run time, no rebuild needed.
                    pub params: #params,
                }
                #params_doc
                #[derive(Clone, Copy, Debug, PartialEq)]
                #vis struct #params {
                    #(#fields)*
                }
                impl #params {
                    /// The model file's values.
                    pub const DEFAULT: Self = Self { #(#defaults)* };
                    /// The parameter names, in the model file's order.
                    pub const NAMES: [&'static str; #np] = [#(#pnames),*];
                    /// The values, in [`Self::NAMES`] order.
                    pub const fn to_array(&self) -> [f64; #np] { [#(self.#pfields),*] }
                    /// Parameters from values in [`Self::NAMES`] order.
                    pub const fn from_array(values: [f64; #np]) -> Self {
                        let [#(#pfields),*] = values;
                        Self { #(#pfields),* }
                    }
                }
                impl ::core::default::Default for #params {
                    fn default() -> Self { Self::DEFAULT }
                }
                impl #ident {
                    #consts
                    /// An arm with these parameters.
                    pub const fn new(params: #params) -> Self { Self { params } }
                }
                impl ::core::default::Default for #ident {
                    fn default() -> Self { Self::new(#params::DEFAULT) }
                }
                #dynamics
            }
        }
        Some(_) => {
            let folded = symbols.folded.iter().map(|(n, v)| {
                let v = float(*v);
                quote!((#n, #v))
            });
            let nf = Literal::usize_unsuffixed(symbols.folded.len());
            quote! {
                #attrs
                #generated
                #desc
                /// Parameters are folded in as constants (see `PARAMS`).
                #vis struct #ident;
                impl #ident {
                    #consts
                    /// The parameter values folded into the code, by name.
                    pub const PARAMS: [(&'static str, f64); #nf] = [#(#folded),*];
                    /// The arm (all its values are constants).
                    pub const fn new() -> Self { Self }
                }
                impl ::core::default::Default for #ident {
                    fn default() -> Self { Self }
                }
                #dynamics
            }
        }
    })
}
