//! The writers of a [`LinearModel`] for control design tools: JSON ([`json`]), an
//! Octave/MATLAB script ([`octave`]) and CSV tables ([`csv`]). Numbers are written in the
//! shortest form that reads back to the same `f64`.

use std::fmt::Write as _;

use nalgebra::DMatrix;
use serde_json::{json, Value};

use crate::model::linear::LinearModel;
use crate::Error;

fn header_json(m: &LinearModel) -> Value {
    let h = &m.header;
    let params: serde_json::Map<String, Value> = h
        .parameters
        .iter()
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    json!({
        "technique": h.technique,
        "per_link": h.per_link,
        "variant": h.variant,
        "skeleton": h.skeleton,
        "joints": h.joints,
        "model": h.model,
        "theta2_deg": h.theta2_deg,
        "damping_ratio": h.damping,
        "spec": h.spec,
        "parameters": params,
    })
}

/// The JSON form of `m`: names, `M D K B C`, `state_space: {states, A, B, C, D}`, `header`;
/// matrices as lists of rows.
pub fn json(m: &LinearModel) -> Result<Value, Error> {
    let ss = m.state_space()?;
    Ok(json!({
        "coordinates": m.coordinates,
        "inputs": m.inputs,
        "outputs": m.outputs,
        "output_is_rate": m.output_is_rate,
        "M": rows(&m.mass),
        "D": rows(&m.damping),
        "K": rows(&m.stiffness),
        "B": rows(&m.input),
        "C": rows(&m.output),
        "state_space": {
            "states": ss.states,
            "A": rows(&ss.a),
            "B": rows(&ss.b),
            "C": rows(&ss.c),
            "D": rows(&ss.d),
        },
        "header": header_json(m),
    }))
}

/// An Octave/MATLAB script: the names, the second-order matrices in the struct
/// `second_order` (fields `M D K B C`), `A B C D`, and `sys = ss(A, B, C, D)` with the input,
/// output and state names. Octave needs its `control` package (`pkg load control`, which
/// MATLAB skips).
pub fn octave(m: &LinearModel) -> Result<String, Error> {
    let ss = m.state_space()?;
    let h = &m.header;
    let mut o = String::new();
    let _ = writeln!(o, "% {}", title(m));
    let _ = writeln!(
        o,
        "% Written by `secaflex export`. State x = [q; dq/dt]; outputs with output_is_rate true"
    );
    let _ = writeln!(
        o,
        "% read dq/dt (second_order.C applies to dq/dt for them). Run it: `run file.m`."
    );
    o.push_str("if exist('OCTAVE_VERSION', 'builtin')\n  pkg load control\nend\n");
    let _ = writeln!(
        o,
        "header = struct('technique', {}, 'per_link', {}, 'variant', {}, 'skeleton', {}, ...",
        m_str(&h.technique),
        h.per_link,
        m_str(&h.variant),
        m_str(h.skeleton.as_deref().unwrap_or(""))
    );
    let _ = writeln!(
        o,
        "  'joints', {}, 'model', {}, 'theta2_deg', {}, 'damping_ratio', {}, 'spec', {});",
        m_str(&h.joints),
        m_str(&h.model),
        h.theta2_deg.map_or("[]".to_string(), num),
        num(h.damping),
        m_str(&h.spec)
    );
    o.push_str("parameters = {\n");
    for (n, v) in &h.parameters {
        let _ = writeln!(o, "  {}, {}", m_str(n), num(*v));
    }
    o.push_str("};\n");
    let _ = writeln!(o, "coordinates = {};", m_cell(&m.coordinates));
    let _ = writeln!(o, "inputs = {};", m_cell(&m.inputs));
    let _ = writeln!(o, "outputs = {};", m_cell(&m.outputs));
    let _ = writeln!(o, "states = {};", m_cell(&ss.states));
    let rate: Vec<&str> = m
        .output_is_rate
        .iter()
        .map(|&r| if r { "true" } else { "false" })
        .collect();
    let _ = writeln!(o, "output_is_rate = [{}];", rate.join(", "));
    for (name, mat) in m.second_order() {
        o.push_str(&m_matrix(&format!("second_order.{name}"), mat));
    }
    for (name, mat) in [("A", &ss.a), ("B", &ss.b), ("C", &ss.c)] {
        o.push_str(&m_matrix(name, mat));
    }
    let _ = writeln!(o, "D = zeros({}, {});", ss.d.nrows(), ss.d.ncols());
    o.push_str(
        "sys = ss(A, B, C, D, 'InputName', inputs, 'OutputName', outputs, 'StateName', states);\n",
    );
    Ok(o)
}

