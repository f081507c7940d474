//! The `[[body]]` tables: point masses and inertias on a link.

use std::collections::BTreeMap;
use std::ops::Range;

use crate::error::Error;
use crate::ir::*;
use crate::spec::*;

use super::Checker;

impl Checker<'_> {
    /// Checks every body (its link among `links`) and declares its parameters; `names` holds
    /// the names taken so far.
    pub(super) fn bodies(
        &mut self,
        spec: &Spec,
        links: &[Link],
        names: &mut BTreeMap<String, String>,
    ) -> Result<Vec<Body>, Error> {
        let mut bodies = Vec::new();
        for (i, b) in spec.bodies.iter().enumerate() {
            let key = format!("body[{i}]");
            let name = self.name(&b.name, &format!("{key}.name"), names)?;
            let link = self.link_ref(links, &b.link, &format!("{key}.link"))?;
            let spans: Vec<Range<usize>> = b.position.get_ref().iter().map(|x| x.span()).collect();
            let pos: Vec<f64> = b.position.get_ref().iter().map(|x| *x.get_ref()).collect();
            if pos.len() != 2 || pos.iter().any(|x| !x.is_finite()) {
                return Err(self.err(
                    b.position.span(),
                    &format!("{key}.position"),
                    format!("position must be two finite numbers [x, y] in m, got {pos:?}"),
                    None,
                ));
            }
            if let Some(why) = links[link].off_link(pos[0]) {
                return Err(self.err(spans[0].clone(), &format!("{key}.position"), why, None));
            }
            let mass = self.non_negative(&b.mass, &format!("{key}.mass"), "kg")?;
            let inertia = match &b.inertia {
                Some(v) => self.non_negative(v, &format!("{key}.inertia"), "kg m²")?,
                None => 0.0,
            };
            let mass = self.param(
                format!("{name}.mass"),
                mass,
                (ParamKind::Mass, Bound::NonNegative),
                format!("mass of {name}"),
                Some(b.mass.span()),
            );
            let inertia = self.param(
                format!("{name}.inertia"),
                inertia,
                (ParamKind::Inertia, Bound::NonNegative),
                format!("inertia of {name} about its centre of mass"),
                b.inertia.as_ref().map(|v| v.span()),
            );
            let link_name = &links[link].name;
            let position_params = [0, 1].map(|k| {
                self.param(
                    format!("{name}.position_{}", ["x", "y"][k]),
                    pos[k],
                    (ParamKind::Length, Bound::Finite),
                    format!(
                        "{} of the centre of mass of {name} in {link_name}'s frame (valid on the rigid piece its spec position puts it on)",
                        ["abscissa", "ordinate"][k]
                    ),
                    Some(spans[k].clone()),
                )
            });
            bodies.push(Body {
                name,
                link,
                position: [pos[0], pos[1]],
                position_params,
                mass,
                inertia,
            });
        }
        Ok(bodies)
    }
}
