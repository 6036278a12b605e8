//! The states file of `mrimp dynamics`.
//!
//! A JSON array of states, or one state object. A state has the fields `q`, `qd`, `qdd`
//! (required) and `qd_r`, `qdd_r` (optional, defaulting to `qd` and `qdd`). Each field is either
//! an array of n numbers in model order or an object keyed by joint name with every joint of
//! the model. Other fields, unknown joint names, missing joints, wrong lengths, non-numbers and
//! numbers that are not finite (`1e999`; JSON has no NaN or infinity) are errors that name the
//! file, the state index and the field.
//!
//! Parsing runs in two steps: serde deserialises the structure while recording where it is
//! (state, field, element), so that even serde_json's own errors (a number out of range, a
//! syntax error) can be reported with that location; then every field is checked against the
//! model.

use std::cell::RefCell;
use std::fmt;
use std::io::Read;
use std::path::Path;

use mrimp_dynamics::Model;
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};

/// One validated state, every vector of length n in model order.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub qd_r: Vec<f64>,
    pub qdd_r: Vec<f64>,
}

/// A states file that cannot be read or is invalid. `Display` names the file, and where it
/// applies the state index, the field and the element.
#[derive(Debug, thiserror::Error)]
pub enum StatesError {
    #[error("{file}: cannot read the states file: {error}")]
    Io { file: String, error: std::io::Error },
    #[error("{file}: the states file is larger than {limit} bytes (the limit of the reader)")]
    TooLarge { file: String, limit: u64 },
    #[error("{0}")]
    Invalid(Box<InvalidStates>),
}

impl StatesError {
    pub fn invalid(file: &str, location: Location, message: impl Into<String>) -> Self {
        StatesError::Invalid(Box::new(InvalidStates {
            file: file.to_owned(),
            location,
            message: message.into(),
        }))
    }
}

/// What is wrong with a states file, and where.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {location}{message}")]
pub struct InvalidStates {
    pub file: String,
    pub location: Location,
    pub message: String,
}

/// Where in the states file an error is.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Location {
    pub state: Option<usize>,
    pub field: Option<String>,
    pub element: Option<Element>,
    /// Line and column (1-based) when serde_json reported them.
    pub position: Option<(usize, usize)>,
}

/// An entry of a field: by index (array form) or by joint name (object form).
#[derive(Clone, Debug, PartialEq)]
pub enum Element {
    Index(usize),
    Joint(String),
}

impl fmt::Display for Location {
    /// `state 2, field 'qd', element 1 (line 4, column 17): `, or `line 4, column 17: ` when
    /// only the position is known; empty when nothing is.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        if let Some(s) = self.state {
            parts.push(format!("state {s}"));
        }
        if let Some(field) = &self.field {
            parts.push(format!("field '{field}'"));
        }
        match &self.element {
            Some(Element::Index(i)) => parts.push(format!("element {i}")),
            Some(Element::Joint(j)) => parts.push(format!("joint '{j}'")),
            None => {}
        }
        let mut text = parts.join(", ");
        if let Some((line, column)) = self.position {
            if text.is_empty() {
                text = format!("line {line}, column {column}");
            } else {
                text.push_str(&format!(" (line {line}, column {column})"));
            }
        }
        if !text.is_empty() {
            write!(f, "{text}: ")?;
        }
        Ok(())
    }
}

/// The fields of a state, in the order they are reported.
pub const FIELDS: [&str; 5] = ["q", "qd", "qdd", "qd_r", "qdd_r"];

/// Reads and validates a states file (`-` is standard input).
pub fn read_states(path: &Path, model: &Model) -> Result<Vec<State>, StatesError> {
    let file = if path == Path::new("-") {
        "<stdin>".to_owned()
    } else {
        path.display().to_string()
    };
    // At most MAX_FILE_BYTES, from a file or a pipe: a wrong path is not read whole.
    let limit = mrimp_urdf::MAX_FILE_BYTES;
    let mut text = String::new();
    let read = if path == Path::new("-") {
        std::io::stdin().take(limit + 1).read_to_string(&mut text)
    } else {
        std::fs::File::open(path).and_then(|f| f.take(limit + 1).read_to_string(&mut text))
    };
    read.map_err(|error| StatesError::Io {
        file: file.clone(),
        error,
    })?;
    if text.len() as u64 > limit {
        return Err(StatesError::TooLarge { file, limit });
    }
    parse_states_str(&text, &file, model)
}

