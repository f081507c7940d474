//! Text tables: the data sheet, beside reference values when given.

use crate::analysis::chain::TransferZeros;
use crate::analysis::conditioning::Unsettled;
use crate::analysis::datasheet::{Report, RootList, Sheet, ZERO_NAMES};
use crate::analysis::roots::Quoted;
use modelgen_rt::meta::{Shapes, Technique};

macro_rules! wln {
    ($o:expr) => {
        $o.push('\n')
    };
    ($o:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($o, $($t)*);
    }};
}

/// Reference values to print a data sheet beside (the paper's: `crate::paper::datasheet`).
#[derive(Debug, Clone, Copy)]
pub struct Reference {
    /// What they are and how the error is defined (one line).
    pub caption: &'static str,
    /// Rigid inertias of joints 1 and 2, kg m².
    pub rigid_inertia: [f64; 2],
    /// Per set of the data sheet (free modes, the five zero sets, the locked cases), the
    /// reference roots if any.
    pub sets: [Option<&'static [Quoted]>; 12],
}

/// One set of a data sheet beside its reference roots, if any.
#[derive(Debug, Clone, Copy)]
pub struct SheetRow<'a> {
    /// The computed roots.
    pub computed: &'a RootList,
    /// The reference roots.
    pub reference: Option<&'static [Quoted]>,
}

impl SheetRow<'_> {
    /// Per computed root with a reference: the relative error of the modulus and whether
    /// the two have the same type (empty without a reference).
    pub fn errors(&self) -> Vec<(f64, bool)> {
        let Some(p) = self.reference else {
            return Vec::new();
        };
        self.computed
            .quoted
            .iter()
            .zip(p)
            .map(|(c, p)| (rel(c.modulus(), p.modulus()), c.kind() == p.kind()))
            .collect()
    }
}

/// The twelve sets of a data sheet in order (free modes, the five zero sets, the two locked
/// cases), each beside its reference set when `reference` gives one.
pub fn sheet_rows<'a>(r: &'a Report, reference: Option<&Reference>) -> [SheetRow<'a>; 12] {
    let sets: [&RootList; 12] = [
        &r.free_modes,
        &r.zeros[0],
        &r.zeros[1],
        &r.zeros[2],
        &r.zeros[3],
        &r.zeros[4],
        &r.locked1[0],
        &r.locked1[1],
        &r.locked1[2],
        &r.locked2[0],
        &r.locked2[1],
        &r.locked2[2],
    ];
    let prefs = reference.map_or([None; 12], |p| p.sets);
    let mut k = 0;
    sets.map(|computed| {
        k += 1;
        SheetRow {
            computed,
            reference: prefs[k - 1],
        }
    })
}

/// An extra row under each set of a data sheet: `values` mirrors the sheet's JSON (the same
/// keys, one value per root in the same order, `null` for none), e.g. the error bars.
#[derive(Debug, Clone, Copy)]
pub struct Annotation<'a> {
    /// The row's label (at most 8 characters).
    pub label: &'a str,
    /// The mirror of the sheet's JSON.
    pub values: &'a serde_json::Value,
    /// Printed as a signed percentage (a relative error) rather than `±x` (rad/s).
    pub percent: bool,
}

impl Annotation<'_> {
    /// One cell per quoted root of `set` (found at the JSON pointer `path`): the value of
    /// the first root of each pair or quadruple, `—` where there is none.
    fn cells(&self, set: &RootList, path: &str) -> String {
        let values = self.values.pointer(path).and_then(|v| v.as_array());
        let mut i = 0;
        set.quoted
            .iter()
            .map(|q| {
                let v = values.and_then(|v| v.get(i)).and_then(|v| v.as_f64());
                i += match q {
                    Quoted::Complex(..) => 4,
                    _ => 2,
                };
                let cell = match v {
                    Some(x) if self.percent => format!("{:+.2} %", 100.0 * x),
                    Some(x) => format!("±{}", sig3(x)),
                    None => "—".to_string(),
                };
                format!("{cell:>14}")
            })
            .collect()
    }
}

