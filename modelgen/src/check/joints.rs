//! The `[[joint]]` tables: gear ratio, motor-side inertias, in-joint stiffnesses, configuration
//! angles.

use std::collections::BTreeMap;

use crate::error::Error;
use crate::ir::*;
use crate::spec::*;

use super::Checker;

impl Checker<'_> {
    /// Checks every joint and declares its parameters; `names` holds the names taken so far.
    pub(super) fn joints(
        &mut self,
        spec: &Spec,
        names: &mut BTreeMap<String, String>,
    ) -> Result<Vec<Joint>, Error> {
        let mut joints = Vec::new();
        for (i, j) in spec.joints.get_ref().iter().enumerate() {
            let key = format!("joint[{i}]");
            let name = self.name(&j.name, &format!("{key}.name"), names)?;
            let n = self.number(
                &j.gear_ratio,
                &format!("{key}.gear_ratio"),
                "",
                Bound::NonZero,
            )?;
            let mut motor = 0.0;
            for (v, field) in [
                (&j.rotor_inertia, "rotor_inertia"),
                (&j.tachometer_inertia, "tachometer_inertia"),
                (&j.wave_generator_inertia, "wave_generator_inertia"),
            ] {
                if let Some(v) = v {
                    motor += self.non_negative(v, &format!("{key}.{field}"), "kg m²")?;
                }
            }
            let direction = match &j.rotor_direction {
                None => 1.0,
                Some(d) if *d.get_ref() == 1 || *d.get_ref() == -1 => *d.get_ref() as f64,
                Some(d) => {
                    return Err(self.err(
                        d.span(),
                        &format!("{key}.rotor_direction"),
                        format!("rotor_direction must be 1 or -1, got {}", d.get_ref()),
                        None,
                    ))
                }
            };
            let gear_ratio = self.param(
                format!("{name}.gear_ratio"),
                n,
                (ParamKind::GearRatio, Bound::NonZero),
                format!("gear ratio of {name}"),
                Some(j.gear_ratio.span()),
            );
            let motor_inertia = self.param(
                format!("{name}.motor_inertia"),
                motor,
                (ParamKind::Inertia, Bound::NonNegative),
                format!("motor-side inertia of {name} (rotor + tachometer + wave generator)"),
                None,
            );
            let gear_stiffness = match &j.gear_stiffness {
                Some(v) => {
                    let k = self.positive(v, &format!("{key}.gear_stiffness"), "N m/rad")?;
                    Some(self.param(
                        format!("{name}.gear_stiffness"),
                        k,
                        (ParamKind::Stiffness, Bound::Positive),
                        format!("gear stiffness of {name}"),
                        Some(v.span()),
                    ))
                }
                None => None,
            };
            let torquemeter_stiffness = match &j.torquemeter_stiffness {
                Some(v) => {
                    let k = self.positive(v, &format!("{key}.torquemeter_stiffness"), "N m/rad")?;
                    Some(self.param(
                        format!("{name}.torquemeter_stiffness"),
                        k,
                        (ParamKind::Stiffness, Bound::Positive),
                        format!("torquemeter stiffness of {name}"),
                        Some(v.span()),
                    ))
                }
                None => None,
            };
            let angle = if i == 0 {
                if let Some(c) = &j.configuration_deg {
                    return Err(self.err(
                        c.span(),
                        &format!("{key}.configuration_deg"),
                        "the base joint's angle does not enter the linear model".into(),
                        Some("remove it; configuration angles start at joint 2"),
                    ));
                }
                None
            } else {
                let deg = match &j.configuration_deg {
                    Some(c) => {
                        self.number(c, &format!("{key}.configuration_deg"), "deg", Bound::Finite)?
                    }
                    None => 0.0,
                };
                Some(self.param(
                    format!("theta{}", i + 1),
                    deg.to_radians(),
                    (ParamKind::Angle, Bound::Finite),
                    format!(
                        "configuration angle of {name} (link {} relative to link {i})",
                        i + 1
                    ),
                    j.configuration_deg.as_ref().map(|c| c.span()),
                ))
            };
            joints.push(Joint {
                name,
                gear_ratio,
                motor_inertia,
                gear_stiffness,
                torquemeter_stiffness,
                rotor_direction: direction,
                angle,
            });
        }
        Ok(joints)
    }
}