/// Parses and validates the text of a states file; `file` names it in errors.
pub fn parse_states_str(text: &str, file: &str, model: &Model) -> Result<Vec<State>, StatesError> {
    let raw = parse_raw(text)
        .map_err(|(location, message)| StatesError::invalid(file, location, message))?;
    raw.into_iter()
        .enumerate()
        .map(|(index, state)| {
            validate(state, model).map_err(|(field, element, message)| {
                let location = Location {
                    state: Some(index),
                    field: Some(field.to_owned()),
                    element,
                    position: None,
                };
                StatesError::invalid(file, location, message)
            })
        })
        .collect()
}

// ---- step 1: structure ------------------------------------------------------------------------

/// A field as written: numbers by position or by joint name (in file order).
#[derive(Clone, Debug, PartialEq)]
enum RawField {
    Array(Vec<f64>),
    Object(Vec<(String, f64)>),
}

/// A state as written; `fields[k]` belongs to `FIELDS[k]`.
#[derive(Clone, Debug, Default, PartialEq)]
struct RawState {
    fields: [Option<RawField>; 5],
}

fn parse_raw(text: &str) -> Result<Vec<RawState>, (Location, String)> {
    let location = RefCell::new(Location::default());
    let mut de = serde_json::Deserializer::from_str(text);
    let result = TopSeed(&location)
        .deserialize(&mut de)
        .and_then(|states| de.end().map(|()| states));
    result.map_err(|e| {
        let mut location = location.into_inner();
        let full = e.to_string();
        let message = if e.line() > 0 {
            location.position = Some((e.line(), e.column()));
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            full.strip_suffix(&suffix).unwrap_or(&full).to_owned()
        } else {
            full
        };
        (location, message)
    })
}

struct TopSeed<'a>(&'a RefCell<Location>);

impl<'de> DeserializeSeed<'de> for TopSeed<'_> {
    type Value = Vec<RawState>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for TopSeed<'_> {
    type Value = Vec<RawState>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of states or one state object")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut states = Vec::new();
        loop {
            *self.0.borrow_mut() = Location {
                state: Some(states.len()),
                ..Location::default()
            };
            match seq.next_element_seed(StateSeed(self.0))? {
                Some(s) => states.push(s),
                None => break,
            }
        }
        *self.0.borrow_mut() = Location::default();
        if states.is_empty() {
            return Err(de::Error::custom(
                "the file holds no state (an empty array)",
            ));
        }
        Ok(states)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
        *self.0.borrow_mut() = Location {
            state: Some(0),
            ..Location::default()
        };
        let state = StateSeed(self.0).visit_map(map)?;
        *self.0.borrow_mut() = Location::default();
        Ok(vec![state])
    }
}

struct StateSeed<'a>(&'a RefCell<Location>);

impl<'de> DeserializeSeed<'de> for StateSeed<'_> {
    type Value = RawState;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for StateSeed<'_> {
    type Value = RawState;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a state object with fields q, qd, qdd and optionally qd_r, qdd_r")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut state = RawState::default();
        while let Some(key) = map.next_key::<String>()? {
            let Some(k) = FIELDS.iter().position(|f| *f == key) else {
                return Err(de::Error::custom(format!(
                    "unknown field '{key}' (expected one of q, qd, qdd, qd_r, qdd_r)"
                )));
            };
            self.0.borrow_mut().field = Some(key);
            if state.fields[k].is_some() {
                return Err(de::Error::custom("the field is given twice"));
            }
            state.fields[k] = Some(map.next_value_seed(FieldSeed(self.0))?);
            let mut loc = self.0.borrow_mut();
            loc.field = None;
            loc.element = None;
        }
        Ok(state)
    }
}

struct FieldSeed<'a>(&'a RefCell<Location>);