/// The closing lines of a data sheet with error rows: what they are (`caption`) and the
/// largest errors (set, root, relative error).
pub fn largest_errors(caption: &str, largest: &[(&str, nalgebra::Complex<f64>, f64)]) -> String {
    let mut o = String::new();
    wln!(o);
    wln!(o, "{caption}");
    wln!(o, "Largest:");
    for (set, z, e) in largest {
        let q = if z.re == 0.0 {
            Quoted::Imaginary(z.im)
        } else if z.im == 0.0 {
            Quoted::Real(z.re)
        } else {
            Quoted::Complex(z.re, z.im)
        };
        wln!(o, "  {:>+8.2} %  {:<12} {set}", 100.0 * e, q.to_string());
    }
    o
}

/// `x` with three significant digits (fixed notation).
fn sig3(x: f64) -> String {
    let digits = if x > 0.0 && x.is_finite() {
        (2 - x.log10().floor() as i32).clamp(0, 12) as usize
    } else {
        0
    };
    format!("{x:.digits$}")
}

/// JSON-pointer escaping of one key.
fn key(k: &str) -> String {
    k.replace('~', "~0").replace('/', "~1")
}

/// The JSON pointers of the twelve sets of [`sheet_rows`] in a data sheet's JSON.
const PAPER_PATHS: [&str; 12] = [
    "/free_modes",
    "/zeros/nj11",
    "/zeros/nj12",
    "/zeros/nj22",
    "/zeros/ne1",
    "/zeros/ne2",
    "/locked/joint1/free_modes",
    "/locked/joint1/nj22",
    "/locked/joint1/ne2",
    "/locked/joint2/free_modes",
    "/locked/joint2/nj11",
    "/locked/joint2/ne1",
];

/// The relative difference `(x − r) / r` of a value from its reference.
pub fn rel(x: f64, r: f64) -> f64 {
    (x - r) / r
}

/// The text data sheet of `r` (served by `source`, in words), beside `reference` if given.
pub fn datasheet(r: &Report, source: &str, reference: Option<&Reference>) -> String {
    datasheet_annotated(r, source, reference, &[])
}

/// [`datasheet`] with the rows `rows` under each set.
pub fn datasheet_annotated(
    r: &Report,
    source: &str,
    reference: Option<&Reference>,
    rows: &[Annotation],
) -> String {
    let mut o = String::new();
    let exact = r.technique == "exact";
    let size = if exact {
        "distributed parameters".to_string()
    } else if Technique::from_name(&r.technique) == Some(Technique::Polynomial) {
        let reduce = match r.reduction {
            Some(s) => format!("reduced by {s} to 2 per link"),
            None => "full".to_string(),
        };
        let tip = if r.tip_curvature {
            ", last tip curvature kept"
        } else {
            ""
        };
        format!("one quintic per link, {reduce}{tip}")
    } else if let Some(s) = &r.skeleton {
        let shapes = match r.shapes {
            Shapes::Loaded => " loaded",
            Shapes::Free => "",
        };
        format!("{}{shapes} per link, {s} skeleton", r.per_link)
    } else {
        format!("{} per link", r.per_link)
    };
    let dof = if exact {
        String::new()
    } else {
        format!(", {} DOF", r.n_dof)
    };
    wln!(
        o,
        "Data sheet: technique {}, {size}, {} joints, θ2 = {}°{dof} ({source})",
        r.technique,
        r.joints,
        r.theta2_deg
    );
    wln!(o, "Frequencies in rad/s, damping 0; ±x j imaginary pair, ±x real pair, ±a±b j complex quadruple.");
    if let Some(p) = reference {
        wln!(o, "{}", p.caption);
    }
    wln!(
        o,
        "Rigid inertia: joint 1 {:.2} kg m²{}, joint 2 {:.2} kg m²{}",
        r.rigid_inertia[0],
        if let Some(p) = reference {
            let m = p.rigid_inertia[0];
            format!(" (paper {m}, {:+.1} %)", 100.0 * rel(r.rigid_inertia[0], m))
        } else {
            String::new()
        },
        r.rigid_inertia[1],
        if let Some(p) = reference {
            let m = p.rigid_inertia[1];
            format!(" (paper {m}, {:+.1} %)", 100.0 * rel(r.rigid_inertia[1], m))
        } else {
            String::new()
        },
    );
    let titles = [
        "Free modes (non-zero roots of Δ)".to_string(),
        format!("Joint 1 zeros ({})", ZERO_NAMES[0]),
        format!("Joint 2 to joint 1 zeros ({})", ZERO_NAMES[1]),
        format!("Joint 2 zeros ({})", ZERO_NAMES[2]),
        format!("Joint 1 to tip zeros ({})", ZERO_NAMES[3]),
        format!("Joint 2 to tip zeros ({})", ZERO_NAMES[4]),
        "Joint 1 locked: free modes (= nj11)".into(),
        "Joint 1 locked: joint 2 zeros (nj^l)".into(),
        "Joint 1 locked: joint 2 to tip zeros (ne^l)".into(),
        "Joint 2 locked: free modes (= nj22)".into(),
        "Joint 2 locked: joint 1 zeros (nj^l)".into(),
        "Joint 2 locked: joint 1 to tip zeros (ne^l)".into(),
    ];
    for ((row, title), path) in sheet_rows(r, reference)
        .iter()
        .zip(&titles)
        .zip(PAPER_PATHS)
    {
        push_set(&mut o, title, row, path, rows);
    }
    o
}

