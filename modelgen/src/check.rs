//! From a parsed [`Spec`] to a checked [`Arm`]: physical validity, references, parameters.

use std::collections::BTreeSet;
use std::ops::Range;

use toml::Spanned;

use crate::error::{Error, Source};
use crate::ir::*;
use crate::spec::*;

/// Parses and checks a spec text. `file` is used in messages.
pub fn parse_str(file: impl AsRef<std::path::Path>, text: &str) -> Result<Arm, Error> {
    let src = Source::new(file, text);
    let spec: Spec = toml::from_str(text).map_err(|e| syntax_error(&src, &e))?;
    Checker {
        src: &src,
        params: Vec::new(),
    }
    .arm(&spec)
}

/// Reads, parses and checks a spec file.
pub fn parse_file(path: impl AsRef<std::path::Path>) -> Result<Arm, Error> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_str(path, &text)
}

fn syntax_error(src: &Source, e: &toml::de::Error) -> Error {
    let span = e.span().unwrap_or(0..0);
    let mut message = e.message().trim().to_string();
    if let Some(first) = message.lines().next() {
        message = first.to_string();
    }
    Error::Syntax {
        location: src.location(span.start),
        key: src.key_path_at(span.start),
        message,
    }
}

struct Checker<'a> {
    src: &'a Source,
    params: Vec<Param>,
}

fn is_ident(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase() || c == '_')
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !matches!(
            s,
            "self" | "super" | "crate" | "mod" | "fn" | "type" | "struct" | "impl"
        )
}

