//! One generated function module: the output sparsity constants and the
//! straight-line function itself.

use std::collections::{BTreeMap, BTreeSet};

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{ToTokens, format_ident, quote};

use crate::doc;
use crate::error::Error;
use crate::ir::{Function, Instr, Output};
use crate::literal::{self, f64_expr};
use crate::ops::{MathFn, Op, SIN_COS, UnaryOp};

/// A function ready to emit: which registers are live, which inputs read.
pub struct Plan<'a> {
    pub function: &'a Function,
    /// Registers some output depends on; the others are dead and not emitted.
    live: Vec<bool>,
    /// Inputs read by a live instruction.
    read_inputs: Vec<bool>,
    /// Math functions called by live instructions.
    pub math: BTreeSet<MathFn>,
    /// Registers whose sine and cosine are both live: [sin, cos] registers,
    /// computed by one `math::sincos` at the first of the two.
    sin_cos: BTreeMap<usize, [usize; 2]>,
    /// Whether a live instruction trips clippy's `eq_op` (`a - a`, `a < a`).
    pub equal_operands: bool,
    /// Whether a live constant lies near a `core::f64::consts` value
    /// (clippy's `approx_constant`).
    pub near_named_constant: bool,
}

impl<'a> Plan<'a> {
    pub fn new(function: &'a Function) -> Self {
        let mut live = vec![false; function.n_work];
        for ins in function.instructions.iter().rev() {
            let needed = match ins.out() {
                Some(out) => live[out],
                None => true,
            };
            if needed {
                for a in ins.args() {
                    live[a] = true;
                }
            }
        }
        let (mut sin_of, mut cos_of) = (BTreeMap::new(), BTreeMap::new());
        for ins in &function.instructions {
            if let Instr::Unary { op, out, a } = *ins
                && live[out]
            {
                match op {
                    UnaryOp::Sin => sin_of.entry(a).or_insert(out),
                    UnaryOp::Cos => cos_of.entry(a).or_insert(out),
                    _ => continue,
                };
            }
        }
        let sin_cos = sin_of
            .iter()
            .filter_map(|(&a, &sin)| cos_of.get(&a).map(|&cos| (a, [sin, cos])))
            .collect();
        let mut plan = Plan {
            function,
            read_inputs: vec![false; function.inputs.len()],
            math: BTreeSet::new(),
            sin_cos,
            equal_operands: false,
            near_named_constant: false,
            live,
        };
        for ins in &function.instructions {
            if !plan.is_emitted(ins) {
                continue;
            }
            match *ins {
                Instr::Input { input, .. } => plan.read_inputs[input] = true,
                Instr::Unary { out, a, .. } if plan.paired(a, out) => {
                    plan.math.insert(SIN_COS);
                }
                Instr::Unary { op, .. } => plan.math.extend(Op::Unary(op).math()),
                Instr::Binary { op, a, b, .. } => {
                    plan.math.extend(Op::Binary(op).math());
                    plan.equal_operands |= a == b && op.is_eq_op_with_equal_args();
                }
                Instr::Const { value, .. } => {
                    plan.near_named_constant |= literal::is_near_named_constant(value);
                }
                Instr::Output { .. } => {}
            }
        }
        plan
    }

    /// Whether `out` is the sine or cosine of `a` computed by `sincos`.
    fn paired(&self, a: usize, out: usize) -> bool {
        self.sin_cos.get(&a).is_some_and(|pair| pair.contains(&out))
    }

    fn is_emitted(&self, ins: &Instr) -> bool {
        ins.out().is_none_or(|out| self.live[out])
    }

    pub fn n_params(&self) -> usize {
        self.function.inputs.len() + self.function.outputs.len()
    }
}

/// `N<NAME>`, the size constant of an array input.
pub fn size_const(input_name: &str) -> Ident {
    format_ident!("N{}", input_name.to_ascii_uppercase())
}

fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

fn output_const(output: &Output, suffix: &str) -> Ident {
    format_ident!("{}_{suffix}", output.name.to_ascii_uppercase())
}