/// CSV tables, `(file name, contents)`: `M D K B C` and `A B C D` of the first-order form
/// (`ss_A.csv` …), names in the header row and the first column; `header.csv` (key, value:
/// the header, then the parameters).
pub fn csv(m: &LinearModel) -> Result<Vec<(String, String)>, Error> {
    let ss = m.state_space()?;
    let q = &m.coordinates;
    let mut files = Vec::new();
    let so = [q, q, q, q, &m.outputs];
    let cols = [q, q, q, &m.inputs, q];
    for ((name, mat), (r, c)) in m.second_order().into_iter().zip(so.iter().zip(cols)) {
        files.push((format!("{name}.csv"), csv_table(name, mat, r, c)));
    }
    let (x, u, y) = (&ss.states, &m.inputs, &m.outputs);
    for (name, mat, r, c) in [
        ("A", &ss.a, x, x),
        ("B", &ss.b, x, u),
        ("C", &ss.c, y, x),
        ("D", &ss.d, y, u),
    ] {
        files.push((format!("ss_{name}.csv"), csv_table(name, mat, r, c)));
    }
    let h = &m.header;
    let mut t = String::from("key,value\n");
    let fields = [
        ("technique", h.technique.clone()),
        ("per_link", h.per_link.to_string()),
        ("variant", h.variant.clone()),
        ("skeleton", h.skeleton.clone().unwrap_or_default()),
        ("joints", h.joints.clone()),
        ("model", h.model.clone()),
        ("theta2_deg", h.theta2_deg.map(num).unwrap_or_default()),
        ("damping_ratio", num(h.damping)),
        ("spec", h.spec.clone()),
    ];
    for (k, v) in fields {
        let _ = writeln!(t, "{},{}", csv_cell(k), csv_cell(&v));
    }
    for (n, v) in &h.parameters {
        let _ = writeln!(t, "{},{}", csv_cell(n), num(*v));
    }
    let rate: Vec<String> = m
        .outputs
        .iter()
        .zip(&m.output_is_rate)
        .filter(|(_, &r)| r)
        .map(|(n, _)| n.clone())
        .collect();
    let _ = writeln!(t, "rate_outputs,{}", csv_cell(&rate.join(" ")));
    files.push(("header.csv".to_string(), t));
    Ok(files)
}

/// One line: technique, size, joints, configuration, damping, spec.
pub fn title(m: &LinearModel) -> String {
    let h = &m.header;
    let theta = h
        .theta2_deg
        .map(|d| format!(", theta2 = {} deg", num(d)))
        .unwrap_or_default();
    format!(
        "{} model ({} per link{}), {} joints{theta}, damping ratio {}, {} DOF, from {}",
        h.technique,
        h.per_link,
        if h.variant.is_empty() {
            String::new()
        } else {
            format!(", {}", h.variant)
        },
        h.joints,
        num(h.damping),
        m.coordinates.len(),
        h.spec
    )
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// The shortest decimal that reads back as `v` (exponent form for very small or large values).
fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".to_string()
    } else if (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn m_str(s: &str) -> String {
    format!("'{}'", s.replace('\'', "''"))
}

fn m_cell(names: &[String]) -> String {
    let items: Vec<String> = names.iter().map(|n| m_str(n)).collect();
    format!("{{{}}}", items.join(", "))
}

fn m_matrix(name: &str, m: &DMatrix<f64>) -> String {
    if m.is_empty() {
        return format!("{name} = zeros({}, {});\n", m.nrows(), m.ncols());
    }
    let mut o = format!("{name} = [\n");
    for r in m.row_iter() {
        let cells: Vec<String> = r.iter().map(|&v| num(v)).collect();
        let _ = writeln!(o, "  {}", cells.join(" "));
    }
    o.push_str("];\n");
    o
}

fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn csv_table(name: &str, m: &DMatrix<f64>, rows: &[String], cols: &[String]) -> String {
    let mut o = csv_cell(name);
    for c in cols {
        o.push(',');
        o.push_str(&csv_cell(c));
    }
    o.push('\n');
    for (r, label) in m.row_iter().zip(rows) {
        o.push_str(&csv_cell(label));
        for &v in r.iter() {
            o.push(',');
            o.push_str(&num(v));
        }
        o.push('\n');
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The numbers the writers print read back to the same `f64`.
    #[test]
    fn numbers_round_trip() {
        for v in [
            1.0 / 3.0,
            -2.5e-7,
            6.02e23,
            0.0,
            1e-4,
            123.456,
            f64::MIN_POSITIVE,
        ] {
            assert_eq!(num(v).parse::<f64>().unwrap(), v, "{}", num(v));
        }
    }
}
