//! The motor sidecar `NAME.motors.yaml` (specified in `docs/motor-sidecar.md`) → one [`Drive`]
//! per moving joint, in model order.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use mrimp_dynamics::{Drive, Model};
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::Deserialize;

use crate::error::{ErrorKind, LoadError, TextPos, ValueOrigin};
use crate::yaml::{self, Located};

/// The sidecar next to a URDF: `dir/NAME.urdf` → `dir/NAME.motors.yaml`.
pub fn sidecar_path_for(urdf_path: &Path) -> PathBuf {
    urdf_path.with_extension("motors.yaml")
}

/// `(field, paper symbol, constraint)` in [`Drive::FIELDS`] order; the constraints are those of
/// [`Drive::validate`] and of the table in `docs/motor-sidecar.md`.
const FIELDS: [(&str, &str, &str); 8] = [
    ("resistance", "R", "> 0"),
    ("inductance", "L", "> 0"),
    ("back_emf_constant", "K_b", "≥ 0"),
    ("torque_constant", "K_m", "> 0"),
    ("rotor_inertia", "J_m", "≥ 0"),
    ("rotor_damping", "B_m", "≥ 0"),
    ("gear_ratio", "r", "> 0"),
    ("voltage_limit", "u_max", "> 0"),
];

/// Largest drive value accepted, and the smallest of the strictly positive ones. Beyond them
/// the derived quantities overflow or vanish (the reflected rotor inertia J_m/r² of r = 1e-300
/// is infinite); no motor has an R, L, K_m, r or u_max outside [1e-12, 1e12] in SI units.
pub const DRIVE_RANGE: (f64, f64) = (1e-12, 1e12);
const POSITIVE_RANGE: &str = "> 0 (in [1e-12, 1e12])";
const NON_NEGATIVE_RANGE: &str = "≥ 0 (0 or in [1e-12, 1e12])";

/// The first value outside [`DRIVE_RANGE`] (zero allowed where `validate` allows it).
fn plausible(values: &[f64; 8]) -> Result<(), (&'static str, f64)> {
    let (low, high) = DRIVE_RANGE;
    for ((field, _, _), &v) in FIELDS.iter().zip(values) {
        if v != 0.0 && !(low..=high).contains(&v) {
            return Err((field, v));
        }
    }
    Ok(())
}

/// One block of drive data: a joint's entry or `defaults:`. Every field is optional here; the
/// merge with `defaults:` decides what is missing.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct DriveEntry {
    #[serde(alias = "R")]
    resistance: Option<Located<f64>>,
    #[serde(alias = "L")]
    inductance: Option<Located<f64>>,
    #[serde(alias = "K_b")]
    back_emf_constant: Option<Located<f64>>,
    #[serde(alias = "K_m")]
    torque_constant: Option<Located<f64>>,
    #[serde(alias = "J_m")]
    rotor_inertia: Option<Located<f64>>,
    #[serde(alias = "B_m")]
    rotor_damping: Option<Located<f64>>,
    #[serde(alias = "r")]
    gear_ratio: Option<Located<f64>>,
    #[serde(alias = "u_max")]
    voltage_limit: Option<Located<f64>>,
}

