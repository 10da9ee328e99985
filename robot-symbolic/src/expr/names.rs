//! What printing and parsing need to know of a symbol table: names by id and ids by name.
//!
//! The canonical form itself only holds ids ([`Var::Param`], [`Angle::Const`], joint
//! indices). [`Printer`](super::Printer) and [`Expr::parse`](super::Expr::parse) take the
//! names through this trait, so that this module does not depend on the table that
//! implements it ([`crate::symbols::Symbols`]).

use super::{Angle, Var};

/// A joint variable: an angle of the trigonometric basis or a polynomial variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointVar {
    /// Revolute joint angle.
    Angle(Angle),
    /// Prismatic joint position.
    Var(Var),
}

/// The names of an expression's symbols, constant angles and joints.
pub trait Names {
    /// Number of joints.
    fn dof(&self) -> usize;

    /// The variable of joint `i` (0-based): an angle (revolute) or a position (prismatic).
    fn joint_var(&self, i: usize) -> JointVar;

    /// The printed name of symbol `id` ([`Var::Param`]).
    fn symbol_name(&self, id: u16) -> &str;

    /// The printed name of constant angle `id` ([`Angle::Const`]).
    fn const_angle_name(&self, id: u16) -> &str;

    /// The id of the symbol named `name`.
    fn find_symbol(&self, name: &str) -> Option<u16>;

    /// The id of the constant angle named `name`.
    fn find_const_angle(&self, name: &str) -> Option<u16>;
}
