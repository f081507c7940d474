//! The static back-end: Rust source with fixed-size `nalgebra` matrices, specialised to the
//! structure of each model (structural zeros dropped, symmetric entries written once,
//! trigonometric factors computed once per function).

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::error::Error;
use crate::ir::{Param, ParamKind};
use crate::symbolic::{Monomial, PolyMatrix, Var};
use crate::technique::SymbolicModel;

/// Options of the emitter.
#[derive(Debug, Clone, Default)]
pub struct EmitOptions {
    /// Shown in the `@generated` header (e.g. `specs/secaflex.toml`).
    pub source_name: String,
    /// If set, the file ends with `name! { (module, n, n-1, n-2, inputs, outputs, flexible) … }` so that
    /// the host crate can register every model with its sizes.
    pub callback_macro: Option<String>,
    /// Call `libm::sin` / `libm::cos` instead of the `f64` methods, so that the code builds
    /// in a `#![no_std]` crate (which then depends on `libm`).
    pub libm: bool,
    /// Parameters folded into the generated code as build-time constants (their spec values),
    /// by index into the arm's parameters: they leave `Params` and are listed in `BUILD_TIME`.
    pub build_time: Vec<usize>,
}

fn lit(x: f64) -> Literal {
    Literal::f64_unsuffixed(x)
}

fn param_ident(p: &Param) -> proc_macro2::Ident {
    format_ident!("{}", p.ident)
}

fn trig_idents(p: &Param) -> (proc_macro2::Ident, proc_macro2::Ident) {
    (
        format_ident!("s_{}", p.ident),
        format_ident!("c_{}", p.ident),
    )
}

