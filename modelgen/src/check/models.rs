//! The `[[model]]` tables: which technique with which options, and the joint model.

use std::collections::BTreeMap;

use crate::error::Error;
use crate::ir::*;
use crate::spec::*;

use super::{Checker, TECHNIQUES};

/// Largest number of assumed modes per link a spec may ask.
const MAX_MODES: i64 = 32;

impl Checker<'_> {
    /// Checks every model request against the `joints` (flexible joints need a stiffness);
    /// model names have their own namespace.
    pub(super) fn models(&self, spec: &Spec, joints: &[Joint]) -> Result<Vec<ModelRequest>, Error> {
        let mut models = Vec::new();
        let mut model_names = BTreeMap::new();
        for (i, m) in spec.models.iter().enumerate() {
            let key = format!("model[{i}]");
            let name = self.name(&m.name, &format!("{key}.name"), &mut model_names)?;
            let technique = self.technique(m, &key)?;
            if let (false, Some(r)) = (matches!(technique, Technique::Polynomial { .. }), &m.reduce)
            {
                return Err(self.err(
                    r.span(),
                    &format!("{key}.reduce"),
                    "`reduce` applies to the polynomial technique only".into(),
                    Some("remove it, or use technique = \"polynomial\""),
                ));
            }
            if let (false, Some(t)) = (
                matches!(technique, Technique::Polynomial { .. }),
                &m.tip_curvature,
            ) {
                return Err(self.err(
                    t.span(),
                    &format!("{key}.tip_curvature"),
                    "`tip_curvature` applies to the polynomial technique only".into(),
                    Some("remove it, or use technique = \"polynomial\""),
                ));
            }
            self.options_belong(m, &key, technique)?;
            let joint_model = self.joint_model(m, &key, joints)?;
            models.push(ModelRequest {
                name,
                technique,
                joints: joint_model,
            });
        }
        Ok(models)
    }

    /// The technique of model `key` and its options.
    fn technique(&self, m: &ModelSpec, key: &str) -> Result<Technique, Error> {
        Ok(match m.technique.get_ref().as_str() {
            "fictitious" => {
                let s = m.springs.as_ref().ok_or_else(|| {
                    self.err(
                        m.technique.span(),
                        &format!("{key}.springs"),
                        "the fictitious technique needs `springs = N`".into(),
                        Some("the number of fictitious springs per link, e.g. springs = 2"),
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
            "assumed-modes" => self.assumed_modes(m, key)?,
            "polynomial" => {
                if let Some(s) = &m.springs {
                    return Err(self.err(
                        s.span(),
                        &format!("{key}.springs"),
                        "the polynomial technique has one superelement per link, `springs` does not apply".into(),
                        Some("remove it, or use reduce = \"truncate\" or \"project\" for 2 shape coordinates per link"),
                    ));
                }
                let reduce = match m.reduce.as_ref().map(|r| (r, r.get_ref().as_str())) {
                    None => None,
                    Some((_, "truncate")) => Some(Reduction::Truncate),
                    Some((_, "project")) => Some(Reduction::Project),
                    Some((r, other)) => return Err(self.err(
                        r.span(),
                        &format!("{key}.reduce"),
                        format!("unknown reduction {other:?}"),
                        Some(
                            "one of \"truncate\", \"project\" (or no `reduce` for the full model)",
                        ),
                    )),
                };
                Technique::Polynomial {
                    reduce,
                    tip_curvature: m.tip_curvature.as_ref().is_some_and(|t| *t.get_ref()),
                }
            }
            other => {
                return Err(self.err(
                    m.technique.span(),
                    &format!("{key}.technique"),
                    format!("unknown technique {other:?}"),
                    Some(TECHNIQUES),
                ))
            }
        })
    }

    /// The joint model of model `key` (rigid unless asked).
    fn joint_model(&self, m: &ModelSpec, key: &str, joints: &[Joint]) -> Result<JointModel, Error> {
        Ok(match m.joints.as_ref().map(|j| (j, j.get_ref().as_str())) {
            None | Some((_, "rigid")) => JointModel::Rigid,
            Some((j, "flexible")) => {
                if let Some(bad) = joints
                    .iter()
                    .find(|x| x.gear_stiffness.is_none() && x.torquemeter_stiffness.is_none())
                {
                    return Err(self.err(
                        j.span(),
                        &format!("{key}.joints"),
                        format!(
                            "flexible joints need a stiffness, and {} has none",
                            bad.name
                        ),
                        Some(
                            "give the joint gear_stiffness and/or torquemeter_stiffness (N m/rad)",
                        ),
                    ));
                }
                JointModel::Flexible
            }
            Some((j, other)) => {
                return Err(self.err(
                    j.span(),
                    &format!("{key}.joints"),
                    format!("unknown joint model {other:?}"),
                    Some("one of \"rigid\", \"flexible\""),
                ))
            }
        })
    }

    /// The options of an `assumed-modes` model: `modes = N` (1 ..= 32), `skeleton`.
    fn assumed_modes(&self, m: &ModelSpec, key: &str) -> Result<Technique, Error> {
        let s = m.modes.as_ref().ok_or_else(|| {
            self.err(
                m.technique.span(),
                &format!("{key}.modes"),
                "the assumed-modes technique needs `modes = N`".into(),
                Some("the number of cantilever-free modes per link, e.g. modes = 2"),
            )
        })?;
        let n = *s.get_ref();
        if !(1..=MAX_MODES).contains(&n) {
            return Err(self.err(
                s.span(),
                &format!("{key}.modes"),
                format!("modes must be between 1 and {MAX_MODES} per link, got {n}"),
                None,
            ));
        }
        let skeleton = match m.skeleton.as_ref().map(|k| (k, k.get_ref().as_str())) {
            None | Some((_, "yokes")) => Skeleton::Yokes,
            Some((_, "rough")) => Skeleton::Rough,
            Some((k, other)) => {
                return Err(self.err(
                    k.span(),
                    &format!("{key}.skeleton"),
                    format!("unknown skeleton {other:?}"),
                    Some("one of \"yokes\" (yokes as rigid offsets), \"rough\" (beams joint to joint, paper §3.5.3)"),
                ))
            }
        };
        let shapes = match m.shapes.as_ref().map(|k| (k, k.get_ref().as_str())) {
            None | Some((_, "free")) => Shapes::Free,
            Some((_, "loaded")) => Shapes::Loaded,
            Some((k, other)) => {
                return Err(self.err(
                    k.span(),
                    &format!("{key}.shapes"),
                    format!("unknown shapes {other:?}"),
                    Some("one of \"free\" (cantilever-free modes, the paper's), \"loaded\" (modes of the beam carrying its tip load)"),
                ))
            }
        };
        Ok(Technique::AssumedModes {
            modes: n as usize,
            skeleton,
            shapes,
        })
    }

    /// Refuses a technique option given to a technique that does not use it.
    fn options_belong(&self, m: &ModelSpec, key: &str, t: Technique) -> Result<(), Error> {
        let assumed = matches!(t, Technique::AssumedModes { .. });
        let stray = [
            (
                "springs",
                m.springs.as_ref().map(|s| s.span()),
                !matches!(t, Technique::Fictitious { .. }),
            ),
            ("modes", m.modes.as_ref().map(|s| s.span()), !assumed),
            ("skeleton", m.skeleton.as_ref().map(|s| s.span()), !assumed),
            ("shapes", m.shapes.as_ref().map(|s| s.span()), !assumed),
        ];
        // (`reduce` and `tip_curvature` off the polynomial technique are refused before, with
        // their own message.)
        for (field, span, foreign) in stray {
            if let (Some(span), true) = (span, foreign) {
                return Err(self.err(
                    span,
                    &format!("{key}.{field}"),
                    format!("`{field}` is not an option of the {} technique", t.name()),
                    Some("springs: fictitious; modes, skeleton, shapes: assumed-modes; reduce, tip_curvature: polynomial"),
                ));
            }
        }
        Ok(())
    }
}