/// The module file of one function (without the @generated header).
pub fn module(plan: &Plan, ir_path: &str) -> Result<TokenStream, Error> {
    let f = plan.function;
    let module_doc = doc::inner(&format!(
        "The generated `{}` function and the sparsity of its outputs, from `{ir_path}`.\n\n\
         Each work register `wN` is assigned exactly once. They are declared \
         {REGISTERS_PER_LET} at a time, `let (w0, w1, ...);`, rather than by one `let` each, \
         which would nest one debuginfo scope per register: LLVM overflows its stack on the \
         DWARF of large functions in debug builds.",
        f.name
    ));
    let math_use = (!plan.math.is_empty()).then(|| {
        quote!(
            use crate::math;
        )
    });
    let sizes = f
        .inputs
        .iter()
        .filter(|i| i.size > 1)
        .map(|i| size_const(&i.name));
    let consts = f.outputs.iter().map(output_consts);
    let function = function(plan, ir_path)?;
    Ok(quote! {
        #module_doc
        #math_use
        use crate::{#(#sizes),*};
        #(#consts)*
        #function
    })
}

fn output_consts(output: &Output) -> TokenStream {
    let name = &output.name;
    let (nrow, ncol, nnz) = (
        output_const(output, "NROW"),
        output_const(output, "NCOL"),
        output_const(output, "NNZ"),
    );
    let (colind, row) = (output_const(output, "COLIND"), output_const(output, "ROW"));
    let (nrow_v, ncol_v, nnz_v) = (
        Literal::usize_unsuffixed(output.nrow),
        Literal::usize_unsuffixed(output.ncol),
        Literal::usize_unsuffixed(output.nnz()),
    );
    let colind_v = output.colind.iter().map(|&c| Literal::usize_unsuffixed(c));
    let row_v = output.row.iter().map(|&r| Literal::usize_unsuffixed(r));
    let docs = [
        format!("Number of rows of `{name}`."),
        format!("Number of columns of `{name}`."),
        format!("Number of structural nonzeros of `{name}`: the length of its buffer."),
        format!(
            "Compressed-column pointers of `{name}`: the nonzeros of column `j` are \
             `{colind}[j]..{colind}[j + 1]`."
        ),
        format!("The row of each nonzero of `{name}`, sorted within each column."),
    ]
    .map(|text| doc::outer(&text));
    let [d_nrow, d_ncol, d_nnz, d_colind, d_row] = docs;
    quote! {
        #d_nrow
        pub const #nrow: usize = #nrow_v;
        #d_ncol
        pub const #ncol: usize = #ncol_v;
        #d_nnz
        pub const #nnz: usize = #nnz_v;
        #d_colind
        pub const #colind: [usize; #ncol + 1] = [#(#colind_v),*];
        #d_row
        pub const #row: [usize; #nnz] = [#(#row_v),*];
    }
}

fn function_doc(plan: &Plan, ir_path: &str) -> String {
    let f = plan.function;
    let n_ops = f.instructions.iter().filter(|i| i.is_op()).count();
    let outputs: Vec<String> = f
        .outputs
        .iter()
        .map(|o| format!("`{}` ({}×{}, {} nonzeros)", o.name, o.nrow, o.ncol, o.nnz()))
        .collect();
    format!(
        "{}\n\n\
         Writes the structural nonzeros of each output in compressed-column order \
         (see the `*_COLIND` and `*_ROW` constants of this module): {}.\n\n\
         Straight-line code from `{ir_path}`: {n_ops} operations (instructions other than \
         input, output and constant loads) in {} instructions.",
        f.doc.trim(),
        outputs.join(", "),
        f.instructions.len(),
    )
}

fn function(plan: &Plan, ir_path: &str) -> Result<TokenStream, Error> {
    let f = plan.function;
    let doc = doc::outer(&function_doc(plan, ir_path));
    let name = ident(&f.name);
    // A parameter the body never touches gets a `_` prefix: no unused warning.
    let param_name = |name: &str, used: bool| {
        if used {
            ident(name)
        } else {
            format_ident!("_{name}")
        }
    };
    let inputs = f
        .inputs
        .iter()
        .zip(&plan.read_inputs)
        .map(|(input, &read)| {
            let param = param_name(&input.name, read);
            if input.size == 1 {
                quote!(#param: f64)
            } else {
                let size = size_const(&input.name);
                quote!(#param: &[f64; #size])
            }
        });
    let outputs = f.outputs.iter().map(|output| {
        let param = param_name(&output.name, output.nnz() > 0);
        let nnz = output_const(output, "NNZ");
        quote!(#param: &mut [f64; #nnz])
    });
    let body = body(f, plan)?;
    Ok(quote! {
        #doc
        pub fn #name(#(#inputs,)* #(#outputs),*) {
            #(#body)*
        }
    })
}

fn register(r: usize) -> Ident {
    format_ident!("w{r}")
}

/// Registers are declared a few at a time, `let (w0, w1, ...);`, and each
/// assigned once: a `let` per register nests one debuginfo scope per
/// statement, and LLVM overflows its stack building the DWARF of the ~17 000
/// nested scopes of the fused function in debug builds. Eight names fit on
/// one line.
pub const REGISTERS_PER_LET: usize = 8;

/// One statement of the body: a store into an output, or an assignment
/// to one register or (`sincos`) two.
enum Statement {
    Store(TokenStream),
    Assign(Vec<usize>, TokenStream),
}

/// The statements in instruction order; the second of a sine-cosine pair
/// is assigned with the first.
fn statements(f: &Function, plan: &Plan) -> Result<Vec<Statement>, Error> {
    let mut statements = Vec::with_capacity(f.instructions.len());
    let mut paired_done = BTreeSet::new();
    for ins in f.instructions.iter().filter(|ins| plan.is_emitted(ins)) {
        statements.push(match *ins {
            Instr::Output { arg, output, nz } => {
                let (arg, name) = (register(arg), ident(&f.outputs[output].name));
                let nz = Literal::usize_unsuffixed(nz);
                Statement::Store(quote!(#name[#nz] = #arg;))
            }
            Instr::Unary { out, a, .. } if plan.paired(a, out) => {
                if !paired_done.insert(a) {
                    continue;
                }
                let pair = plan.sin_cos[&a];
                let arg = register(a);
                Statement::Assign(pair.to_vec(), quote!(math::sincos(#arg)))
            }
            _ => match ins.out() {
                Some(out) => Statement::Assign(vec![out], value(f, ins)?),
                None => continue,
            },
        });
    }
    Ok(statements)
}

/// The body: each statement in order, register declarations before the
/// first assignment of each group.
fn body(f: &Function, plan: &Plan) -> Result<Vec<TokenStream>, Error> {
    let statements = statements(f, plan)?;
    let written: Vec<usize> = statements
        .iter()
        .flat_map(|s| match s {
            Statement::Assign(outs, _) => outs.clone(),
            Statement::Store(_) => vec![],
        })
        .collect();
    let mut groups = written.chunks(REGISTERS_PER_LET);
    let mut n_written = 0;
    let mut body = Vec::with_capacity(statements.len() + written.len() / REGISTERS_PER_LET + 1);
    for statement in statements {
        let (outs, value) = match statement {
            Statement::Store(store) => {
                body.push(store);
                continue;
            }
            Statement::Assign(outs, value) => (outs, value),
        };
        let mut declared: Vec<&[usize]> = Vec::new();
        for _ in &outs {
            if n_written % REGISTERS_PER_LET == 0 {
                declared.push(groups.next().unwrap_or_default());
            }
            n_written += 1;
        }
        let names: Vec<Ident> = outs.iter().map(|&r| register(r)).collect();
        // A group of one (the last) assigned alone: a plain `let`, not `let (w5);`.
        if let ([[only]], [out]) = (declared.as_slice(), names.as_slice())
            && register(*only) == *out
        {
            body.push(quote!(let #out = #value;));
            continue;
        }
        for group in declared {
            let group: Vec<Ident> = group.iter().map(|&r| register(r)).collect();
            body.push(match group.as_slice() {
                [one] => quote!(let #one;),
                _ => quote!(let (#(#group),*);),
            });
        }
        body.push(match names.as_slice() {
            [out] => quote!(#out = #value;),
            _ => quote!((#(#names),*) = #value;),
        });
    }
    Ok(body)
}

/// The value an instruction assigns to its register (empty for an output
/// store). Indices are constants into fixed-size arrays, so rustc checks
/// them at compile time.
fn value(f: &Function, ins: &Instr) -> Result<TokenStream, Error> {
    Ok(match *ins {
        Instr::Input { input, nz, .. } => {
            let input = &f.inputs[input];
            let name = ident(&input.name);
            if input.size == 1 {
                quote!(#name)
            } else {
                let nz = Literal::usize_unsuffixed(nz);
                quote!(#name[#nz])
            }
        }
        Instr::Output { .. } => TokenStream::new(),
        Instr::Const { value, .. } => f64_expr(value)?,
        Instr::Unary { op, a, .. } => op.expr(&register(a).into_token_stream()),
        Instr::Binary { op, a, b, .. } => op.expr(
            &register(a).into_token_stream(),
            &register(b).into_token_stream(),
        ),
    })
}
