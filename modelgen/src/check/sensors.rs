//! The `[[sensor]]` tables: what each output reads (a joint or a link).

use std::collections::BTreeMap;

use crate::error::Error;
use crate::ir::*;
use crate::spec::*;

use super::Checker;

impl Checker<'_> {
    /// Checks every sensor against `links` and `joints`; sensor names have their own namespace.
    pub(super) fn sensors(
        &self,
        spec: &Spec,
        links: &[Link],
        joints: &[Joint],
    ) -> Result<Vec<Sensor>, Error> {
        let mut sensors = Vec::new();
        let mut sensor_names = BTreeMap::new();
        for (i, s) in spec.sensors.iter().enumerate() {
            let key = format!("sensor[{i}]");
            let name = self.name(&s.name, &format!("{key}.name"), &mut sensor_names)?;
            let joint = |this: &Self, article: &str| -> Result<usize, Error> {
                let kind = s.kind.get_ref();
                if let Some(l) = &s.link {
                    return Err(this.err(
                        l.span(),
                        &format!("{key}.link"),
                        format!("{article} {kind} reads a joint, `link` does not apply"),
                        Some("remove it, or use kind = \"gyrometer\" for a link's angular rate"),
                    ));
                }
                let j = s.joint.as_ref().ok_or_else(|| {
                    this.err(
                        s.kind.span(),
                        &format!("{key}.joint"),
                        format!("{article} {kind} needs `joint = \"…\"`"),
                        None,
                    )
                })?;
                joints
                    .iter()
                    .position(|x| &x.name == j.get_ref())
                    .ok_or_else(|| {
                        this.err(
                            j.span(),
                            &format!("{key}.joint"),
                            format!("no joint named {:?}", j.get_ref()),
                            Some(&format!(
                                "joints are: {}",
                                joints
                                    .iter()
                                    .map(|j| j.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            )),
                        )
                    })
            };
            let kind = match s.kind.get_ref().as_str() {
                "encoder" => SensorKind::Encoder {
                    joint: joint(self, "an")?,
                },
                "tachometer" => SensorKind::Tachometer {
                    joint: joint(self, "a")?,
                },
                "torquemeter" => SensorKind::Torquemeter {
                    joint: joint(self, "a")?,
                },
                kind @ ("gyrometer" | "tip_position") => {
                    if let Some(j) = &s.joint {
                        return Err(self.err(
                            j.span(),
                            &format!("{key}.joint"),
                            format!("a {kind} reads a link, `joint` does not apply"),
                            Some("remove it, or use kind = \"encoder\" or \"tachometer\" for a joint"),
                        ));
                    }
                    let l = s.link.as_ref().ok_or_else(|| {
                        self.err(
                            s.kind.span(),
                            &format!("{key}.link"),
                            format!("a {kind} needs `link = \"…\"`"),
                            None,
                        )
                    })?;
                    let link = self.link_ref(links, l, &format!("{key}.link"))?;
                    if kind == "gyrometer" {
                        SensorKind::Gyrometer { link }
                    } else {
                        SensorKind::TipPosition { link }
                    }
                }
                other => {
                    return Err(self.err(
                        s.kind.span(),
                        &format!("{key}.kind"),
                        format!("unknown sensor kind {other:?}"),
                        Some("one of \"encoder\", \"tachometer\", \"gyrometer\", \"torquemeter\", \"tip_position\""),
                    ))
                }
            };
            sensors.push(Sensor { name, kind });
        }
        Ok(sensors)
    }
}
