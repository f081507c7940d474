//! The `[[link]]` tables: length, bending stiffness, mass, yokes, rotary inertia factor.

use std::collections::BTreeMap;

use toml::Spanned;

use crate::error::Error;
use crate::ir::*;
use crate::spec::*;

use super::Checker;

impl Checker<'_> {
    /// Checks every link and declares its parameters; `names` holds the names taken so far.
    pub(super) fn links(
        &mut self,
        spec: &Spec,
        names: &mut BTreeMap<String, String>,
    ) -> Result<Vec<Link>, Error> {
        let mut links = Vec::new();
        for (i, l) in spec.links.get_ref().iter().enumerate() {
            let key = format!("link[{i}]");
            let name = self.name(&l.name, &format!("{key}.name"), names)?;
            let length = self.positive(&l.length, &format!("{key}.length"), "m")?;
            let ei = self.positive(&l.ei, &format!("{key}.ei"), "N m²")?;
            let mass = match (&l.mass, &l.mass_per_length) {
                (Some(m), None) => self.positive(m, &format!("{key}.mass"), "kg")?,
                (None, Some(mpl)) => {
                    self.positive(mpl, &format!("{key}.mass_per_length"), "kg/m")? * length
                }
                (Some(m), Some(_)) => {
                    return Err(self.err(
                        m.span(),
                        &format!("{key}.mass"),
                        "give either mass or mass_per_length, not both".into(),
                        None,
                    ))
                }
                (None, None) => {
                    // At the `[[link]]` header, like toml's own missing-key errors.
                    let at = self
                        .src
                        .array_table_header("link", i)
                        .unwrap_or(l.name.span().start);
                    return Err(self.err(
                        at..at,
                        &format!("{key}.mass"),
                        "missing key `mass` (or `mass_per_length`)".into(),
                        Some("the flexible part's mass in kg, e.g. mass = 6.5"),
                    ));
                }
            };
            let ei = self.param(
                format!("{name}.ei"),
                ei,
                (ParamKind::BendingStiffness, Bound::Positive),
                format!("bending stiffness EI of {name}"),
                Some(l.ei.span()),
            );
            let mass = self.param(
                format!("{name}.mass"),
                mass,
                (ParamKind::Mass, Bound::Positive),
                format!("mass of the flexible part of {name}"),
                l.mass.as_ref().map(|m| m.span()),
            );
            let root_yoke = match &l.root_yoke {
                Some(y) => {
                    Some(self.yoke(y, &format!("{key}.root_yoke"), &format!("{name}.root_yoke"))?)
                }
                None => None,
            };
            let tip_yoke = match &l.tip_yoke {
                Some(y) => {
                    Some(self.yoke(y, &format!("{key}.tip_yoke"), &format!("{name}.tip_yoke"))?)
                }
                None => None,
            };
            let factor = match &l.rotary_inertia_factor {
                Some(v) => self.non_negative(v, &format!("{key}.rotary_inertia_factor"), "")?,
                None => 1.0,
            };
            let rotary_inertia_factor = self.param(
                format!("{name}.rotary_inertia_factor"),
                factor,
                (ParamKind::Factor, Bound::NonNegative),
                format!(
                    "factor on the rotary inertia of the beam pieces of {name} (1: uniform bars)"
                ),
                l.rotary_inertia_factor.as_ref().map(|v| v.span()),
            );
            links.push(Link {
                name,
                length,
                ei,
                mass,
                root_yoke,
                tip_yoke,
                rotary_inertia_factor,
            });
        }
        Ok(links)
    }

    fn yoke(&mut self, y: &YokeSpec, key: &str, pname: &str) -> Result<Yoke, Error> {
        let length = self.non_negative(&y.length, &format!("{key}.length"), "m")?;
        let mass = self.non_negative(&y.mass, &format!("{key}.mass"), "kg")?;
        let inertia = match &y.inertia {
            Some(v) => self.non_negative(v, &format!("{key}.inertia"), "kg m²")?,
            None => 0.0,
        };
        let com = match &y.com {
            Some(v) => {
                let c = self.non_negative(v, &format!("{key}.com"), "m")?;
                if c > length {
                    return Err(self.err(
                        v.span(),
                        &format!("{key}.com"),
                        format!("com must lie within the yoke (0 ..= {length} m), got {c}"),
                        None,
                    ));
                }
                c
            }
            None => length / 2.0,
        };
        let length_param = self.param(
            format!("{pname}.length"),
            length,
            (ParamKind::Length, Bound::NonNegative),
            format!("length of {pname} along the link axis"),
            Some(y.length.span()),
        );
        Ok(Yoke {
            length,
            length_param,
            com,
            com_given: y.com.is_some(),
            mass: self.param(
                format!("{pname}.mass"),
                mass,
                (ParamKind::Mass, Bound::NonNegative),
                format!("mass of {pname}"),
                Some(y.mass.span()),
            ),
            inertia: self.param(
                format!("{pname}.inertia"),
                inertia,
                (ParamKind::Inertia, Bound::NonNegative),
                format!("inertia of {pname} about its centre of mass"),
                y.inertia.as_ref().map(|v| v.span()),
            ),
        })
    }

    /// A reference to a link by name, or an error listing the links.
    pub(super) fn link_ref(
        &self,
        links: &[Link],
        r: &Spanned<String>,
        key: &str,
    ) -> Result<usize, Error> {
        links
            .iter()
            .position(|l| &l.name == r.get_ref())
            .ok_or_else(|| {
                let names: Vec<&str> = links.iter().map(|l| l.name.as_str()).collect();
                self.err(
                    r.span(),
                    key,
                    format!("no link named {:?}", r.get_ref()),
                    Some(&format!("links are: {}", names.join(", "))),
                )
            })
    }
}