/// The narrowest column of a data-sheet row, characters.
const CELL: usize = 14;

/// One root set of a data sheet: its title, the computed roots and the reference's if given.
/// `rows` are printed under it, each read at the JSON pointer `path`.
fn push_set(o: &mut String, title: &str, row: &SheetRow, path: &str, rows: &[Annotation]) {
    let set = row.computed;
    wln!(o);
    let inf = if set.at_infinity > 0 {
        format!("  [{} pair(s) at infinity]", set.at_infinity)
    } else {
        String::new()
    };
    wln!(o, "{title}{inf}");
    // Columns of 14 characters, wider when a root needs it (a complex quadruple
    // `±76.70±446.61j`), so that two spaces always separate the cells and the rows align.
    let longest = set
        .quoted
        .iter()
        .chain(row.reference.into_iter().flatten())
        .map(|q| q.to_string().chars().count())
        .max()
        .unwrap_or(0);
    let width = CELL.max(longest + 2);
    let cell = |q: &Quoted| format!("{:>width$}", q.to_string());
    let computed: String = set.quoted.iter().map(cell).collect();
    wln!(o, "  computed {computed}");
    if let Some(p) = row.reference {
        let paper_row: String = p.iter().map(cell).collect();
        wln!(o, "  paper    {paper_row}");
        let errs: String = row
            .errors()
            .into_iter()
            .map(|(e, same)| {
                let mark = if same { "" } else { " type≠" };
                format!("{:>width$}", format!("{:+.1} %{mark}", 100.0 * e))
            })
            .collect();
        wln!(o, "  error    {errs}");
    }
    for a in rows {
        wln!(o, "  {:<8} {}", a.label, a.cells(set, path));
    }
}

/// The text data sheet of any arm: on the paper's arms [`datasheet`] (beside `reference`),
/// then for every arm one section per transfer titled `input → output` (with the paper's
/// name as an alias where it has one) and each joint locked in turn.
pub fn sheet(s: &Sheet, source: &str, reference: Option<&Reference>) -> String {
    sheet_annotated(s, source, reference, &[])
}