impl<'de> DeserializeSeed<'de> for FieldSeed<'_> {
    type Value = RawField;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for FieldSeed<'_> {
    type Value = RawField;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of numbers in model order or an object keyed by joint name")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut values = Vec::new();
        loop {
            self.0.borrow_mut().element = Some(Element::Index(values.len()));
            match seq.next_element_seed(NumberSeed)? {
                Some(v) => values.push(v),
                None => break,
            }
        }
        self.0.borrow_mut().element = None;
        Ok(RawField::Array(values))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut values: Vec<(String, f64)> = Vec::new();
        while let Some(joint) = map.next_key::<String>()? {
            self.0.borrow_mut().element = Some(Element::Joint(joint.clone()));
            if values.iter().any(|(j, _)| *j == joint) {
                return Err(de::Error::custom("the joint is given twice"));
            }
            let v = map.next_value_seed(NumberSeed)?;
            values.push((joint, v));
        }
        self.0.borrow_mut().element = None;
        Ok(RawField::Object(values))
    }
}

/// A JSON number as f64. Strings such as `"NaN"` are rejected with a hint; serde_json itself
/// rejects numbers beyond the f64 range (`1e999`) with "number out of range".
struct NumberSeed;

impl<'de> DeserializeSeed<'de> for NumberSeed {
    type Value = f64;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for NumberSeed {
    type Value = f64;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a finite number")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
        Err(E::custom(format!(
            "expected a finite number, found the string \"{v}\" (JSON has no NaN or infinity)"
        )))
    }
}

// ---- step 2: against the model ----------------------------------------------------------------

type FieldError = (&'static str, Option<Element>, String);

fn validate(raw: RawState, model: &Model) -> Result<State, FieldError> {
    let mut out: [Option<Vec<f64>>; 5] = Default::default();
    for (k, field) in raw.fields.into_iter().enumerate() {
        if let Some(field) = field {
            out[k] = Some(to_model_order(field, FIELDS[k], model)?);
        }
    }
    let [q, qd, qdd, qd_r, qdd_r] = out;
    let required = |v: Option<Vec<f64>>, name: &'static str| {
        v.ok_or((
            name,
            None,
            "the field is missing (q, qd and qdd are required)".to_owned(),
        ))
    };
    let q = required(q, "q")?;
    let qd = required(qd, "qd")?;
    let qdd = required(qdd, "qdd")?;
    Ok(State {
        qd_r: qd_r.unwrap_or_else(|| qd.clone()),
        qdd_r: qdd_r.unwrap_or_else(|| qdd.clone()),
        q,
        qd,
        qdd,
    })
}

fn to_model_order(
    field: RawField,
    name: &'static str,
    model: &Model,
) -> Result<Vec<f64>, FieldError> {
    let n = model.nv();
    let values = match field {
        RawField::Array(values) => {
            if values.len() != n {
                return Err((
                    name,
                    None,
                    format!(
                        "has {} value{}, the model has {n} joint{} ({})",
                        values.len(),
                        if values.len() == 1 { "" } else { "s" },
                        if n == 1 { "" } else { "s" },
                        joint_list(model)
                    ),
                ));
            }
            for (i, v) in values.iter().enumerate() {
                if !v.is_finite() {
                    return Err((name, Some(Element::Index(i)), format!("{v} is not finite")));
                }
            }
            values
        }
        RawField::Object(entries) => {
            let unknown: Vec<String> = entries
                .iter()
                .filter(|(j, _)| model.joint_index(j).is_none())
                .map(|(j, _)| format!("'{j}'"))
                .collect();
            if !unknown.is_empty() {
                return Err((
                    name,
                    None,
                    format!(
                        "unknown joint name{} {} (the model's joints: {})",
                        if unknown.len() == 1 { "" } else { "s" },
                        unknown.join(", "),
                        joint_list(model)
                    ),
                ));
            }
            let mut values = vec![None; n];
            for (joint, v) in entries {
                if !v.is_finite() {
                    return Err((
                        name,
                        Some(Element::Joint(joint)),
                        format!("{v} is not finite"),
                    ));
                }
                if let Some(i) = model.joint_index(&joint) {
                    values[i] = Some(v);
                }
            }
            let missing: Vec<String> = model
                .joints()
                .iter()
                .zip(&values)
                .filter(|(_, v)| v.is_none())
                .map(|(j, _)| format!("'{}'", j.name))
                .collect();
            if !missing.is_empty() {
                return Err((
                    name,
                    None,
                    format!(
                        "missing joint{} {} (every joint is required)",
                        if missing.len() == 1 { "" } else { "s" },
                        missing.join(", ")
                    ),
                ));
            }
            values.into_iter().flatten().collect()
        }
    };
    Ok(values)
}

