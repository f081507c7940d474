//! [`ModelArgs`] → the library's [`Source`] and [`ModelRequest`]s, refusing every flag that
//! does not apply to the chosen technique or to the command.

use modelgen::{JointModel, Reduction, Shapes, Skeleton, Technique};
use secaflex_model::model::{self, ModelRequest, Served, Source};
use secaflex_model::Error;

use crate::args::{JointsArg, ModelArgs, ReduceArg, ShapesArg, SkeletonArg, TechniqueArg};
use crate::{usage, Failure, Res};

/// The flags of [`ModelArgs`], as spelled on the command line.
pub const FLAGS: [&str; 12] = [
    "--spec",
    "--model",
    "--technique",
    "--springs",
    "--modes",
    "--skeleton",
    "--shapes",
    "--reduce",
    "--tip-curvature",
    "--joints",
    "--set",
    "--theta2",
];

impl ModelArgs {
    /// The flags given, in the order of [`FLAGS`].
    pub fn given(&self) -> Vec<&'static str> {
        let on = [
            self.spec.is_some(),
            self.model.is_some(),
            self.technique.is_some(),
            !self.springs.is_empty(),
            !self.modes.is_empty(),
            self.skeleton.is_some(),
            self.shapes.is_some(),
            self.reduce.is_some(),
            self.tip_curvature,
            self.joints.is_some(),
            !self.set.is_empty(),
            !self.theta2.is_empty(),
        ];
        FLAGS
            .iter()
            .zip(on)
            .filter_map(|(f, on)| on.then_some(*f))
            .collect()
    }

    /// Refuses the first flag given that `command` does not take (`accepts`), saying why.
    pub fn accept_only(&self, command: &str, accepts: &[&str], why: &str) -> Res<()> {
        match self.given().into_iter().find(|f| !accepts.contains(f)) {
            Some(f) => usage(format!(
                "{f} does not apply to `secaflex {command}` ({why})"
            )),
            None => Ok(()),
        }
    }

    /// Refuses a list where `command` takes one value.
    pub fn single_values(&self, command: &str) -> Res<()> {
        for (flag, n, lists) in [
            ("--springs", self.springs.len(), "bode"),
            ("--modes", self.modes.len(), "bode"),
            ("--theta2", self.theta2.len(), "bode and compare"),
        ] {
            if n > 1 {
                return usage(format!(
                    "{flag} takes one value in `secaflex {command}` (a list in {lists})"
                ));
            }
        }
        Ok(())
    }

    /// The technique asked for (from `--model NAME`, `--technique`, default fictitious
    /// joints) and its joint model.
    fn resolved(&self) -> Res<(TechniqueArg, Option<(Technique, JointModel)>)> {
        let Some(name) = &self.model else {
            return Ok((self.technique.unwrap_or(TechniqueArg::Fictitious), None));
        };
        let unknown = || {
            let have: Vec<&str> = secaflex_model::generated::MODELS
                .iter()
                .map(|m| m.name)
                .collect();
            Failure::Model(Error::Request(format!(
                "no generated model {name:?} (generated: {})",
                have.join(", ")
            )))
        };
        model::generated::by_name(name).ok_or_else(unknown)?;
        let arm = secaflex_model::default_arm()?;
        let entry = arm
            .models
            .iter()
            .find(|m| &m.name == name)
            .ok_or_else(unknown)?;
        let arg = match entry.technique {
            Technique::Fictitious { .. } => TechniqueArg::Fictitious,
            Technique::AssumedModes { .. } => TechniqueArg::AssumedModes,
            Technique::Polynomial { .. } => TechniqueArg::Polynomial,
            _ => {
                return usage(format!(
                    "--model {name}: a technique this command does not know"
                ))
            }
        };
        Ok((arg, Some((entry.technique, entry.joints))))
    }

    /// The technique on the command line (`exact` included).
    pub fn technique_arg(&self) -> Res<TechniqueArg> {
        Ok(self.resolved()?.0)
    }

    /// Refuses the flags that do not apply to `t`.
    pub fn check_technique(&self, t: TechniqueArg) -> Res<()> {
        let owner = |flag: &str| match flag {
            "--modes" | "--skeleton" | "--shapes" => Some(TechniqueArg::AssumedModes),
            "--reduce" | "--tip-curvature" => Some(TechniqueArg::Polynomial),
            _ => None,
        };
        for flag in self.given() {
            match owner(flag) {
                Some(o) if o != t => {
                    return usage(format!(
                        "{flag} applies to --technique {} only (not {})",
                        o.name(),
                        t.name()
                    ))
                }
                _ => {}
            }
        }
        if !self.springs.is_empty() {
            let why = match t {
                TechniqueArg::Polynomial => Some("one model; --reduce selects its size"),
                TechniqueArg::Exact => Some("distributed parameters"),
                TechniqueArg::AssumedModes if !self.modes.is_empty() => {
                    Some("give the modes per link once, with --modes")
                }
                _ => None,
            };
            if let Some(why) = why {
                return usage(format!(
                    "--springs does not apply to --technique {} ({why})",
                    t.name()
                ));
            }
        }
        if t == TechniqueArg::Exact && self.joints == Some(JointsArg::Flexible) {
            return usage("--technique exact models rigid joints only; drop --joints flexible");
        }
        Ok(())
    }

    /// The spec (a usage error for an unknown, repeated or out-of-bound `--set`, a `--theta2`
    /// the arm has no joint 2 for or given beside `--set theta2`; a model error for a bad
    /// spec).
    pub fn source(&self) -> Res<Source> {
        let src = Source::from_path(self.spec.as_deref())?;
        for (i, (name, _)) in self.set.iter().enumerate() {
            src.check_param(name).map_err(Failure::Usage)?;
            if self.set[..i].iter().any(|(n, _)| n == name) {
                return usage(format!(
                    "--set {name} is given more than once; give each parameter once"
                ));
            }
        }
        if !self.theta2.is_empty() && src.check_param("theta2").is_err() {
            let spec = self
                .spec
                .as_deref()
                .map_or_else(|| "this arm".to_string(), |p| p.display().to_string());
            return usage(format!("--theta2: {spec} has no joint 2 (no θ2)"));
        }
        if !self.theta2.is_empty() && self.set.iter().any(|(n, _)| n == "theta2") {
            return usage(
                "--theta2 and --set theta2 both set the configuration angle; give one (--theta2 in degrees)",
            );
        }
        if !self.set.is_empty() {
            let arm = src.arm()?;
            // The library's rule and wording (naming the parameter), with the flag.
            for (name, v) in &self.set {
                let one = [(name.clone(), *v)];
                model::overridden(&arm, &one)
                    .map_err(|e| Failure::Usage(format!("--set {name}={}: {e}", shown(*v))))?;
            }
            model::overridden(&arm, &self.set)
                .map_err(|e| Failure::Usage(format!("--set: {e}")))?;
        }
        Ok(src)
    }

    /// The counts per link asked for (2 when none).
    fn counts(&self) -> Vec<usize> {
        let c = if self.modes.is_empty() {
            &self.springs
        } else {
            &self.modes
        };
        if c.is_empty() {
            vec![2]
        } else {
            c.iter().map(|&n| usize::from(n)).collect()
        }
    }

    fn technique(&self, t: TechniqueArg, count: usize) -> Technique {
        match t {
            TechniqueArg::Fictitious | TechniqueArg::Exact => {
                Technique::Fictitious { springs: count }
            }
            TechniqueArg::AssumedModes => Technique::AssumedModes {
                modes: count,
                skeleton: match self.skeleton.unwrap_or(SkeletonArg::Yokes) {
                    SkeletonArg::Yokes => Skeleton::Yokes,
                    SkeletonArg::Rough => Skeleton::Rough,
                },
                shapes: match self.shapes.unwrap_or(ShapesArg::Free) {
                    ShapesArg::Free => Shapes::Free,
                    ShapesArg::Loaded => Shapes::Loaded,
                },
            },
            TechniqueArg::Polynomial => Technique::Polynomial {
                reduce: self.reduce.map(|r| match r {
                    ReduceArg::Truncate => Reduction::Truncate,
                    ReduceArg::Project => Reduction::Project,
                }),
                tip_curvature: self.tip_curvature,
            },
        }
    }

    /// One request per count and configuration (counts outer), checked against the
    /// technique; `exact` has none.
    pub fn requests(&self) -> Res<Vec<ModelRequest>> {
        let (t, named) = self.resolved()?;
        self.check_technique(t)?;
        if t == TechniqueArg::Exact {
            return usage(
                "--technique exact has no matrices: this command needs a finite-dimensional model",
            );
        }
        let joints = match self.joints.unwrap_or(JointsArg::Rigid) {
            JointsArg::Rigid => JointModel::Rigid,
            JointsArg::Flexible => JointModel::Flexible,
        };
        let thetas: Vec<Option<f64>> = if self.theta2.is_empty() {
            vec![None]
        } else {
            self.theta2.iter().copied().map(Some).collect()
        };
        let techniques: Vec<(Technique, JointModel)> = match named {
            Some(tj) => vec![tj],
            None if t == TechniqueArg::Polynomial => vec![(self.technique(t, 0), joints)],
            None => self
                .counts()
                .into_iter()
                .map(|n| (self.technique(t, n), joints))
                .collect(),
        };
        let mut out = Vec::new();
        for (technique, joints) in techniques {
            for &theta2_deg in &thetas {
                out.push(ModelRequest {
                    technique,
                    joints,
                    theta2_deg,
                    sets: self.set.clone(),
                });
            }
        }
        Ok(out)
    }

    /// The one request of a command that takes one value per flag.
    pub fn request(&self, command: &str) -> Res<ModelRequest> {
        self.single_values(command)?;
        let mut r = self.requests()?;
        r.pop()
            .ok_or_else(|| Failure::Usage("no model requested".into()))
    }
}

/// Says on stderr why the evaluator serves a request the generated models do not have.
pub fn note(served: &Served) {
    if served.why.is_some() {
        eprintln!("note: {}", served.describe());
    }
}

/// A `--set` value as a message shows it: shortest round-trip digits, in exponent form when
/// very large or small (1e300, not three hundred digits).
fn shown(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e16).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}