/// [`sheet`] with the rows `rows` under each set.
pub fn sheet_annotated(
    s: &Sheet,
    source: &str,
    reference: Option<&Reference>,
    rows: &[Annotation],
) -> String {
    let c = &s.chain;
    let mut o = match &s.paper {
        Some(r) => datasheet_annotated(r, source, reference, rows),
        None => sheet_header(s, source, rows),
    };
    let alias = |locked: Option<&str>, t: &TransferZeros| {
        s.paper_alias(locked, &t.input, &t.output)
            .map_or(String::new(), |a| format!(" ({a})"))
    };
    wln!(o);
    wln!(
        o,
        "Transfers: inputs {}; outputs {}",
        c.inputs.join(", "),
        c.outputs.join(", ")
    );
    for (i, t) in c.transfers.iter().enumerate() {
        push_set(
            &mut o,
            &format!("{} → {}{}", t.input, t.output, alias(None, t)),
            &SheetRow {
                computed: &t.zeros,
                reference: None,
            },
            &format!("/transfers/{i}/zeros"),
            rows,
        );
        push_unsettled(&mut o, t);
    }
    for l in &c.locked {
        let title = format!("{} locked: free modes", l.joint);
        let at = format!("/locked/{}", key(&l.joint));
        push_set(
            &mut o,
            &title,
            &SheetRow {
                computed: &l.free_modes,
                reference: None,
            },
            &format!("{at}/free_modes"),
            rows,
        );
        for (i, t) in l.transfers.iter().enumerate() {
            let title = format!(
                "{} locked: {} → {}{}",
                l.joint,
                t.input,
                t.output,
                alias(Some(l.joint.as_str()), t)
            );
            push_set(
                &mut o,
                &title,
                &SheetRow {
                    computed: &t.zeros,
                    reference: None,
                },
                &format!("{at}/transfers/{i}/zeros"),
                rows,
            );
            push_unsettled(&mut o, t);
        }
    }
    o
}

/// The zeros of a transfer that the transposed solve does not confirm
/// ([`crate::analysis::conditioning`]), one line after the transfer's roots: each of them when
/// there are at most three, else their count, the lowest and the largest spread.
fn push_unsettled(o: &mut String, t: &TransferZeros) {
    let Some(u) = t.unsettled.as_ref().filter(|u| !u.is_empty()) else {
        return;
    };
    let cell = |u: &Unsettled| match u.spread {
        Some(s) => format!("{} (moves {s:.1e})", u.root),
        None => format!("{} (not found finite by the other solve)", u.root),
    };
    if u.len() <= 3 {
        let cells: Vec<String> = u.iter().map(cell).collect();
        wln!(o, "  ill-conditioned: {}", cells.join(", "));
        return;
    }
    let worst = u.iter().filter_map(|u| u.spread).fold(0.0f64, f64::max);
    wln!(
        o,
        "  ill-conditioned: {} of {} zeros, the lowest {}, spreads up to {worst:.1e} between two equivalent solves",
        u.len(),
        t.zeros.quoted.len(),
        cell(&u[0]),
    );
}

/// The first lines of a data sheet without the paper's sets: technique, configuration, size,
/// rigid inertias and the free modes.
fn sheet_header(s: &Sheet, source: &str, rows: &[Annotation]) -> String {
    let mut o = String::new();
    let size = match (s.technique.as_str(), s.skeleton) {
        ("exact", _) => "distributed parameters".to_string(),
        (_, Some(k)) => format!("{} per link, {k} skeleton", s.per_link),
        _ => format!("{} per link", s.per_link),
    };
    let conf: String = s
        .configuration_deg
        .iter()
        .map(|(j, d)| format!(", {j} at {d}°"))
        .collect();
    let locks = if s.locks.is_empty() {
        String::new()
    } else {
        format!(", locked: {}", s.locks.join(", "))
    };
    let dof = if s.chain.n_dof == 0 {
        String::new()
    } else {
        format!(", {} DOF", s.chain.n_dof)
    };
    wln!(
        o,
        "Data sheet: technique {}, {size}, {} joints{conf}{locks}{dof} ({source})",
        s.technique,
        s.joints
    );
    wln!(o, "Frequencies in rad/s, damping 0; ±x j imaginary pair, ±x real pair, ±a±b j complex quadruple.");
    let inertia: Vec<String> = s
        .chain
        .rigid_inertia
        .iter()
        .map(|(j, m)| format!("{j} {m:.4} kg m²"))
        .collect();
    wln!(o, "Rigid inertia: {}", inertia.join(", "));
    push_set(
        &mut o,
        "Free modes (non-zero roots of Δ)",
        &SheetRow {
            computed: &s.chain.free_modes,
            reference: None,
        },
        "/free_modes",
        rows,
    );
    o
}