/// Tokens of one factor `v`.
fn var_tokens(v: Var, alone: bool, params: &[Param]) -> TokenStream {
    match v {
        Var::Param(id) => {
            let i = param_ident(&params[id.0]);
            quote!(p.#i)
        }
        Var::Cos(id) => {
            let (_, c) = trig_idents(&params[id.0]);
            quote!(#c)
        }
        Var::Sin(id) => {
            let (s, _) = trig_idents(&params[id.0]);
            quote!(#s)
        }
        Var::Series(a, b) => {
            let (a, b) = (param_ident(&params[a.0]), param_ident(&params[b.0]));
            if alone {
                // Alone in its term: no parentheses needed around the quotient.
                quote!(p.#a * p.#b / (p.#a + p.#b))
            } else {
                quote!((p.#a * p.#b / (p.#a + p.#b)))
            }
        }
    }
}

fn monomial_tokens(m: &Monomial, params: &[Param]) -> Vec<TokenStream> {
    let mut factors = Vec::new();
    for &(v, pow) in &m.0 {
        let f = var_tokens(v, m.0.len() == 1 && pow == 1, params);
        for _ in 0..pow {
            factors.push(f.clone());
        }
    }
    factors
}

/// `c0 * p.a + c1 * p.b * c_theta2 - …`: a flat sum of terms.
fn flat_sum_tokens(terms: &[(Monomial, f64)], params: &[Param]) -> TokenStream {
    let mut out = TokenStream::new();
    for (i, (m, c)) in terms.iter().enumerate() {
        let mut factors = monomial_tokens(m, params);
        let mag = c.abs();
        if mag != 1.0 || factors.is_empty() {
            let l = lit(mag);
            factors.insert(0, quote!(#l));
        }
        let mut term = TokenStream::new();
        for (k, f) in factors.into_iter().enumerate() {
            if k > 0 {
                term.extend(quote!(*));
            }
            term.extend(f);
        }
        out.extend(match (i, *c < 0.0) {
            (0, false) => term,
            (0, true) => quote!(-#term),
            (_, false) => quote!(+ #term),
            (_, true) => quote!(- #term),
        });
    }
    out
}

/// `m / v` for a monomial containing `v`.
fn divide(m: &Monomial, v: Var) -> Monomial {
    Monomial(
        m.0.iter()
            .filter_map(|&(w, pow)| match (w == v, pow) {
                (true, 1) => None,
                (true, _) => Some((w, pow - 1)),
                (false, _) => Some((w, pow)),
            })
            .collect(),
    )
}

/// The variable to factor out of `terms` next: trigonometric factors first (so that an entry
/// reads `a + c_θ·b + s_θ·c`), then the factor shared by most terms; `None` when no factor is
/// shared by two terms.
fn pivot(terms: &[(Monomial, f64)]) -> Option<Var> {
    let mut counts: Vec<(Var, usize)> = Vec::new();
    for (m, _) in terms {
        for &(v, _) in &m.0 {
            match counts.iter_mut().find(|e| e.0 == v) {
                Some(e) => e.1 += 1,
                None => counts.push((v, 1)),
            }
        }
    }
    let trig = |v: Var| matches!(v, Var::Cos(_) | Var::Sin(_));
    counts
        .into_iter()
        .filter(|&(_, n)| n >= 2)
        // Most terms first; ties to the first in the monomial order (deterministic).
        .max_by(|a, b| {
            (trig(a.0), a.1, std::cmp::Reverse(a.0)).cmp(&(trig(b.0), b.1, std::cmp::Reverse(b.0)))
        })
        .map(|(v, _)| v)
}

/// One entry in nested (multivariate Horner) form: `v · (…) + (…)` with `v` the factor shared
/// by most terms, recursively. Fewer multiplications than the expanded sum, the same value to
/// round-off (tests compare the generated code with the evaluator, which reads the expanded
/// polynomial). Returns the tokens and whether they are a sum (to parenthesise as a factor).
fn nested_tokens(terms: &[(Monomial, f64)], params: &[Param]) -> (TokenStream, bool) {
    let Some(v) = pivot(terms) else {
        return (flat_sum_tokens(terms, params), terms.len() > 1);
    };
    let (with, rest): (Vec<_>, Vec<_>) = terms
        .iter()
        .cloned()
        .partition(|(m, _)| m.0.iter().any(|&(w, _)| w == v));
    let inner: Vec<(Monomial, f64)> = with.iter().map(|(m, c)| (divide(m, v), *c)).collect();
    let f = var_tokens(v, false, params);
    let (inner_tokens, inner_sum) = nested_tokens(&inner, params);
    let product = if inner_sum {
        quote!(#f * (#inner_tokens))
    } else {
        quote!(#f * #inner_tokens)
    };
    if rest.is_empty() {
        return (product, false);
    }
    let (rest_tokens, _) = nested_tokens(&rest, params);
    (quote!(#product + #rest_tokens), true)
}

/// One entry, in nested form (see [`nested_tokens`]).
fn poly_tokens(poly: &crate::symbolic::Poly, params: &[Param]) -> TokenStream {
    let terms: Vec<(Monomial, f64)> = poly.terms().map(|(m, c)| (m.clone(), c)).collect();
    nested_tokens(&terms, params).0
}

/// The angle parameters whose sine or cosine an entry uses: `(id, uses_sin, uses_cos)`.
fn uses_angle(m: &PolyMatrix) -> Vec<(usize, bool, bool)> {
    let mut out: Vec<(usize, bool, bool)> = Vec::new();
    for v in m
        .data
        .iter()
        .flat_map(|p| p.terms().flat_map(|(mo, _)| mo.0.iter().map(|(v, _)| *v)))
    {
        let (id, sin) = match v {
            Var::Sin(id) => (id.0, true),
            Var::Cos(id) => (id.0, false),
            Var::Param(_) | Var::Series(..) => continue,
        };
        match out.iter_mut().find(|e| e.0 == id) {
            Some(e) => {
                e.1 |= sin;
                e.2 |= !sin;
            }
            None => out.push((id, sin, !sin)),
        }
    }
    out.sort_unstable();
    out
}

/// `let c_x = …; let s_x = …;` for the angles `m` uses.
fn trig_tokens(m: &PolyMatrix, params: &[Param], libm: bool) -> Vec<TokenStream> {
    uses_angle(m)
        .into_iter()
        .map(|(id, sin, cos)| {
            let p = &params[id];
            let (s, cn) = trig_idents(p);
            let i = param_ident(p);
            match (sin, cos, libm) {
                (true, true, false) => quote!(let (#s, #cn) = p.#i.sin_cos();),
                (true, false, false) => quote!(let #s = p.#i.sin();),
                (_, _, false) => quote!(let #cn = p.#i.cos();),
                (true, true, true) => {
                    quote!(let (#s, #cn) = (libm::sin(p.#i), libm::cos(p.#i));)
                }
                (true, false, true) => quote!(let #s = libm::sin(p.#i);),
                (_, _, true) => quote!(let #cn = libm::cos(p.#i);),
            }
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn matrix_fn(
    name: &str,
    doc: &str,
    m: &PolyMatrix,
    symmetric: bool,
    row_names: &[String],
    col_names: &[String],
    params: &[Param],
    libm: bool,
) -> TokenStream {
    let fname = format_ident!("{name}");
    let (r, c) = (m.rows, m.cols);
    let trig = trig_tokens(m, params, libm);
    let mut stmts = Vec::new();
    for (i, row_name) in row_names.iter().enumerate().take(r) {
        for (j, col_name) in col_names.iter().enumerate().take(c) {
            let e = m.get(i, j);
            if e.is_zero() {
                continue;
            }
            if symmetric && j < i {
                continue;
            }
            let doc_line = format!(" {row_name} × {col_name}");
            let val = poly_tokens(e, params);
            let (li, lj) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
            stmts.push(quote! {
                __modelgen_comment!(#doc_line);
                m[(#li, #lj)] = #val;
            });
            if symmetric && j > i {
                stmts.push(quote! { m[(#lj, #li)] = m[(#li, #lj)]; });
            }
        }
    }
    let (rl, cl) = (Literal::usize_unsuffixed(r), Literal::usize_unsuffixed(c));
    let uses_p = m
        .data
        .iter()
        .any(|e| e.terms().any(|(mo, _)| !mo.0.is_empty()));
    let unused = if uses_p { quote!() } else { quote!(let _ = p;) };
    let mutability = if stmts.is_empty() {
        quote!()
    } else {
        quote!(mut)
    };
    quote! {
        #[doc = #doc]
        #[inline]
        pub fn #fname(p: &Params) -> SMatrix<f64, #rl, #cl> {
            #unused
            #(#trig)*
            let #mutability m = SMatrix::<f64, #rl, #cl>::zeros();
            #(#stmts)*
            m
        }
    }
}

fn params_tokens(params: &[Param], arm: &str, source: &str) -> TokenStream {
    let n = Literal::usize_unsuffixed(params.len());
    let fields = params.iter().map(|p| {
        let i = param_ident(p);
        let shown = if p.kind == ParamKind::Angle {
            format!("{} deg", p.default.to_degrees())
        } else {
            format!("{} {}", p.default, p.kind.unit())
        };
        let doc = format!(
            " `{}`: {}, {} (spec: {shown}).",
            p.name,
            p.doc,
            p.kind.unit()
        );
        quote! { #[doc = #doc] pub #i: f64, }
    });
    let defaults = params.iter().map(|p| {
        let i = param_ident(p);
        let v = lit(p.default);
        quote!(#i: #v,)
    });
    let names = params.iter().map(|p| p.name.as_str());
    let gets = params.iter().map(|p| {
        let i = param_ident(p);
        let nm = p.name.as_str();
        quote!(#nm => Some(self.#i),)
    });
    let sets = params.iter().map(|p| {
        let i = param_ident(p);
        let nm = p.name.as_str();
        quote!(#nm => self.#i = value,)
    });
    let values = params.iter().map(|p| {
        let i = param_ident(p);
        quote!(self.#i)
    });
    let doc = format!(
        " Runtime parameters of the `{arm}` models, SI units; `Default` is the spec ({source})."
    );
    quote! {
        #[doc = #doc]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Params { #(#fields)* }

        impl Default for Params {
            fn default() -> Self { Params { #(#defaults)* } }
        }

        impl Params {
            /// Dotted names of the parameters, in declaration order (as `--set` takes them).
            pub const NAMES: [&'static str; #n] = [#(#names),*];

            /// The value of a parameter by its dotted name.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name { #(#gets)* _ => None }
            }

            /// Sets a parameter by its dotted name; false if there is no such parameter.
            pub fn set(&mut self, name: &str, value: f64) -> bool {
                match name { #(#sets)* _ => return false }
                true
            }

            /// All values in declaration order.
            pub fn values(&self) -> [f64; #n] { [#(#values),*] }
        }
    }
}

/// `BUILD_TIME`: the parameters folded into the generated code, with the values used.
fn build_time_tokens(params: &[Param], build_time: &[usize]) -> TokenStream {
    let entries: Vec<TokenStream> = build_time
        .iter()
        .map(|&i| {
            let (name, v) = (params[i].name.as_str(), lit(params[i].default));
            quote!((#name, #v))
        })
        .collect();
    let n = Literal::usize_unsuffixed(entries.len());
    quote! {
        /// Parameters fixed at build time in these models (dotted name, SI value from the spec):
        /// the geometry. To vary one, evaluate the spec with the runtime evaluator.
        pub const BUILD_TIME: [(&str, f64); #n] = [#(#entries),*];
    }
}

fn model_tokens(model: &SymbolicModel, libm: bool) -> TokenStream {
    let m = format_ident!("{}", model.name);
    let n = model.n_dof();
    let nl = Literal::usize_unsuffixed(n);
    let nu = Literal::usize_unsuffixed(model.inputs.len());
    let ny = Literal::usize_unsuffixed(model.outputs.len());
    let coords = &model.coordinates;
    let inputs = &model.inputs;
    let outputs: Vec<&str> = model.outputs.iter().map(|o| o.name.as_str()).collect();
    let rates = model.outputs.iter().map(|o| o.kind.is_rate());
    let sensors = model.outputs.iter().map(|o| {
        let (kind, idx) = match o.kind {
            crate::ir::SensorKind::Encoder { joint } => ("encoder", joint),
            crate::ir::SensorKind::Tachometer { joint } => ("tachometer", joint),
            crate::ir::SensorKind::Gyrometer { link } => ("gyrometer", link),
            crate::ir::SensorKind::Torquemeter { joint } => ("torquemeter", joint),
            crate::ir::SensorKind::TipPosition { link } => ("tip_position", link),
        };
        let idx = Literal::usize_unsuffixed(idx);
        quote!((#kind, #idx))
    });
    let jc = model
        .joint_coordinates
        .iter()
        .map(|&j| Literal::usize_unsuffixed(j));
    let njc = Literal::usize_unsuffixed(model.joint_coordinates.len());
    let ja = model
        .joint_angles
        .iter()
        .map(|&j| Literal::usize_unsuffixed(j));
    let ps = &model.params;
    let out_names: Vec<String> = outputs.iter().map(|s| s.to_string()).collect();
    let mass = matrix_fn(
        "mass",
        " Mass matrix M, kg m² (SI per coordinate).",
        &model.mass,
        true,
        coords,
        coords,
        ps,
        libm,
    );
    let stiff = matrix_fn(
        "stiffness",
        " Stiffness matrix K, N m/rad.",
        &model.stiffness,
        true,
        coords,
        coords,
        ps,
        libm,
    );
    let input = matrix_fn(
        "input",
        " Input matrix B: joint torques to generalised forces.",
        &model.input,
        false,
        coords,
        inputs,
        ps,
        libm,
    );
    let output = matrix_fn(
        "output",
        " Output matrix C: angles read by each sensor (applied to q̇ for rate sensors).",
        &model.output,
        false,
        &out_names,
        coords,
        ps,
        libm,
    );
    let structure = structure_tokens(model, libm);
    let doc = format!(
        " Model `{}` of `{}`: technique `{}` with {}, {} joints, {n} degrees of freedom.",
        model.name,
        model.arm,
        model.technique.name(),
        model.technique.option_label(),
        model.joints.name(),
    );
    let tech = model.technique.name();
    let joints = model.joints.name();
    let skeleton = model.technique.skeleton().name();
    let options = Literal::usize_unsuffixed(model.technique.per_link());
    let variant = model.technique.variant();
    quote! {
        #[doc = #doc]
        pub mod #m {
            use super::Params;
            use nalgebra::SMatrix;

            /// Technique name.
            pub const TECHNIQUE: &str = #tech;
            /// Joint model: `rigid` or `flexible`.
            pub const JOINTS: &str = #joints;
            /// Skeleton: `yokes` (yokes as rigid offsets) or `rough` (beams joint to joint).
            pub const SKELETON: &str = #skeleton;
            /// Technique option: springs, modes or elements per link.
            pub const PER_LINK: usize = #options;
            /// Technique variant: `""`, or the polynomial reduction (`truncate`, `project`).
            pub const VARIANT: &str = #variant;
            /// Degrees of freedom.
            pub const N_DOF: usize = #nl;
            /// Number of inputs.
            pub const N_INPUTS: usize = #nu;
            /// Number of outputs.
            pub const N_OUTPUTS: usize = #ny;
            /// Generalised coordinates.
            pub const COORDINATES: [&str; #nl] = [#(#coords),*];
            /// Inputs.
            pub const INPUTS: [&str; #nu] = [#(#inputs),*];
            /// Outputs.
            pub const OUTPUTS: [&str; #ny] = [#(#outputs),*];
            /// For each output, true if it reads a rate (C applied to q̇).
            pub const OUTPUT_IS_RATE: [bool; #ny] = [#(#rates),*];
            /// For each output, the sensor kind and the index of its joint (encoder, tachometer) or
            /// link (gyrometer).
            pub const OUTPUT_SENSORS: [(&str, usize); #ny] = [#(#sensors),*];
            /// Link-side angle θk of each joint.
            pub const JOINT_ANGLES: [usize; #njc] = [#(#ja),*];
            /// Drive coordinate of each joint (θk, or the motor coordinate if flexible).
            pub const JOINT_COORDINATES: [usize; #njc] = [#(#jc),*];

            #mass
            #stiff
            #input
            #output
            #structure
        }
    }
}

/// Coordinates whose stiffness row and column are structurally zero (the rigid ones) and the
/// others (the flexible ones).
pub fn stiffness_structure(model: &SymbolicModel) -> (Vec<usize>, Vec<usize>, bool) {
    let k = &model.stiffness;
    let n = model.n_dof();
    let (rigid, flexible): (Vec<usize>, Vec<usize>) =
        (0..n).partition(|&i| (0..n).all(|j| k.get(i, j).is_zero() && k.get(j, i).is_zero()));
    let diagonal = flexible
        .iter()
        .all(|&i| flexible.iter().all(|&j| i == j || k.get(i, j).is_zero()));
    (rigid, flexible, diagonal)
}

/// The structural knowledge the analysis and control code use: which coordinates carry
/// stiffness, whether K is diagonal on them, and that diagonal as a vector.
fn structure_tokens(model: &SymbolicModel, libm: bool) -> TokenStream {
    let (rigid, flexible, diagonal) = stiffness_structure(model);
    let nr = Literal::usize_unsuffixed(rigid.len());
    let nf = Literal::usize_unsuffixed(flexible.len());
    let r = rigid.iter().map(|&i| Literal::usize_unsuffixed(i));
    let f = flexible.iter().map(|&i| Literal::usize_unsuffixed(i));
    let mut diag = PolyMatrix::zeros(flexible.len(), 1);
    for (a, &i) in flexible.iter().enumerate() {
        *diag.get_mut(a, 0) = model.stiffness.get(i, i).clone();
    }
    let names: Vec<String> = flexible
        .iter()
        .map(|&i| model.coordinates[i].clone())
        .collect();
    let diag_fn = matrix_fn(
        "stiffness_diagonal",
        " The diagonal of K on `FLEXIBLE_COORDINATES`, N m/rad (all of K when `STIFFNESS_DIAGONAL`).",
        &diag,
        false,
        &names,
        &["k".to_string()],
        &model.params,
        libm,
    );
    quote! {
        /// Number of coordinates without stiffness (zero row and column of K).
        pub const N_RIGID: usize = #nr;
        /// Number of coordinates with stiffness.
        pub const N_FLEXIBLE: usize = #nf;
        /// Coordinates without stiffness (K's row and column are structurally zero).
        pub const RIGID_COORDINATES: [usize; #nr] = [#(#r),*];
        /// Coordinates with stiffness.
        pub const FLEXIBLE_COORDINATES: [usize; #nf] = [#(#f),*];
        /// True if K is structurally diagonal on `FLEXIBLE_COORDINATES` (so that the rigid
        /// coordinates condense out exactly).
        pub const STIFFNESS_DIAGONAL: bool = #diagonal;
        #diag_fn
    }
}

/// Turns the `__modelgen_comment!("text");` markers (statements cannot carry doc comments)
/// into `// text` line comments.
fn comments(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    for line in code.lines() {
        let t = line.trim_start();
        match t
            .strip_prefix("__modelgen_comment!(\"")
            .and_then(|r| r.strip_suffix("\");"))
        {
            Some(text) => {
                out.push_str(&line[..line.len() - t.len()]);
                out.push_str("//");
                out.push_str(&text.replace("\\\"", "\""));
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    out
}

/// Emits the Rust source for a set of models of one arm. Deterministic: same input, same bytes.
pub fn emit(
    models: &[SymbolicModel],
    params: &[Param],
    arm: &str,
    opts: &EmitOptions,
) -> Result<String, Error> {
    let frozen = |id: crate::ir::ParamId| {
        opts.build_time
            .contains(&id.0)
            .then(|| params[id.0].default)
    };
    let runtime: Vec<Param> = params
        .iter()
        .enumerate()
        .filter(|(i, _)| !opts.build_time.contains(i))
        .map(|(_, p)| p.clone())
        .collect();
    let mut items = params_tokens(&runtime, arm, &opts.source_name);
    items.extend(build_time_tokens(params, &opts.build_time));
    for m in models {
        let folded;
        let m = if opts.build_time.is_empty() {
            m
        } else {
            folded = SymbolicModel {
                mass: m.mass.substitute(frozen),
                stiffness: m.stiffness.substitute(frozen),
                input: m.input.substitute(frozen),
                output: m.output.substitute(frozen),
                ..m.clone()
            };
            &folded
        };
        items.extend(model_tokens(m, opts.libm));
    }
    if let Some(cb) = &opts.callback_macro {
        let cb = format_ident!("{cb}");
        let entries = models.iter().map(|m| {
            let name = format_ident!("{}", m.name);
            let n = m.n_dof();
            let sz = |k: usize| Literal::usize_unsuffixed(k);
            let (n0, n1, n2) = (sz(n), sz(n.saturating_sub(1)), sz(n.saturating_sub(2)));
            let (nu, ny) = (sz(m.inputs.len()), sz(m.outputs.len()));
            let nf = sz(stiffness_structure(m).1.len());
            quote!((#name, #n0, #n1, #n2, #nu, #ny, #nf))
        });
        items.extend(quote! { #cb! { #(#entries)* } });
    }
    let file: syn::File = syn::parse2(items)
        .map_err(|e| Error::Request(format!("internal: generated code does not parse: {e}")))?;
    let body = comments(&prettyplease::unparse(&file));
    Ok(format!(
        "// @generated by modelgen from {}; do not edit.\n// Regenerate by editing the spec and rebuilding.\n\n{body}",
        opts.source_name
    ))
}