fn joint_list(model: &Model) -> String {
    model.joint_names().collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_link() -> Model {
        let text = include_str!("../robots/two_link.urdf");
        match mrimp_urdf::parse_urdf_str(text, "two_link.urdf") {
            Ok((model, _)) => model,
            Err(e) => panic!("{e}"),
        }
    }

    fn error(text: &str) -> String {
        match parse_states_str(text, "s.json", &two_link()) {
            Ok(s) => panic!("accepted: {s:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn arrays_objects_and_defaults() {
        let text = r#"[{"q": [1, 2], "qd": {"elbow": 4, "shoulder": 3}, "qdd": [5, 6]},
                       {"q": [0, 0], "qd": [0, 0], "qdd": [0, 0], "qd_r": [7, 8], "qdd_r": [9, 1e3]}]"#;
        let states = parse_states_str(text, "s.json", &two_link()).unwrap();
        assert_eq!(states.len(), 2);
        assert_eq!(states[0].qd, vec![3.0, 4.0]);
        assert_eq!(states[0].qd_r, states[0].qd);
        assert_eq!(states[0].qdd_r, states[0].qdd);
        assert_eq!(states[1].qdd_r, vec![9.0, 1000.0]);
        let one = parse_states_str(
            r#"{"q": [1, 2], "qd": [0, 0], "qdd": [0, 0]}"#,
            "s",
            &two_link(),
        );
        assert_eq!(one.unwrap().len(), 1);
    }

    #[test]
    fn errors_name_state_and_field() {
        let e = error(
            r#"[{"q": [0, 0], "qd": [0, 0], "qdd": [0, 0]}, {"q": [0], "qd": [0, 0], "qdd": [0, 0]}]"#,
        );
        assert!(e.contains("state 1") && e.contains("field 'q'"), "{e}");
        let e = error(r#"[{"q": {"shoulder": 0, "wrist": 1}, "qd": [0, 0], "qdd": [0, 0]}]"#);
        assert!(e.contains("state 0") && e.contains("'wrist'"), "{e}");
        let e = error(r#"[{"q": {"shoulder": 0}, "qd": [0, 0], "qdd": [0, 0]}]"#);
        assert!(e.contains("missing joint 'elbow'"), "{e}");
        let e = error(r#"[{"q": [0, 0], "qd": [0, "NaN"], "qdd": [0, 0]}]"#);
        assert!(e.contains("state 0, field 'qd', element 1"), "{e}");
        let e = error(r#"[{"q": [0, 0], "qd": [0, 0], "qdd": {"shoulder": 1e999, "elbow": 0}}]"#);
        assert!(e.contains("state 0, field 'qdd', joint 'shoulder'"), "{e}");
        assert!(e.contains("out of range"), "{e}");
        let e = error(r#"[{"q": [0, 0], "qd": [0, 0]}]"#);
        assert!(e.contains("field 'qdd'") && e.contains("missing"), "{e}");
        let e = error(r#"[{"q": [0, 0], "qd": [0, 0], "qdd": [0, 0], "qdot": [0, 0]}]"#);
        assert!(e.contains("unknown field 'qdot'"), "{e}");
        let e = error("[]");
        assert!(e.contains("no state"), "{e}");
        let e = error("[{\"q\": [0, 0],");
        assert!(e.contains("s.json") && e.contains("line 1"), "{e}");
    }
}

#[cfg(test)]
mod robust_tests;
