//! The IR's ops and the Rust expression each becomes, with exactly the IEEE
//! semantics of CasADi's C output (codegen/IR.md): no contraction (never
//! `mul_add`), C truthiness (NaN is true), C `fmin`/`fmax`/`fmod`.

use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;

/// A math function of the emitted `math` module: `libm::<name>` by default,
/// the std method under the `std` feature.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct MathFn {
    /// The name in `math` and in `libm`.
    pub name: &'static str,
    /// Takes `(x, y)` rather than `(x)`.
    pub binary: bool,
    /// What it calls under the `std` feature.
    pub with_std: WithStd,
    /// Returns `(f64, f64)` rather than `f64`.
    pub pair: bool,
}

/// The sine and cosine of one argument in one call (`libm::sincos`, std's
/// `sin_cos`): one argument reduction instead of two. `libm::sincos` runs
/// the same kernels as `libm::sin` and `libm::cos` (the same bits), std's
/// `sin_cos` is `(sin, cos)`.
pub const SIN_COS: MathFn = MathFn {
    name: "sincos",
    binary: false,
    with_std: WithStd::Method("sin_cos"),
    pair: true,
};

/// `x * y + z` rounded once (`f64::mul_add`) where the build has the
/// instruction for it, `std` and `target_feature = "fma"`; `x * y + z`, two
/// roundings, everywhere else, so that a build without both gives the same
/// bits on every target. `core` has no `mul_add`, `libm::fma` picks its code
/// at run time through a function pointer, and `core::arch`'s intrinsics
/// need `unsafe` (or `#[target_feature]` on every caller): std is the only
/// safe route to the instruction.
pub const FMA: MathFn = MathFn {
    name: "fma",
    binary: false,
    with_std: WithStd::MulAdd,
    pair: false,
};

/// The cfg under which [`FMA`] rounds once.
pub const FUSED: &str = "all(feature = \"std\", target_feature = \"fma\")";

/// What a [`MathFn`] calls when the `std` feature is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum WithStd {
    /// `x.method()` or `x.method(y)`.
    Method(&'static str),
    /// `x % y`, which is C `fmod` (the remainder truncated toward zero).
    Rem,
    /// std has no such method (`erf`): libm either way.
    Libm,
    /// [`FMA`]: its own cfg, not the `std` feature alone.
    MulAdd,
}

const fn math(name: &'static str, binary: bool, with_std: WithStd) -> MathFn {
    MathFn {
        name,
        binary,
        with_std,
        pair: false,
    }
}