impl Checker<'_> {
    fn err(&self, span: Range<usize>, key: &str, msg: String, hint: Option<&str>) -> Error {
        self.src
            .invalid(span, key, msg, hint.map(|h| h.to_string()))
    }

    fn name(
        &self,
        v: &Spanned<String>,
        key: &str,
        seen: &mut BTreeSet<String>,
    ) -> Result<String, Error> {
        let s = v.get_ref();
        if !is_ident(s) {
            return Err(self.err(
                v.span(),
                key,
                format!("name must be a lower-case identifier, got {s:?}"),
                Some("use letters a-z, digits and '_', starting with a letter, e.g. \"link1\""),
            ));
        }
        if !seen.insert(s.clone()) {
            return Err(self.err(v.span(), key, format!("name {s:?} is used twice"), None));
        }
        Ok(s.clone())
    }

    /// A finite number satisfying `ok`, described by `what` in the message.
    fn number(
        &self,
        v: &Spanned<f64>,
        key: &str,
        unit: &str,
        ok: fn(f64) -> bool,
        what: &str,
    ) -> Result<f64, Error> {
        let x = *v.get_ref();
        if !x.is_finite() {
            return Err(self.err(
                v.span(),
                key,
                format!("must be a finite number, got {x}"),
                None,
            ));
        }
        if !ok(x) {
            let field = key.rsplit('.').next().unwrap_or(key);
            return Err(self.err(
                v.span(),
                key,
                format!(
                    "{field} must be {what}{}, got {x}",
                    if unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {unit}")
                    }
                ),
                None,
            ));
        }
        Ok(x)
    }

    fn positive(&self, v: &Spanned<f64>, key: &str, unit: &str) -> Result<f64, Error> {
        self.number(v, key, unit, |x| x > 0.0, "> 0")
    }

    fn non_negative(&self, v: &Spanned<f64>, key: &str, unit: &str) -> Result<f64, Error> {
        self.number(v, key, unit, |x| x >= 0.0, ">= 0")
    }

    fn param(&mut self, name: String, default: f64, kind: ParamKind, doc: String) -> ParamId {
        let ident = name.replace('.', "_");
        self.params.push(Param {
            name,
            ident,
            default,
            kind,
            doc,
        });
        ParamId(self.params.len() - 1)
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
        Ok(Yoke {
            length,
            com,
            mass: self.param(
                format!("{pname}.mass"),
                mass,
                ParamKind::Mass,
                format!("mass of {pname}"),
            ),
            inertia: self.param(
                format!("{pname}.inertia"),
                inertia,
                ParamKind::Inertia,
                format!("inertia of {pname} about its centre of mass"),
            ),
        })
    }

    fn arm(mut self, spec: &Spec) -> Result<Arm, Error> {
        let mut names = BTreeSet::new();
        let arm_name = self.name(&spec.name, "name", &mut BTreeSet::new())?;
        if spec.links.get_ref().is_empty() {
            return Err(self.err(
                spec.links.span(),
                "link",
                "an arm needs at least one [[link]]".into(),
                None,
            ));
        }
        if spec.links.get_ref().len() != spec.joints.get_ref().len() {
            return Err(self.err(
                spec.joints.span(),
                "joint",
                format!(
                    "{} links need {} joints (joint k drives link k), got {}",
                    spec.links.get_ref().len(),
                    spec.links.get_ref().len(),
                    spec.joints.get_ref().len()
                ),
                None,
            ));
        }

        let mut links = Vec::new();
        for (i, l) in spec.links.get_ref().iter().enumerate() {
            let key = format!("link[{i}]");
            let name = self.name(&l.name, &format!("{key}.name"), &mut names)?;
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
                    return Err(self.err(
                        l.name.span(),
                        &key,
                        "missing field `mass` (or `mass_per_length`)".into(),
                        Some("the flexible part's mass in kg, e.g. mass = 6.5"),
                    ))
                }
            };
            let ei = self.param(
                format!("{name}.ei"),
                ei,
                ParamKind::BendingStiffness,
                format!("bending stiffness EI of {name}"),
            );
            let mass = self.param(
                format!("{name}.mass"),
                mass,
                ParamKind::Mass,
                format!("mass of the flexible part of {name}"),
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
            links.push(Link {
                name,
                length,
                ei,
                mass,
                root_yoke,
                tip_yoke,
            });
        }

        let mut joints = Vec::new();
        for (i, j) in spec.joints.get_ref().iter().enumerate() {
            let key = format!("joint[{i}]");
            let name = self.name(&j.name, &format!("{key}.name"), &mut names)?;
            let n = self.number(
                &j.gear_ratio,
                &format!("{key}.gear_ratio"),
                "",
                |x| x != 0.0,
                "non-zero",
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
                ParamKind::GearRatio,
                format!("gear ratio of {name}"),
            );
            let motor_inertia = self.param(
                format!("{name}.motor_inertia"),
                motor,
                ParamKind::Inertia,
                format!("motor-side inertia of {name} (rotor + tachometer + wave generator)"),
            );
            let gear_stiffness = match &j.gear_stiffness {
                Some(v) => {
                    let k = self.positive(v, &format!("{key}.gear_stiffness"), "N m/rad")?;
                    Some(self.param(
                        format!("{name}.gear_stiffness"),
                        k,
                        ParamKind::Stiffness,
                        format!("gear stiffness of {name}"),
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
                        ParamKind::Stiffness,
                        format!("torquemeter stiffness of {name}"),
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
                    Some(c) => self.number(
                        c,
                        &format!("{key}.configuration_deg"),
                        "deg",
                        |_| true,
                        "finite",
                    )?,
                    None => 0.0,
                };
                Some(self.param(
                    format!("theta{}", i + 1),
                    deg.to_radians(),
                    ParamKind::Angle,
                    format!(
                        "configuration angle of {name} (link {} relative to link {i})",
                        i + 1
                    ),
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

        let link_index = |s: &Spanned<String>| links.iter().position(|l| &l.name == s.get_ref());
        let mut bodies = Vec::new();
        for (i, b) in spec.bodies.iter().enumerate() {
            let key = format!("body[{i}]");
            let name = self.name(&b.name, &format!("{key}.name"), &mut names)?;
            let link = link_index(&b.link).ok_or_else(|| {
                self.err(
                    b.link.span(),
                    &format!("{key}.link"),
                    format!("no link named {:?}", b.link.get_ref()),
                    Some(&format!(
                        "links are: {}",
                        links
                            .iter()
                            .map(|l| l.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )),
                )
            })?;
            let pos = b.position.get_ref();
            if pos.len() != 2 || pos.iter().any(|x| !x.is_finite()) {
                return Err(self.err(
                    b.position.span(),
                    &format!("{key}.position"),
                    format!("position must be two finite numbers [x, y] in m, got {pos:?}"),
                    None,
                ));
            }
            let mass = self.non_negative(&b.mass, &format!("{key}.mass"), "kg")?;
            let inertia = match &b.inertia {
                Some(v) => self.non_negative(v, &format!("{key}.inertia"), "kg m²")?,
                None => 0.0,
            };
            let mass = self.param(
                format!("{name}.mass"),
                mass,
                ParamKind::Mass,
                format!("mass of {name}"),
            );
            let inertia = self.param(
                format!("{name}.inertia"),
                inertia,
                ParamKind::Inertia,
                format!("inertia of {name} about its centre of mass"),
            );
            bodies.push(Body {
                name,
                link,
                position: [pos[0], pos[1]],
                mass,
                inertia,
            });
        }

        let mut sensors = Vec::new();
        let mut sensor_names = BTreeSet::new();
        for (i, s) in spec.sensors.iter().enumerate() {
            let key = format!("sensor[{i}]");
            let name = self.name(&s.name, &format!("{key}.name"), &mut sensor_names)?;
            let joint = |this: &Self| -> Result<usize, Error> {
                let j = s.joint.as_ref().ok_or_else(|| {
                    this.err(
                        s.kind.span(),
                        &format!("{key}.joint"),
                        format!("a {} needs `joint = \"…\"`", s.kind.get_ref()),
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
                            None,
                        )
                    })
            };
            let kind = match s.kind.get_ref().as_str() {
                "encoder" => SensorKind::Encoder {
                    joint: joint(&self)?,
                },
                "tachometer" => SensorKind::Tachometer {
                    joint: joint(&self)?,
                },
                "gyrometer" => {
                    let l = s.link.as_ref().ok_or_else(|| {
                        self.err(
                            s.kind.span(),
                            &format!("{key}.link"),
                            "a gyrometer needs `link = \"…\"`".into(),
                            None,
                        )
                    })?;
                    let link = link_index(l).ok_or_else(|| {
                        self.err(
                            l.span(),
                            &format!("{key}.link"),
                            format!("no link named {:?}", l.get_ref()),
                            None,
                        )
                    })?;
                    SensorKind::Gyrometer { link }
                }
                other => {
                    return Err(self.err(
                        s.kind.span(),
                        &format!("{key}.kind"),
                        format!("unknown sensor kind {other:?}"),
                        Some("one of \"encoder\", \"tachometer\", \"gyrometer\""),
                    ))
                }
            };
            sensors.push(Sensor { name, kind });
        }

        let mut models = Vec::new();
        let mut model_names = BTreeSet::new();
        for (i, m) in spec.models.iter().enumerate() {
            let key = format!("model[{i}]");
            let name = self.name(&m.name, &format!("{key}.name"), &mut model_names)?;
            let technique = match m.technique.get_ref().as_str() {
                "fictitious" => {
                    let s = m.springs.as_ref().ok_or_else(|| {
                        self.err(
                            m.technique.span(),
                            &format!("{key}.springs"),
                            "the fictitious technique needs `springs = N`".into(),
                            None,
                        )
                    })?;
                    let n = *s.get_ref();
                    if !(1..=256).contains(&n) {
                        return Err(self.err(
                            s.span(),
                            &format!("{key}.springs"),
                            format!("springs must be between 1 and 256 per link, got {n}"),
                            None,
                        ));
                    }
                    Technique::Fictitious {
                        springs: n as usize,
                    }
                }
                other => {
                    return Err(self.err(
                        m.technique.span(),
                        &format!("{key}.technique"),
                        format!("unknown technique {other:?}"),
                        Some("available: \"fictitious\""),
                    ))
                }
            };
            models.push(ModelRequest { name, technique });
        }

        Ok(Arm {
            name: arm_name,
            file: self.src.file.clone(),
            links,
            joints,
            bodies,
            sensors,
            models,
            params: self.params,
        })
    }
}
