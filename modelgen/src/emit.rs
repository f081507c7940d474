//! The static back-end: Rust source with fixed-size `nalgebra` matrices, specialised to the
//! structure of each model (structural zeros dropped, symmetric entries written once,
//! trigonometric factors computed once per function).

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::error::Error;
use crate::ir::{JointModel, Param, ParamKind, Reduction, SensorKind, Shapes, Skeleton};
use crate::symbolic::{LinkLength, Monomial, PolyMatrix, Var};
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

/// `#[doc = …]` lines for `text`, wrapped at about 90 columns (one `///` line each).
fn doc_lines(text: &str) -> TokenStream {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + word.chars().count() > 88 {
            lines.push(std::mem::take(&mut line));
        }
        line.push(' ');
        line.push_str(word);
    }
    lines.push(line);
    quote!(#(#[doc = #lines])*)
}

fn lit(x: f64) -> Literal {
    Literal::f64_unsuffixed(x)
}

/// A geometry parameter fixed at build time: the emitter renames it to its constant's name
/// (`LINK1_TIP_YOKE_LENGTH`), upper case, where runtime fields are lower case.
fn is_constant(p: &Param) -> bool {
    p.ident.starts_with(|c: char| c.is_ascii_uppercase())
}

/// True for the factors fixed at build time (products of them fold to one number).
fn is_constant_var(v: Var, params: &[Param]) -> bool {
    match v {
        Var::Param(id) => is_constant(&params[id.0]),
        Var::Length(_) | Var::PerLength(_) => true,
        Var::Cos(_) | Var::Sin(_) | Var::Series(..) => false,
    }
}