macro_rules! ops {
    (
        $(#[$doc:meta])*
        $enum:ident { $($(#[$variant_doc:meta])* $variant:ident = $name:literal,)* }
    ) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $enum {
            $($(#[$variant_doc])* $variant,)*
        }

        impl $enum {
            /// Every op, in declaration order.
            pub const ALL: &[$enum] = &[$($enum::$variant,)*];

            /// The CasADi name used in the IR, e.g. `OP_ADD`.
            pub fn name(self) -> &'static str {
                match self {
                    $($enum::$variant => $name,)*
                }
            }
        }
    };
}

ops!(
    /// An op of one argument `a` (codegen/IR.md).
    UnaryOp {
        /// `a`, copied.
        Assign = "OP_ASSIGN",
        /// `-a`.
        Neg = "OP_NEG",
        /// `a * a`.
        Sq = "OP_SQ",
        /// `a + a`.
        Twice = "OP_TWICE",
        /// `1 / a`.
        Inv = "OP_INV",
        /// `sqrt(a)`.
        Sqrt = "OP_SQRT",
        /// `exp(a)`.
        Exp = "OP_EXP",
        /// `ln(a)`.
        Log = "OP_LOG",
        /// `sin(a)`, `a` in radians.
        Sin = "OP_SIN",
        /// `cos(a)`, `a` in radians.
        Cos = "OP_COS",
        /// `tan(a)`, `a` in radians.
        Tan = "OP_TAN",
        /// `asin(a)`, in radians.
        Asin = "OP_ASIN",
        /// `acos(a)`, in radians.
        Acos = "OP_ACOS",
        /// `atan(a)`, in radians.
        Atan = "OP_ATAN",
        /// `sinh(a)`.
        Sinh = "OP_SINH",
        /// `cosh(a)`.
        Cosh = "OP_COSH",
        /// `tanh(a)`.
        Tanh = "OP_TANH",
        /// `asinh(a)`.
        Asinh = "OP_ASINH",
        /// `acosh(a)`.
        Acosh = "OP_ACOSH",
        /// `atanh(a)`.
        Atanh = "OP_ATANH",
        /// `|a|`.
        Fabs = "OP_FABS",
        /// `a` rounded down to an integer.
        Floor = "OP_FLOOR",
        /// `a` rounded up to an integer.
        Ceil = "OP_CEIL",
        /// -1 if `a < 0`, 1 if `a > 0`, else `a` (keeps 0 and NaN).
        Sign = "OP_SIGN",
        /// 1.0 if `a == 0`, else 0.0.
        Not = "OP_NOT",
        /// The error function `erf(a)`.
        Erf = "OP_ERF",
        /// `ln(1 + a)`, accurate for small `a`.
        Log1p = "OP_LOG1P",
        /// `exp(a) - 1`, accurate for small `a`.
        Expm1 = "OP_EXPM1",
    }
);

ops!(
    /// An op of two arguments `a`, `b` (codegen/IR.md).
    BinaryOp {
        /// `a + b`.
        Add = "OP_ADD",
        /// `a - b`.
        Sub = "OP_SUB",
        /// `a * b`.
        Mul = "OP_MUL",
        /// `a / b`.
        Div = "OP_DIV",
        /// `pow(a, b)`.
        Pow = "OP_POW",
        /// `pow(a, b)`, `b` a constant in CasADi's graph.
        Constpow = "OP_CONSTPOW",
        /// `atan2(a, b)`, the angle of `(b, a)` in radians.
        Atan2 = "OP_ATAN2",
        /// C `fmin(a, b)`: the smaller, a NaN argument ignored.
        Fmin = "OP_FMIN",
        /// C `fmax(a, b)`: the larger, a NaN argument ignored.
        Fmax = "OP_FMAX",
        /// C `fmod(a, b)`: the remainder truncated toward zero.
        Fmod = "OP_FMOD",
        /// C `copysign(a, b)`: `|a|` with the sign of `b`.
        Copysign = "OP_COPYSIGN",
        /// C `hypot(a, b)`: `sqrt(a^2 + b^2)` without overflow.
        Hypot = "OP_HYPOT",
        /// 1.0 if `a < b`, else 0.0.
        Lt = "OP_LT",
        /// 1.0 if `a <= b`, else 0.0.
        Le = "OP_LE",
        /// 1.0 if `a == b`, else 0.0.
        Eq = "OP_EQ",
        /// 1.0 if `a != b`, else 0.0.
        Ne = "OP_NE",
        /// 1.0 if `a != 0` and `b != 0`, else 0.0.
        And = "OP_AND",
        /// 1.0 if `a != 0` or `b != 0`, else 0.0.
        Or = "OP_OR",
        /// `b` if `a != 0` (NaN counts as true), else 0.0.
        IfElseZero = "OP_IF_ELSE_ZERO",
    }
);

/// An arithmetic op of the IR, by arity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Op {
    /// An op of one argument.
    Unary(UnaryOp),
    /// An op of two arguments.
    Binary(BinaryOp),
}

impl Op {
    /// The op of a CasADi name; `None` for anything IR.md does not list
    /// (including OP_INPUT, OP_OUTPUT and OP_CONST, which are not arithmetic).
    pub fn from_name(name: &str) -> Option<Op> {
        let unary = UnaryOp::ALL.iter().find(|op| op.name() == name);
        let binary = BinaryOp::ALL.iter().find(|op| op.name() == name);
        unary
            .map(|&op| Op::Unary(op))
            .or_else(|| binary.map(|&op| Op::Binary(op)))
    }

    /// The CasADi name used in the IR, e.g. `OP_ADD`.
    pub fn name(self) -> &'static str {
        match self {
            Op::Unary(op) => op.name(),
            Op::Binary(op) => op.name(),
        }
    }

    /// How many arguments it takes: 1 or 2.
    pub fn arity(self) -> usize {
        match self {
            Op::Unary(_) => 1,
            Op::Binary(_) => 2,
        }
    }

    /// The `math` function this op calls, if any.
    pub fn math(self) -> Option<MathFn> {
        match self {
            Op::Unary(op) => op.math(),
            Op::Binary(op) => op.math(),
        }
    }
}

impl UnaryOp {
    /// The `math` function this op calls, if any.
    pub fn math(self) -> Option<MathFn> {
        use UnaryOp::*;
        use WithStd::{Libm, Method};
        let (name, with_std) = match self {
            Assign | Neg | Sq | Twice | Inv | Sign | Not => return None,
            Sqrt => ("sqrt", Method("sqrt")),
            Exp => ("exp", Method("exp")),
            Log => ("log", Method("ln")),
            Sin => ("sin", Method("sin")),
            Cos => ("cos", Method("cos")),
            Tan => ("tan", Method("tan")),
            Asin => ("asin", Method("asin")),
            Acos => ("acos", Method("acos")),
            Atan => ("atan", Method("atan")),
            Sinh => ("sinh", Method("sinh")),
            Cosh => ("cosh", Method("cosh")),
            Tanh => ("tanh", Method("tanh")),
            Asinh => ("asinh", Method("asinh")),
            Acosh => ("acosh", Method("acosh")),
            Atanh => ("atanh", Method("atanh")),
            Fabs => ("fabs", Method("abs")),
            Floor => ("floor", Method("floor")),
            Ceil => ("ceil", Method("ceil")),
            Erf => ("erf", Libm),
            Log1p => ("log1p", Method("ln_1p")),
            Expm1 => ("expm1", Method("exp_m1")),
        };
        Some(math(name, false, with_std))
    }

    /// The expression for `op(a)`; `a` is a plain identifier, so no
    /// parentheses are needed.
    pub fn expr(self, a: &TokenStream) -> TokenStream {
        use UnaryOp::*;
        match self {
            Assign => quote!(#a),
            Neg => quote!(-#a),
            Sq => quote!(#a * #a),
            Twice => quote!(#a + #a),
            Inv => quote!(1.0 / #a),
            // CasADi's casadi_sign: keeps 0, -0 and NaN.
            Sign => quote!(if #a < 0.0 { -1.0 } else if #a > 0.0 { 1.0 } else { #a }),
            // C `!a`: NaN is true, so !NaN is 0.
            Not => quote!(if #a == 0.0 { 1.0 } else { 0.0 }),
            _ => call(self.math(), &[a]),
        }
    }
}

impl BinaryOp {
    /// The `math` function this op calls, if any.
    pub fn math(self) -> Option<MathFn> {
        use BinaryOp::*;
        use WithStd::{Method, Rem};
        let (name, with_std) = match self {
            Add | Sub | Mul | Div | Lt | Le | Eq | Ne | And | Or | IfElseZero => return None,
            Pow | Constpow => ("pow", Method("powf")),
            Atan2 => ("atan2", Method("atan2")),
            // Both return the other operand when one is NaN, like C.
            Fmin => ("fmin", Method("min")),
            Fmax => ("fmax", Method("max")),
            Fmod => ("fmod", Rem),
            Copysign => ("copysign", Method("copysign")),
            Hypot => ("hypot", Method("hypot")),
        };
        Some(math(name, true, with_std))
    }

    /// The expression for `op(a, b)`; `a` and `b` are plain identifiers.
    pub fn expr(self, a: &TokenStream, b: &TokenStream) -> TokenStream {
        use BinaryOp::*;
        match self {
            Add => quote!(#a + #b),
            Sub => quote!(#a - #b),
            Mul => quote!(#a * #b),
            Div => quote!(#a / #b),
            Lt => quote!(if #a < #b { 1.0 } else { 0.0 }),
            Le => quote!(if #a <= #b { 1.0 } else { 0.0 }),
            Eq => quote!(if #a == #b { 1.0 } else { 0.0 }),
            Ne => quote!(if #a != #b { 1.0 } else { 0.0 }),
            // C `a && b` and `a || b` on doubles: nonzero (NaN included) is true.
            And => quote!(if #a != 0.0 && #b != 0.0 { 1.0 } else { 0.0 }),
            Or => quote!(if #a != 0.0 || #b != 0.0 { 1.0 } else { 0.0 }),
            // CasADi's if_else_zero: `a ? b : 0`.
            IfElseZero => quote!(if #a != 0.0 { #b } else { 0.0 }),
            _ => call(self.math(), &[a, b]),
        }
    }

    /// Whether `op(a, a)` trips clippy's deny-by-default `eq_op` lint.
    pub fn is_eq_op_with_equal_args(self) -> bool {
        use BinaryOp::*;
        matches!(self, Sub | Div | Lt | Le | Eq | Ne | And | Or)
    }
}

/// `math::name(args)`. Only reached for ops whose `math()` is `Some` (the
/// expression table test covers every op).
fn call(math: Option<MathFn>, args: &[&TokenStream]) -> TokenStream {
    let name = Ident::new(
        math.map_or("missing_math_fn", |m| m.name),
        Span::call_site(),
    );
    quote!(math::#name(#(#args),*))
}

impl MathFn {
    /// The definitions of this function in the `math` module: one body per
    /// feature setting (one only when std has no method for it).
    pub fn definitions(self) -> TokenStream {
        let name = Ident::new(self.name, Span::call_site());
        if self.with_std == WithStd::MulAdd {
            let fused: TokenStream = FUSED.parse().unwrap_or_default();
            return quote! {
                #[cfg(#fused)]
                #[inline(always)]
                pub(crate) fn #name(x: f64, y: f64, z: f64) -> f64 {
                    x.mul_add(y, z)
                }
                #[cfg(not(#fused))]
                #[inline(always)]
                pub(crate) fn #name(x: f64, y: f64, z: f64) -> f64 {
                    x * y + z
                }
            };
        }
        let (params, libm_args) = if self.binary {
            (quote!(x: f64, y: f64), quote!(x, y))
        } else {
            (quote!(x: f64), quote!(x))
        };
        let ret = if self.pair {
            quote!((f64, f64))
        } else {
            quote!(f64)
        };
        let libm_body = quote!(libm::#name(#libm_args));
        let std_body = match self.with_std {
            WithStd::Method(method) => {
                let method = Ident::new(method, Span::call_site());
                if self.binary {
                    quote!(x.#method(y))
                } else {
                    quote!(x.#method())
                }
            }
            WithStd::Rem => quote!(x % y),
            WithStd::Libm | WithStd::MulAdd => {
                return quote! {
                    #[inline(always)]
                    pub(crate) fn #name(#params) -> #ret {
                        #libm_body
                    }
                };
            }
        };
        quote! {
            #[cfg(feature = "std")]
            #[inline(always)]
            pub(crate) fn #name(#params) -> #ret {
                #std_body
            }
            #[cfg(not(feature = "std"))]
            #[inline(always)]
            pub(crate) fn #name(#params) -> #ret {
                #libm_body
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unary(op: UnaryOp) -> String {
        op.expr(&quote!(a)).to_string()
    }

    fn binary(op: BinaryOp) -> String {
        op.expr(&quote!(a), &quote!(b)).to_string()
    }

    /// Every op, its expression as tokens: the semantics table of IR.md.
    #[test]
    fn expression_table() {
        use BinaryOp as B;
        use UnaryOp as U;
        let unary_table = [
            (U::Assign, "a"),
            (U::Neg, "- a"),
            (U::Sq, "a * a"),
            (U::Twice, "a + a"),
            (U::Inv, "1.0 / a"),
            (U::Sqrt, "math :: sqrt (a)"),
            (U::Exp, "math :: exp (a)"),
            (U::Log, "math :: log (a)"),
            (U::Sin, "math :: sin (a)"),
            (U::Cos, "math :: cos (a)"),
            (U::Tan, "math :: tan (a)"),
            (U::Asin, "math :: asin (a)"),
            (U::Acos, "math :: acos (a)"),
            (U::Atan, "math :: atan (a)"),
            (U::Sinh, "math :: sinh (a)"),
            (U::Cosh, "math :: cosh (a)"),
            (U::Tanh, "math :: tanh (a)"),
            (U::Asinh, "math :: asinh (a)"),
            (U::Acosh, "math :: acosh (a)"),
            (U::Atanh, "math :: atanh (a)"),
            (U::Fabs, "math :: fabs (a)"),
            (U::Floor, "math :: floor (a)"),
            (U::Ceil, "math :: ceil (a)"),
            (
                U::Sign,
                "if a < 0.0 { - 1.0 } else if a > 0.0 { 1.0 } else { a }",
            ),
            (U::Not, "if a == 0.0 { 1.0 } else { 0.0 }"),
            (U::Erf, "math :: erf (a)"),
            (U::Log1p, "math :: log1p (a)"),
            (U::Expm1, "math :: expm1 (a)"),
        ];
        let binary_table = [
            (B::Add, "a + b"),
            (B::Sub, "a - b"),
            (B::Mul, "a * b"),
            (B::Div, "a / b"),
            (B::Pow, "math :: pow (a , b)"),
            (B::Constpow, "math :: pow (a , b)"),
            (B::Atan2, "math :: atan2 (a , b)"),
            (B::Fmin, "math :: fmin (a , b)"),
            (B::Fmax, "math :: fmax (a , b)"),
            (B::Fmod, "math :: fmod (a , b)"),
            (B::Copysign, "math :: copysign (a , b)"),
            (B::Hypot, "math :: hypot (a , b)"),
            (B::Lt, "if a < b { 1.0 } else { 0.0 }"),
            (B::Le, "if a <= b { 1.0 } else { 0.0 }"),
            (B::Eq, "if a == b { 1.0 } else { 0.0 }"),
            (B::Ne, "if a != b { 1.0 } else { 0.0 }"),
            (B::And, "if a != 0.0 && b != 0.0 { 1.0 } else { 0.0 }"),
            (B::Or, "if a != 0.0 || b != 0.0 { 1.0 } else { 0.0 }"),
            (B::IfElseZero, "if a != 0.0 { b } else { 0.0 }"),
        ];
        assert_eq!(unary_table.len(), UnaryOp::ALL.len());
        assert_eq!(binary_table.len(), BinaryOp::ALL.len());
        for (op, expected) in unary_table {
            assert_eq!(unary(op), expected, "{}", op.name());
        }
        for (op, expected) in binary_table {
            assert_eq!(binary(op), expected, "{}", op.name());
        }
    }

    #[test]
    fn names_round_trip() {
        for &op in UnaryOp::ALL {
            assert_eq!(Op::from_name(op.name()), Some(Op::Unary(op)));
        }
        for &op in BinaryOp::ALL {
            assert_eq!(Op::from_name(op.name()), Some(Op::Binary(op)));
        }
        for name in ["OP_INPUT", "OP_OUTPUT", "OP_CONST", "OP_CALL", "op_add", ""] {
            assert_eq!(Op::from_name(name), None, "{name}");
        }
    }

    #[test]
    fn math_definitions() {
        let sin = UnaryOp::Sin.math().map(MathFn::definitions);
        let expected = "# [cfg (feature = \"std\")] # [inline (always)] \
             pub (crate) fn sin (x : f64) -> f64 { x . sin () } \
             # [cfg (not (feature = \"std\"))] # [inline (always)] \
             pub (crate) fn sin (x : f64) -> f64 { libm :: sin (x) }";
        assert_eq!(sin.map(|t| t.to_string()).as_deref(), Some(expected));
        let fmod = BinaryOp::Fmod.math().map(MathFn::definitions);
        assert!(fmod.is_some_and(|t| t.to_string().contains("{ x % y }")));
        let erf = UnaryOp::Erf.math().map(MathFn::definitions);
        let expected =
            "# [inline (always)] pub (crate) fn erf (x : f64) -> f64 { libm :: erf (x) }";
        assert_eq!(erf.map(|t| t.to_string()).as_deref(), Some(expected));
    }
}
