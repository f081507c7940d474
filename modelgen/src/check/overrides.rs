//! A spec value replaced after the check: [`Arm::with_value`] gives the arm that the spec
//! edited to hold that value gives, through the same rules ([`crate::ir::Bound`], and for the
//! geometry the rules that tie it to the rest of the arm).
//!
//! Most parameters enter the matrices as runtime values, so replacing the default is all an
//! edit does. The geometry (yoke lengths, body positions) also decides, at derivation time,
//! which rigid piece a body rides on and where shapes are sampled: a model derived from the
//! arm with the default replaced is the one the edited spec gives, a runtime value is not.

use crate::error::Error;
use crate::ir::{Arm, ParamKind};

impl Arm {
    /// True if `name` is a geometry parameter (a yoke length or a body position): a change
    /// of it needs a new derivation (see [`Arm::with_value`]).
    pub fn is_geometry(&self, name: &str) -> bool {
        self.param(name)
            .is_some_and(|id| self.params[id.0].kind == ParamKind::Length)
    }

    /// The arm the spec edited to give `name` the value `value` checks to: `value` passes the
    /// parameter's bound (the spec's wording, naming the parameter), and a yoke length stays
    /// at or beyond the yoke's given centre of mass.
    pub fn with_value(&self, name: &str, value: f64) -> Result<Arm, Error> {
        self.check_value(name, value)?;
        let id = self
            .param(name)
            .ok_or_else(|| Error::Request(format!("unknown parameter {name:?}")))?;
        let mut arm = self.clone();
        arm.params[id.0].default = value;
        for link in &mut arm.links {
            for y in [&mut link.root_yoke, &mut link.tip_yoke]
                .into_iter()
                .flatten()
            {
                if y.length_param != id {
                    continue;
                }
                if y.com_given && y.com > value {
                    return Err(Error::Request(format!(
                        "parameter {name}: com must lie within the yoke (0 ..= {value} m), got {}",
                        y.com
                    )));
                }
                y.length = value;
                if !y.com_given {
                    y.com = value / 2.0;
                }
            }
        }
        for b in &mut arm.bodies {
            for k in 0..2 {
                if b.position_params[k] == id {
                    b.position[k] = value;
                }
            }
        }
        // A shorter yoke may leave a body off its link, as in the edited spec.
        for b in &arm.bodies {
            if let Some(why) = arm.links[b.link].off_link(b.position[0]) {
                return Err(Error::Request(format!(
                    "parameter {name}: body {}: {why}",
                    b.name
                )));
            }
        }
        Ok(arm)
    }

    /// [`Arm::with_value`] for each geometry parameter among `sets` (the other values are
    /// runtime values, set on the model's parameters); the arm itself when there is none.
    pub fn with_geometry<'a>(
        &self,
        sets: impl IntoIterator<Item = (&'a str, f64)>,
    ) -> Result<Option<Arm>, Error> {
        let mut out: Option<Arm> = None;
        for (name, value) in sets {
            if self.is_geometry(name) {
                let next = out.as_ref().unwrap_or(self).with_value(name, value)?;
                out = Some(next);
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    const SPEC: &str = r#"
name = "arm"
[[link]]
name = "l1"
length = 1.0
ei = 10.0
mass = 1.0
tip_yoke = { length = 0.2, mass = 0.5, com = 0.1 }
[[joint]]
name = "j1"
gear_ratio = 10.0
[[body]]
name = "tool"
link = "l1"
position = [1.1, 0.0]
mass = 0.3
"#;

    /// The arm with a replaced geometry value is the arm of the edited text (field by field,
    /// spans apart: they point into different texts).
    #[test]
    fn replaced_value_is_the_edited_spec() {
        let arm = crate::parse_str("a.toml", SPEC).unwrap();
        let edited = crate::parse_str(
            "a.toml",
            &SPEC.replace("position = [1.1, 0.0]", "position = [0.5, 0.0]"),
        )
        .unwrap();
        let mut got = arm.with_value("tool.position_x", 0.5).unwrap();
        for (g, e) in got.params.iter_mut().zip(&edited.params) {
            g.source.clone_from(&e.source);
        }
        assert_eq!(got, edited);
        let short = arm.with_value("l1.tip_yoke.length", 0.05).unwrap_err();
        assert!(
            short.to_string().contains("com must lie within the yoke"),
            "{short}"
        );
        let neg = arm.with_value("l1.tip_yoke.length", -0.1).unwrap_err();
        assert!(
            neg.to_string().contains("length must be >= 0 m, got -0.1"),
            "{neg}"
        );
    }

    /// A body is off its link beyond the end of its tip yoke by more than the link's length:
    /// refused in the spec, by `--set` of its position, and when a shorter yoke leaves it
    /// there (as the edited spec would be refused). Lengths: 1.0 m beam + 0.2 m tip yoke.
    #[test]
    fn a_body_off_its_link_is_refused() {
        let far = SPEC.replace("position = [1.1, 0.0]", "position = [2.5, 0.0]");
        let e = crate::parse_str("a.toml", &far).unwrap_err().to_string();
        assert!(e.contains("body[0].position: x = 2.5 m is off l1"), "{e}");
        let arm = crate::parse_str("a.toml", SPEC).unwrap();
        let e = arm
            .with_value("tool.position_x", 2.5)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("parameter tool.position_x: x = 2.5 m is off l1"),
            "{e}"
        );
        assert!(arm.with_value("tool.position_x", 2.4).is_ok());
        assert!(arm.with_value("tool.position_x", -1.2).is_ok());
        assert!(arm.with_value("tool.position_x", -1.3).is_err());
        // At 2.3 m the body is within reach (2.4 m) until the tip yoke shrinks to 0.12 m.
        let edge = crate::parse_str(
            "a.toml",
            &SPEC.replace("position = [1.1, 0.0]", "position = [2.3, 0.0]"),
        )
        .unwrap();
        let e = edge
            .with_value("l1.tip_yoke.length", 0.12)
            .unwrap_err()
            .to_string();
        assert!(e.contains("body tool: x = 2.3 m is off l1"), "{e}");
    }
}