impl DriveEntry {
    fn get(&self, field: &str) -> Option<&Located<f64>> {
        match field {
            "resistance" => self.resistance.as_ref(),
            "inductance" => self.inductance.as_ref(),
            "back_emf_constant" => self.back_emf_constant.as_ref(),
            "torque_constant" => self.torque_constant.as_ref(),
            "rotor_inertia" => self.rotor_inertia.as_ref(),
            "rotor_damping" => self.rotor_damping.as_ref(),
            "gear_ratio" => self.gear_ratio.as_ref(),
            "voltage_limit" => self.voltage_limit.as_ref(),
            _ => None,
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SidecarFile {
    #[serde(default)]
    defaults: Option<Defaults>,
    #[serde(default)]
    joints: Option<JointEntries>,
}

// The YAML reader reports where an error is, but not in which block; the deserialisers below
// note the block they are reading so that an error inside it can name the joint.
thread_local! {
    static CONTEXT: RefCell<Option<String>> = const { RefCell::new(None) };
}

fn set_context(context: Option<String>) {
    CONTEXT.with(|c| *c.borrow_mut() = context);
}

fn take_context() -> Option<String> {
    CONTEXT.with(|c| c.borrow_mut().take())
}

#[derive(Debug, Default)]
struct Defaults(DriveEntry);

impl<'de> Deserialize<'de> for Defaults {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        set_context(Some("defaults:".to_owned()));
        let entry = Option::<DriveEntry>::deserialize(deserializer)?;
        set_context(None);
        Ok(Defaults(entry.unwrap_or_default()))
    }
}

/// The `joints:` mapping in file order, with the position of each key.
#[derive(Debug, Default)]
struct JointEntries(Vec<(Located<String>, DriveEntry)>);

impl<'de> Deserialize<'de> for JointEntries {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct EntriesVisitor;
        impl<'de> Visitor<'de> for EntriesVisitor {
            type Value = JointEntries;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a mapping from joint names to drive data")
            }
            fn visit_unit<E: serde::de::Error>(self) -> Result<JointEntries, E> {
                Ok(JointEntries::default())
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<JointEntries, A::Error> {
                let mut entries: Vec<(Located<String>, DriveEntry)> = Vec::new();
                while let Some(key) = map.next_key::<Located<String>>()? {
                    if entries.iter().any(|(k, _)| k.value == key.value) {
                        return Err(serde::de::Error::custom(format!(
                            "joint '{}' has two entries under joints:",
                            key.value
                        )));
                    }
                    set_context(Some(format!("joint '{}'", key.value)));
                    let entry = map.next_value::<Option<DriveEntry>>()?;
                    set_context(None);
                    entries.push((key, entry.unwrap_or_default()));
                }
                Ok(JointEntries(entries))
            }
        }
        deserializer.deserialize_map(EntriesVisitor)
    }
}

/// Parses a motor sidecar for `model`: one [`Drive`] per moving joint, in model order.
///
/// `source` names the file in error messages. The format is `docs/motor-sidecar.md`: an optional
/// `defaults:` block and one entry per moving joint under `joints:`, keyed by joint name; each
/// field may be spelled with its name or its paper symbol (`resistance` or `R`, …). Fields
/// missing in an entry come from `defaults:`. An empty entry (`elbow: {}` or `elbow:`) takes
/// everything from the defaults.
///
/// Errors ([`ErrorKind`]), each naming the file and the joint, block or field:
/// malformed YAML, a wrong value type, an unknown field, a field given twice (name and symbol)
/// or a duplicated entry ([`ErrorKind::Yaml`], with line, column and a snippet, and the joint or
/// `defaults:` block it is in); an entry for a joint that is not a moving joint of the model
/// ([`ErrorKind::UnknownDriveJoint`], listing the moving joints); a moving joint without an entry
/// ([`ErrorKind::MissingDrive`]); a field missing in both the entry and `defaults:`
/// ([`ErrorKind::MissingDriveField`]); a value rejected by [`Drive::validate`]: non-finite,
/// non-positive resistance, inductance, torque constant, gear ratio or voltage limit, negative
/// back-EMF constant, rotor inertia or damping ([`ErrorKind::BadDrive`], with the value, where
/// it came from and its line).
pub fn parse_motors_str(yaml: &str, source: &str, model: &Model) -> Result<Vec<Drive>, LoadError> {
    let err = |kind| LoadError::new(source, kind);
    set_context(None);
    let file: Option<SidecarFile> = yaml::from_str(yaml, source).map_err(|e| {
        err(ErrorKind::Yaml {
            context: take_context(),
            message: e.message,
        })
    })?;
    let file = file.unwrap_or_default();
    let defaults = file.defaults.unwrap_or_default().0;
    let entries = file.joints.unwrap_or_default().0;

    for (name, _) in &entries {
        if model.joint_index(&name.value).is_none() {
            return Err(err(ErrorKind::UnknownDriveJoint {
                joint: name.value.clone(),
                pos: name.pos,
                known: model.joint_names().map(str::to_owned).collect(),
            }));
        }
    }

    let mut drives = Vec::with_capacity(model.nv());
    for joint in model.joint_names() {
        let entry = entries
            .iter()
            .find(|(k, _)| k.value == joint)
            .map(|(_, e)| e)
            .ok_or_else(|| {
                err(ErrorKind::MissingDrive {
                    joint: joint.to_owned(),
                })
            })?;
        drives.push(merge(joint, entry, &defaults).map_err(err)?);
    }
    Ok(drives)
}

/// Merges a joint's entry with the defaults and validates the result.
fn merge(joint: &str, entry: &DriveEntry, defaults: &DriveEntry) -> Result<Drive, ErrorKind> {
    let mut values = [0.0; 8];
    let mut origins = [(ValueOrigin::Entry, None::<TextPos>); 8];
    for (k, (field, symbol, _)) in FIELDS.iter().enumerate() {
        let (v, origin) = match (entry.get(field), defaults.get(field)) {
            (Some(v), _) => (v, ValueOrigin::Entry),
            (None, Some(v)) => (v, ValueOrigin::Defaults),
            (None, None) => {
                return Err(ErrorKind::MissingDriveField {
                    joint: joint.to_owned(),
                    field,
                    symbol,
                })
            }
        };
        values[k] = v.value;
        origins[k] = (origin, v.pos);
    }
    let [resistance, inductance, back_emf_constant, torque_constant, rotor_inertia, rotor_damping, gear_ratio, voltage_limit] =
        values;
    let drive = Drive {
        resistance,
        inductance,
        back_emf_constant,
        torque_constant,
        rotor_inertia,
        rotor_damping,
        gear_ratio,
        voltage_limit,
    };
    match drive.validate().and_then(|()| plausible(&values)) {
        Ok(()) => Ok(drive),
        Err((field, value)) => {
            let k = FIELDS.iter().position(|(f, _, _)| *f == field).unwrap_or(0);
            let (_, symbol, constraint) = FIELDS[k];
            let constraint = match constraint {
                "> 0" => POSITIVE_RANGE,
                _ => NON_NEGATIVE_RANGE,
            };
            let (origin, pos) = origins[k];
            Err(ErrorKind::BadDrive {
                joint: joint.to_owned(),
                field,
                symbol,
                value,
                origin,
                pos,
                constraint,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_table_matches_drive_fields_and_validate() {
        let names: Vec<&str> = FIELDS.iter().map(|(f, _, _)| *f).collect();
        assert_eq!(names, Drive::FIELDS);
        let good = Drive {
            resistance: 1.0,
            inductance: 1.0,
            back_emf_constant: 1.0,
            torque_constant: 1.0,
            rotor_inertia: 1.0,
            rotor_damping: 1.0,
            gear_ratio: 1.0,
            voltage_limit: 1.0,
        };
        assert_eq!(good.validate(), Ok(()));
        for (k, (field, _, constraint)) in FIELDS.iter().enumerate() {
            for value in [0.0, -1.0] {
                let mut v = [1.0; 8];
                v[k] = value;
                let d = Drive {
                    resistance: v[0],
                    inductance: v[1],
                    back_emf_constant: v[2],
                    torque_constant: v[3],
                    rotor_inertia: v[4],
                    rotor_damping: v[5],
                    gear_ratio: v[6],
                    voltage_limit: v[7],
                };
                let rejected = d.validate().is_err();
                let expect = value < 0.0 || *constraint == "> 0";
                assert_eq!(rejected, expect, "{field} = {value}");
                if rejected {
                    assert_eq!(d.validate(), Err((*field, value)));
                }
            }
        }
    }

    #[test]
    fn sidecar_sits_next_to_the_urdf() {
        assert_eq!(
            sidecar_path_for(Path::new("robots/two_link.urdf")),
            PathBuf::from("robots/two_link.motors.yaml")
        );
    }
}