/// The name of the constant holding a link's flexible length: `LINK1_LENGTH`.
fn length_ident(links: &[String], l: LinkLength) -> proc_macro2::Ident {
    format_ident!("{}_LENGTH", links[l.link].to_ascii_uppercase())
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

/// Tokens of one factor `v` (of an inverse length: the length, the caller divides by it).
fn var_tokens(v: Var, alone: bool, names: Names<'_>) -> TokenStream {
    let (params, links) = names;
    match v {
        Var::Length(l) | Var::PerLength(l) => {
            let i = length_ident(links, l);
            quote!(#i)
        }
        Var::Param(id) if is_constant(&params[id.0]) => {
            let i = param_ident(&params[id.0]);
            quote!(#i)
        }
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

/// The parameters and the links' names: what the factors' tokens are named after.
type Names<'a> = (&'a [Param], &'a [String]);

/// The factors of `m`, each repeated by its power; the inverse lengths apart (the caller
/// divides by them).
fn monomial_tokens(m: &Monomial, names: Names<'_>) -> Vec<TokenStream> {
    monomial_parts(m, names).0
}

/// The factors of `m` to multiply by and those to divide by.
fn monomial_parts(m: &Monomial, names: Names<'_>) -> (Vec<TokenStream>, Vec<TokenStream>) {
    let (mut factors, mut divisors) = (Vec::new(), Vec::new());
    for &(v, pow) in &m.0 {
        let f = var_tokens(v, m.0.len() == 1 && pow == 1, names);
        let to = if matches!(v, Var::PerLength(_)) {
            &mut divisors
        } else {
            &mut factors
        };
        for _ in 0..pow {
            to.push(f.clone());
        }
    }
    (factors, divisors)
}

/// One summand of an entry: its sign (true: subtracted) and its magnitude's tokens.
type Summand = (bool, TokenStream);

/// The coefficient of a runtime monomial: a sum of numbers times products of build-time
/// constants (`0.5 * LINK1_TIP_YOKE_LENGTH * LINK1_TIP_YOKE_LENGTH + 2.1`), which the
/// compiler folds to one number.
type Coef = Vec<(Monomial, f64)>;

/// `a + b - c`: summands joined by their signs (no `+ -`).
fn sum_tokens(summands: &[Summand]) -> TokenStream {
    let mut out = TokenStream::new();
    for (i, (neg, t)) in summands.iter().enumerate() {
        out.extend(match (i, *neg) {
            (0, false) => t.clone(),
            (0, true) => quote!(-#t),
            (_, false) => quote!(+ #t),
            (_, true) => quote!(- #t),
        });
    }
    out
}

/// `c * A * B / L`: a number times build-time constants, divided by link lengths, as a signed
/// summand; the number is left out when it is 1 and a factor follows.
fn constant_term(m: &Monomial, c: f64, names: Names<'_>, more: bool) -> Summand {
    let (mut factors, divisors) = monomial_parts(m, names);
    let mag = c.abs();
    if mag != 1.0 || (factors.is_empty() && (!more || !divisors.is_empty())) {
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
    for d in divisors {
        term.extend(quote!(/ #d));
    }
    (c < 0.0, term)
}

/// The terms of a flat sum, `c0 * p.a`, `(c1 + c2 * L) * p.b * c_theta2`, … as signed
/// summands; the constant factors come first so that they fold.
fn flat_summands(terms: &[(Monomial, Coef)], names: Names<'_>) -> Vec<Summand> {
    terms
        .iter()
        .map(|(m, coef)| {
            let runtime = monomial_tokens(m, names);
            let (neg, head) = match coef.as_slice() {
                [(g, c)] => constant_term(g, *c, names, !runtime.is_empty()),
                _ => {
                    let parts: Vec<Summand> = coef
                        .iter()
                        .map(|(g, c)| constant_term(g, *c, names, false))
                        .collect();
                    let sum = sum_tokens(&parts);
                    (false, quote!((#sum)))
                }
            };
            let mut term = head;
            for f in runtime {
                if term.is_empty() {
                    term = f;
                } else {
                    term.extend(quote!(* #f));
                }
            }
            (neg, term)
        })
        .collect()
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
fn pivot(terms: &[(Monomial, Coef)]) -> Option<Var> {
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
/// polynomial). Returns the entry's signed summands; a negative factored product is written
/// `- v * …`, which is the same number as `v * -…`.
fn nested_summands(terms: &[(Monomial, Coef)], names: Names<'_>) -> Vec<Summand> {
    let Some(v) = pivot(terms) else {
        return flat_summands(terms, names);
    };
    let (with, rest): (Vec<_>, Vec<_>) = terms
        .iter()
        .cloned()
        .partition(|(m, _)| m.0.iter().any(|&(w, _)| w == v));
    let inner: Vec<(Monomial, Coef)> = with
        .iter()
        .map(|(m, c)| (divide(m, v), c.clone()))
        .collect();
    let f = var_tokens(v, false, names);
    let inner = nested_summands(&inner, names);
    let product = match inner.as_slice() {
        [(neg, t)] => (*neg, quote!(#f * #t)),
        _ => {
            let sum = sum_tokens(&inner);
            (false, quote!(#f * (#sum)))
        }
    };
    let mut out = vec![product];
    out.extend(nested_summands(&rest, names));
    out
}

/// One entry, in nested form (see [`nested_tokens`]).
fn poly_tokens(poly: &crate::symbolic::Poly, names: Names<'_>) -> TokenStream {
    // Terms grouped by their runtime part: each runtime monomial once, with the sum of its
    // constant coefficients (one number after folding: as many runtime operations as the
    // fully folded polynomial).
    let mut grouped: std::collections::BTreeMap<Monomial, Coef> = Default::default();
    for (m, c) in poly.terms() {
        let (geometry, runtime): (Vec<_>, Vec<_>) =
            m.0.iter().partition(|&&(v, _)| is_constant_var(v, names.0));
        grouped
            .entry(Monomial(runtime))
            .or_default()
            .push((Monomial(geometry), c));
    }
    let terms: Vec<(Monomial, Coef)> = grouped.into_iter().collect();
    sum_tokens(&nested_summands(&terms, names))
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
            Var::Param(_) | Var::Series(..) | Var::Length(_) | Var::PerLength(_) => continue,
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
                    quote!(let (#s, #cn) = (::libm::sin(p.#i), ::libm::cos(p.#i));)
                }
                (true, false, true) => quote!(let #s = ::libm::sin(p.#i);),
                (_, _, true) => quote!(let #cn = ::libm::cos(p.#i);),
            }
        })
        .collect()
}

/// The `// row × column` comments of the entries: statements cannot carry doc comments, so the
/// token stream holds a short marker `__modelgen_comment!(k);` for comment `k`, which
/// [`comments`] replaces after formatting. The marker's length does not depend on the names,
/// so the formatter never wraps it, however long the names are.
#[derive(Debug, Default)]
struct Comments(Vec<String>);

impl Comments {
    fn marker(&mut self, text: String) -> TokenStream {
        let k = Literal::usize_unsuffixed(self.0.len());
        self.0.push(text);
        quote!(__modelgen_comment!(#k);)
    }
}

/// One generated matrix function.
struct MatrixFn<'a> {
    name: &'a str,
    doc: String,
    m: &'a PolyMatrix,
    symmetric: bool,
    row_names: &'a [String],
    col_names: &'a [String],
}

fn matrix_fn(f: MatrixFn<'_>, names: Names<'_>, libm: bool, notes: &mut Comments) -> TokenStream {
    let MatrixFn {
        name,
        doc,
        m,
        symmetric,
        row_names,
        col_names,
    } = f;
    let fname = format_ident!("{name}");
    let (r, c) = (m.rows, m.cols);
    let trig = trig_tokens(m, names.0, libm);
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
            let note = notes.marker(format!(" {row_name} × {col_name}"));
            let val = poly_tokens(e, names);
            let (li, lj) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
            stmts.push(quote! {
                #note
                m[(#li, #lj)] = #val;
            });
            if symmetric && j > i {
                stmts.push(quote! { m[(#lj, #li)] = m[(#li, #lj)]; });
            }
        }
    }
    let (rl, cl) = (Literal::usize_unsuffixed(r), Literal::usize_unsuffixed(c));
    let uses_p = m.data.iter().any(|e| {
        e.terms()
            .any(|(mo, _)| mo.0.iter().any(|&(v, _)| !is_constant_var(v, names.0)))
    });
    // A constant matrix does not read the parameters: the argument is kept for a uniform
    // signature and named `_p`.
    let p = if uses_p {
        format_ident!("p")
    } else {
        format_ident!("_p")
    };
    let mutability = if stmts.is_empty() {
        quote!()
    } else {
        quote!(mut)
    };
    let doc = doc_lines(&doc);
    quote! {
        #doc
        #[inline]
        pub fn #fname(#p: &Params) -> ::nalgebra::SMatrix<f64, #rl, #cl> {
            #(#trig)*
            let #mutability m = ::nalgebra::SMatrix::<f64, #rl, #cl>::zeros();
            #(#stmts)*
            m
        }
    }
}

/// A parameter's doc line: dotted name, description, unit and spec value (`80`, `371 N m²`,
/// `90°` for an angle).
fn param_doc(p: &Param) -> String {
    let (unit, value) = match p.kind {
        ParamKind::Angle => ("in rad".to_string(), format!("{}°", p.default.to_degrees())),
        ParamKind::GearRatio | ParamKind::Factor => {
            ("dimensionless".to_string(), format!("{}", p.default))
        }
        k => (
            format!("in {}", k.unit()),
            format!("{} {}", p.default, k.unit()),
        ),
    };
    let what = upper_first(&p.doc);
    format!(" {what}, {unit}; the spec gives {value} (`{}`).", p.name)
}

fn params_tokens(params: &[Param], arm: &str, source: &str) -> TokenStream {
    let n = Literal::usize_unsuffixed(params.len());
    let fields = params.iter().map(|p| {
        let i = param_ident(p);
        let doc = doc_lines(&param_doc(p));
        quote! { #doc pub #i: f64, }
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
        " Runtime parameters of the `{arm}` models, in SI units: every value the matrices \
         depend on at run time. `Params::default()` holds the values of the spec ({source})."
    );
    let doc = doc_lines(&doc);
    // A spec name ending in `_` (`type_`, accepted: not a keyword) gives a field with `__`.
    let snake = if params.iter().any(|p| p.ident.contains("__")) {
        quote!(#[allow(non_snake_case)])
    } else {
        quote!()
    };
    quote! {
        #doc
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[allow(dead_code)]
        #snake
        pub struct Params { #(#fields)* }

        impl Default for Params {
            fn default() -> Self { Params { #(#defaults)* } }
        }

        #[allow(dead_code)]
        impl Params {
            /// Dotted names of the parameters, in declaration order (the names
            /// [`Params::get`] and [`Params::set`] take).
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
        #[allow(dead_code)]
        pub const BUILD_TIME: [(&str, f64); #n] = [#(#entries),*];
    }
}

/// `pub const META: ModelMeta = …`: the model's description as types.
fn meta_tokens(model: &SymbolicModel) -> TokenStream {
    let t = model.technique;
    let path = quote!(::modelgen_rt::meta);
    let ident = |name: &str| format_ident!("{name}");
    let technique = ident(match t.kind() {
        modelgen_rt::meta::Technique::Fictitious => "Fictitious",
        modelgen_rt::meta::Technique::AssumedModes => "AssumedModes",
        modelgen_rt::meta::Technique::Polynomial => "Polynomial",
    });
    let joints = ident(match model.joints {
        JointModel::Rigid => "Rigid",
        JointModel::Flexible => "Flexible",
    });
    let skeleton = ident(match t.skeleton() {
        Skeleton::Yokes => "Yokes",
        Skeleton::Rough => "Rough",
    });
    let shapes = ident(match t.shapes() {
        Shapes::Free => "Free",
        Shapes::Loaded => "Loaded",
    });
    let reduction = match t.reduction() {
        None => quote!(None),
        Some(Reduction::Truncate) => quote!(Some(#path::Reduction::Truncate)),
        Some(Reduction::Project) => quote!(Some(#path::Reduction::Project)),
    };
    let (name, arm) = (model.name.as_str(), model.arm.as_str());
    let per_link = Literal::usize_unsuffixed(t.per_link());
    let tip = t.tip_curvature();
    let n = Literal::usize_unsuffixed(model.n_dof());
    let nu = Literal::usize_unsuffixed(model.inputs.len());
    let ny = Literal::usize_unsuffixed(model.outputs.len());
    quote! {
        /// What this model is: technique and options, joint model, sizes.
        pub const META: #path::ModelMeta = #path::ModelMeta {
            name: #name,
            arm: #arm,
            technique: #path::Technique::#technique,
            per_link: #per_link,
            joints: #path::JointModel::#joints,
            skeleton: #path::Skeleton::#skeleton,
            shapes: #path::Shapes::#shapes,
            reduction: #reduction,
            tip_curvature: #tip,
            n_dof: #n,
            n_inputs: #nu,
            n_outputs: #ny,
        };
    }
}

/// The sensor kind and index of each output, as `OUTPUT_SENSORS` lists them.
fn sensor_tokens(model: &SymbolicModel) -> Vec<TokenStream> {
    model
        .outputs
        .iter()
        .map(|o| {
            let (kind, idx) = match o.kind {
                SensorKind::Encoder { joint } => ("encoder", joint),
                SensorKind::Tachometer { joint } => ("tachometer", joint),
                SensorKind::Gyrometer { link } => ("gyrometer", link),
                SensorKind::Torquemeter { joint } => ("torquemeter", joint),
                SensorKind::TipPosition { link } => ("tip_position", link),
            };
            let idx = Literal::usize_unsuffixed(idx);
            quote!((#kind, #idx))
        })
        .collect()
}

/// The link lengths a model's matrices use, by link.
fn used_lengths(model: &SymbolicModel) -> std::collections::BTreeMap<usize, LinkLength> {
    let mut used = std::collections::BTreeMap::new();
    for (mo, _) in model_terms(model) {
        for &(v, _) in &mo.0 {
            if let Var::Length(l) | Var::PerLength(l) = v {
                used.insert(l.link, l);
            }
        }
    }
    used
}

/// Every term of a model's M, K, B, C.
fn model_terms(model: &SymbolicModel) -> impl Iterator<Item = (&Monomial, f64)> {
    [&model.mass, &model.stiffness, &model.input, &model.output]
        .into_iter()
        .flat_map(|m| m.data.iter().flat_map(|p| p.terms()))
}

/// The build-time constants a model's matrices use (imported from the parent module): the
/// folded parameters, then the link lengths.
fn used_constants(model: &SymbolicModel) -> Vec<proc_macro2::Ident> {
    let mut used = std::collections::BTreeSet::new();
    for (mo, _) in model_terms(model) {
        for &(v, _) in &mo.0 {
            if let Var::Param(id) = v {
                if is_constant(&model.params[id.0]) {
                    used.insert(id);
                }
            }
        }
    }
    let lengths = used_lengths(model)
        .into_values()
        .map(|l| length_ident(&model.link_names, l));
    used.into_iter()
        .map(|id| param_ident(&model.params[id.0]))
        .chain(lengths)
        .collect()
}

/// `pub const LINK1_LENGTH: f64 = 1.39;` for each link length the models use.
fn length_tokens(models: &[SymbolicModel]) -> TokenStream {
    let mut lengths = std::collections::BTreeMap::new();
    for m in models {
        for (link, l) in used_lengths(m) {
            lengths.entry(link).or_insert((
                length_ident(&m.link_names, l),
                m.link_names[link].clone(),
                l.value(),
            ));
        }
    }
    let items = lengths.into_values().map(|(ident, link, value)| {
        let v = lit(value);
        let doc = doc_lines(&format!(
            " Flexible length of the link `{link}`, m (fixed at build time: the models' \
             structure depends on it)."
        ));
        quote! {
            #doc
            #[allow(dead_code)]
            pub const #ident: f64 = #v;
        }
    });
    quote!(#(#items)*)
}

/// The module of one model: metadata, coordinates and sensors, M, K, B, C and the structure.
fn model_tokens(model: &SymbolicModel, libm: bool, notes: &mut Comments) -> TokenStream {
    let m = format_ident!("{}", model.name);
    let n = model.n_dof();
    let nl = Literal::usize_unsuffixed(n);
    let nu = Literal::usize_unsuffixed(model.inputs.len());
    let ny = Literal::usize_unsuffixed(model.outputs.len());
    let coords = &model.coordinates;
    let inputs = &model.inputs;
    let outputs: Vec<String> = model.outputs.iter().map(|o| o.name.clone()).collect();
    let rates = model.outputs.iter().map(|o| o.kind.is_rate());
    let sensors = sensor_tokens(model);
    let lits =
        |v: &[usize]| -> Vec<Literal> { v.iter().map(|&j| Literal::usize_unsuffixed(j)).collect() };
    let (jc, ja) = (lits(&model.joint_coordinates), lits(&model.joint_angles));
    let njc = Literal::usize_unsuffixed(model.joint_coordinates.len());
    let names = (model.params.as_slice(), model.link_names.as_slice());
    let mut fun = |f: MatrixFn<'_>| matrix_fn(f, names, libm, notes);
    let mass = fun(MatrixFn {
        name: "mass",
        doc: format!(
            " Mass matrix M ({n} × {n}, symmetric) of `M q̈ + K q = B u`, in SI units of the \
             coordinates (kg m² between two angles); rows and columns in `COORDINATES` order."
        ),
        m: &model.mass,
        symmetric: true,
        row_names: coords,
        col_names: coords,
    });
    let stiff = fun(MatrixFn {
        name: "stiffness",
        doc: format!(
            " Stiffness matrix K ({n} × {n}, symmetric), in SI units of the coordinates \
             (N m/rad between two angles); zero on `RIGID_COORDINATES`."
        ),
        m: &model.stiffness,
        symmetric: true,
        row_names: coords,
        col_names: coords,
    });
    let input = fun(MatrixFn {
        name: "input",
        doc: format!(
            " Input matrix B ({n} × {}): the joint torques `INPUTS` (N m) to the generalised \
             forces on `COORDINATES`.",
            inputs.len()
        ),
        m: &model.input,
        symmetric: false,
        row_names: coords,
        col_names: inputs,
    });
    let output = fun(MatrixFn {
        name: "output",
        doc: format!(
            " Output matrix C ({} × {n}): `y = C q` for the sensors `OUTPUTS` (angles in rad, \
             positions in m, torques in N m); applied to q̇ for the rate sensors \
             (`OUTPUT_IS_RATE`).",
            outputs.len()
        ),
        m: &model.output,
        symmetric: false,
        row_names: &outputs,
        col_names: coords,
    });
    let structure = structure_tokens(model, libm, notes);
    let doc = format!(
        " Model `{}` of the arm `{}`: the {} technique with {}, {} joints, {}.",
        model.name,
        model.arm,
        model.technique.name(),
        model.technique.option_label(),
        model.joints.name(),
        if n == 1 {
            "1 degree of freedom".to_string()
        } else {
            format!("{n} degrees of freedom")
        },
    );
    let meta = meta_tokens(model);
    let constants = used_constants(model);
    let doc = doc_lines(&doc);
    quote! {
        #doc
        #[allow(dead_code)]
        pub mod #m {
            use super::{Params #(, #constants)*};

            #meta
            /// Degrees of freedom: the number of generalised coordinates.
            pub const N_DOF: usize = #nl;
            /// Number of inputs (joint torques).
            pub const N_INPUTS: usize = #nu;
            /// Number of outputs (sensors).
            pub const N_OUTPUTS: usize = #ny;
            /// Generalised coordinates q, in the order of the rows and columns of M and K.
            pub const COORDINATES: [&str; #nl] = [#(#coords),*];
            /// Inputs u, in the order of the columns of B.
            pub const INPUTS: [&str; #nu] = [#(#inputs),*];
            /// Outputs y (sensor names), in the order of the rows of C.
            pub const OUTPUTS: [&str; #ny] = [#(#outputs),*];
            /// For each output, true if it reads a rate (C applied to q̇).
            pub const OUTPUT_IS_RATE: [bool; #ny] = [#(#rates),*];
            /// For each output, the sensor kind and the index of its joint (encoder,
            /// tachometer, torquemeter) or link (gyrometer, tip position).
            pub const OUTPUT_SENSORS: [(&str, usize); #ny] = [#(#sensors),*];
            /// For each joint, the index in `COORDINATES` of its link-side angle θk.
            pub const JOINT_ANGLES: [usize; #njc] = [#(#ja),*];
            /// For each joint, the index in `COORDINATES` of its drive coordinate (θk, or the
            /// motor coordinate if the joints are flexible).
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
fn structure_tokens(model: &SymbolicModel, libm: bool, notes: &mut Comments) -> TokenStream {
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
        MatrixFn {
            name: "stiffness_diagonal",
            doc: " The diagonal of K on `FLEXIBLE_COORDINATES`, in SI units of the coordinates \
                  (all of K's non-zero entries when `STIFFNESS_DIAGONAL`)."
                .to_string(),
            m: &diag,
            symmetric: false,
            row_names: &names,
            col_names: &["k".to_string()],
        },
        (&model.params, &model.link_names),
        libm,
        notes,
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

/// Turns the `__modelgen_comment!(k);` markers into `// text` line comments (see
/// [`Comments`]); an error if a marker is left (the formatter split one).
fn comments(code: &str, notes: &Comments) -> Result<String, Error> {
    let mut out =
        String::with_capacity(code.len() + notes.0.iter().map(String::len).sum::<usize>());
    for line in code.lines() {
        let t = line.trim_start();
        let text = t
            .strip_prefix("__modelgen_comment!(")
            .and_then(|r| r.strip_suffix(");"))
            .and_then(|k| k.parse::<usize>().ok())
            .and_then(|k| notes.0.get(k));
        match text {
            Some(text) => {
                out.push_str(&line[..line.len() - t.len()]);
                out.push_str("//");
                out.push_str(text);
            }
            None if t.contains("__modelgen_comment") => {
                return Err(Error::Request(format!(
                    "internal: a comment marker was not replaced: {t}"
                )))
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    Ok(out)
}

/// Two models with one module name, or two runtime parameters with one field, would not
/// compile: refused (the spec check refuses them first; this guards other callers).
fn distinct_names(models: &[SymbolicModel], runtime: &[Param], source: &str) -> Result<(), Error> {
    let mut seen = std::collections::BTreeMap::new();
    for (ident, name) in runtime
        .iter()
        .map(|p| (p.ident.as_str(), p.name.as_str()))
        .chain(models.iter().map(|m| (m.name.as_str(), m.name.as_str())))
    {
        if let Some(first) = seen.insert(ident, name) {
            return Err(Error::Request(format!(
                "{source}: {first} and {name} would both become the Rust name `{ident}`"
            )));
        }
    }
    Ok(())
}

/// `pub const LINK1_TIP_YOKE_LENGTH: f64 = 0.136897;` for each build-time parameter.
fn geometry_tokens(named: &[Param], build_time: &[usize]) -> TokenStream {
    let items = build_time.iter().map(|&i| {
        let p = &named[i];
        let ident = param_ident(p);
        let v = lit(p.default);
        let doc = doc_lines(&format!(
            " {}, m (`{}`, fixed at build time).",
            upper_first(&p.doc),
            p.name
        ));
        quote! {
            #doc
            #[allow(dead_code)]
            pub const #ident: f64 = #v;
        }
    });
    quote!(#(#items)*)
}

/// The text with its first letter in upper case.
fn upper_first(text: &str) -> String {
    let mut c = text.chars();
    c.next()
        .map(|f| f.to_uppercase().collect::<String>() + c.as_str())
        .unwrap_or_default()
}

/// Emits the Rust source for a set of models of one arm. Deterministic: same input, same bytes.
pub fn emit(
    models: &[SymbolicModel],
    params: &[Param],
    arm: &str,
    opts: &EmitOptions,
) -> Result<String, Error> {
    // Build-time geometry: a zero value folds away (its terms vanish); the others stay in the
    // entries as named constants (`LINK1_TIP_YOKE_LENGTH`), which the compiler folds.
    let zero = |id: crate::ir::ParamId| {
        (opts.build_time.contains(&id.0) && params[id.0].default == 0.0).then_some(0.0)
    };
    let named: Vec<Param> = params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut p = p.clone();
            if opts.build_time.contains(&i) {
                p.ident = p.ident.to_ascii_uppercase();
            }
            p
        })
        .collect();
    let runtime: Vec<Param> = params
        .iter()
        .enumerate()
        .filter(|(i, _)| !opts.build_time.contains(i))
        .map(|(_, p)| p.clone())
        .collect();
    distinct_names(models, &runtime, &opts.source_name)?;
    let mut notes = Comments::default();
    let mut items = params_tokens(&runtime, arm, &opts.source_name);
    items.extend(build_time_tokens(params, &opts.build_time));
    items.extend(geometry_tokens(&named, &opts.build_time));
    items.extend(length_tokens(models));
    for m in models {
        let folded;
        let m = if opts.build_time.is_empty() {
            m
        } else {
            folded = SymbolicModel {
                mass: m.mass.substitute(zero),
                stiffness: m.stiffness.substitute(zero),
                input: m.input.substitute(zero),
                output: m.output.substitute(zero),
                params: named.clone(),
                ..m.clone()
            };
            &folded
        };
        items.extend(model_tokens(m, opts.libm, &mut notes));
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
    let body = comments(&prettyplease::unparse(&file), &notes)?;
    Ok(format!(
        "// @generated by modelgen from {}; do not edit.\n// Regenerate by editing the spec and rebuilding.\n\n{body}",
        opts.source_name
    ))
}
