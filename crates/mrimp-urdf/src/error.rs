//! The one error type of the crate: [`LoadError`] = the file it concerns + an [`ErrorKind`].

use mrimp_dynamics::ModelError;
use thiserror::Error;

/// A URDF or motor sidecar that cannot be loaded.
///
/// `Display` reads `FILE: ELEMENT: what is wrong`, for example
/// `robots/x.urdf: joint 'elbow': child link 'link9' does not exist`.
///
/// Notes the loader found on the way (an element URDF does not define, which may be why a
/// link came out massless) follow on lines of their own, each `  note: …`.
#[derive(Debug, Error)]
#[error("{file}: {kind}{}", note_lines(.notes))]
pub struct LoadError {
    file: String,
    kind: Box<ErrorKind>,
    notes: Vec<String>,
}

fn note_lines(notes: &[String]) -> String {
    notes.iter().map(|n| format!("\n  note: {n}")).collect()
}

impl LoadError {
    pub(crate) fn new(file: &str, kind: ErrorKind) -> Self {
        Self {
            file: file.to_owned(),
            kind: Box::new(kind),
            notes: Vec::new(),
        }
    }

    /// This error with `notes` appended.
    pub(crate) fn with_notes(mut self, notes: Vec<String>) -> Self {
        self.notes.extend(notes);
        self
    }

    /// What the loader noticed before it failed (see the type's documentation).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The file (or the `source` name given to the `parse_*_str` functions).
    pub fn file(&self) -> &str {
        &self.file
    }

    /// What is wrong, naming the element or field.
    pub fn kind(&self) -> &ErrorKind {
        &self.kind
    }
}

/// A position in a text file, 1-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TextPos {
    pub line: usize,
    pub column: usize,
}

impl std::fmt::Display for TextPos {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// Formats an optional position as ` (line L, column C)`.
pub(crate) struct At(pub Option<TextPos>);

impl std::fmt::Display for At {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(p) => write!(f, " ({p})"),
            None => Ok(()),
        }
    }
}

/// Where a drive value came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueOrigin {
    /// The joint's own entry under `joints:`.
    Entry,
    /// The `defaults:` block.
    Defaults,
}

impl std::fmt::Display for ValueOrigin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ValueOrigin::Entry => f.write_str("the joint's entry"),
            ValueOrigin::Defaults => f.write_str("defaults:"),
        }
    }
}

fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("'{n}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What is wrong with a file. Every variant names the element (link, joint, field) concerned.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ErrorKind {
    // ---- files -------------------------------------------------------------------------------
    /// The file cannot be read.
    #[error("cannot read the {what}: {error}")]
    Io {
        /// `"URDF file"` or `"motor sidecar"`.
        what: &'static str,
        error: std::io::Error,
    },

    /// The file is larger than the loader accepts.
    #[error("the {what} is larger than {limit} bytes (the limit of the loader; no {what} needs that much)")]
    TooLarge { what: &'static str, limit: u64 },

    // ---- URDF ------------------------------------------------------------------------------
    /// The XML is not well-formed (or uses an entity the reader does not expand).
    #[error("malformed XML at {pos}: {message}")]
    XmlSyntax { pos: TextPos, message: String },
    /// An element urdf-rs reads lacks a required attribute or child, or holds a malformed number.
    #[error("{element} ({pos}): {problem}")]
    XmlElement {
        pos: TextPos,
        /// e.g. `link 'link1' <inertial><mass>`.
        element: String,
        problem: String,
    },
    /// urdf-rs could not parse the XML (or a required attribute/element is missing).
    #[error("malformed URDF: {message}")]
    Xml { message: String },
    /// The URDF has no `<link>`.
    #[error("the URDF has no <link>")]
    NoLinks,
    /// Two links share a name.
    #[error("link '{link}' is defined twice")]
    DuplicateLink { link: String },
    /// Two joints share a name.
    #[error("joint '{joint}' is defined twice")]
    DuplicateJoint { joint: String },
    /// A joint refers to a link that is not defined.
    #[error("joint '{joint}': {role} link '{link}' does not exist")]
    UnknownLink {
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        link: String,
    },
    /// A link is the child of two joints (a URDF is a tree).
    #[error("link '{link}' is the child of two joints, '{first}' and '{second}'")]
    TwoParents {
        link: String,
        first: String,
        second: String,
    },
    /// The joints form a closed loop.
    #[error("the joints form a cycle: {}", describe_cycle(.links, .joints))]
    Cycle {
        /// Links along the cycle, each the parent of the next (the last is the parent of the first).
        links: Vec<String>,
        /// `joints[i]` connects `links[i]` to `links[i + 1]` (cyclically).
        joints: Vec<String>,
    },
    /// More than one link is no joint's child.
    #[error(
        "several root links (links that are no joint's child): {}; a URDF tree has exactly one",
        quoted(.roots)
    )]
    SeveralRoots { roots: Vec<String> },
    /// A joint type this crate does not model.
    #[error(
        "joint '{joint}': joint type '{kind}' is not supported (only revolute, continuous, \
         prismatic and fixed)"
    )]
    UnsupportedJoint { joint: String, kind: String },
    /// A number that must be finite is NaN or infinite.
    #[error("{element} {field}: {value} is not a finite number")]
    NotFinite {
        /// e.g. `link 'link1'` or `joint 'elbow'`.
        element: String,
        /// e.g. `<inertial><mass value>`.
        field: String,
        value: f64,
    },
    /// A finite number beyond what any manipulator has (a units or typing error; such numbers
    /// also wreck the floating-point dynamics).
    #[error("{element} {field}: {} is beyond the plausible range ±{} {unit}", num(*.value), num(*.limit))]
    OutOfRange {
        element: String,
        field: String,
        value: f64,
        limit: f64,
        unit: &'static str,
    },
    /// A link with negative mass.
    #[error("link '{link}' <inertial><mass value>: mass {mass} is negative")]
    NegativeMass { link: String, mass: f64 },
    /// A rotational inertia that no rigid body can have.
    #[error(
        "link '{link}' <inertial><inertia>: {problem} (principal moments {}, {}, {} kg·m²)",
        num(.principal_moments[0]), num(.principal_moments[1]), num(.principal_moments[2])
    )]
    BadInertia {
        link: String,
        /// "not positive definite" or the violated triangle inequality.
        problem: String,
        /// Ascending.
        principal_moments: [f64; 3],
    },
    /// A `<collision>` primitive with a zero or negative size.
    #[error("link '{link}' {field}: {} must be > 0 (a collision primitive needs a positive size)", num(*.value))]
    NonPositiveSize {
        link: String,
        /// e.g. `<collision><geometry><box size>`.
        field: String,
        value: f64,
    },
    /// A moving joint with a zero axis.
    #[error("joint '{joint}' <axis xyz>: the axis is zero")]
    ZeroAxis { joint: String },
    /// Inconsistent `<limit>` values.
    #[error("joint '{joint}' <limit>: {problem}")]
    BadLimits { joint: String, problem: String },
    /// A negative `<dynamics>` coefficient.
    #[error("joint '{joint}' <dynamics {field}>: {value} is negative")]
    NegativeDynamics {
        joint: String,
        field: &'static str,
        value: f64,
    },
    /// A moving joint whose subtree has no mass and no inertia about its axis.
    #[error(
        "joint '{joint}' (child link '{link}') moves no mass and no inertia about its axis: \
         its subtree is massless, so the mass matrix would be singular"
    )]
    MasslessSubtree { joint: String, link: String },
    /// Any other model error of `ModelBuilder::build` or `Model::with_drives`.
    #[error("{0}")]
    Model(ModelError),

    // ---- motor sidecar ---------------------------------------------------------------------
    /// The YAML reader rejected the file: syntax, a wrong type, an unknown or duplicated field.
    /// `context` names the block (`joint 'elbow'`, `defaults:`) when known; `message` carries the
    /// line, column and a snippet.
    #[error("{}{message}", context.as_ref().map(|c| format!("{c}: ")).unwrap_or_default())]
    Yaml {
        context: Option<String>,
        message: String,
    },
    /// An entry under `joints:` names no moving joint of the model.
    #[error(
        "joints: entry '{joint}'{}: the model has no moving joint of that name (moving joints: \
         {})",
        At(*.pos), .known.join(", ")
    )]
    UnknownDriveJoint {
        joint: String,
        pos: Option<TextPos>,
        known: Vec<String>,
    },
    /// A moving joint without an entry under `joints:`.
    #[error("joint '{joint}': no drive data (add an entry '{joint}:' under joints:)")]
    MissingDrive { joint: String },
    /// A drive field given neither in the joint's entry nor in `defaults:`.
    #[error(
        "joint '{joint}': field '{field}' ({symbol}) is missing in its entry and in defaults:"
    )]
    MissingDriveField {
        joint: String,
        field: &'static str,
        symbol: &'static str,
    },
    /// A drive value outside its range (Drive::validate).
    #[error(
        "joint '{joint}': field '{field}' ({symbol}) = {value} from {origin}{} is invalid: it \
         must be a finite number {constraint}",
        At(*.pos)
    )]
    BadDrive {
        joint: String,
        field: &'static str,
        symbol: &'static str,
        value: f64,
        origin: ValueOrigin,
        pos: Option<TextPos>,
        /// `"> 0 (in [1e-12, 1e12])"` or `"≥ 0 (0 or in [1e-12, 1e12])"`.
        constraint: &'static str,
    },
}

/// A number with about 6 significant digits, without an exponent where it reads well.
pub(crate) fn num(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-3..1e6).contains(&a) {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_owned()
        } else {
            s.to_owned()
        }
    } else {
        format!("{x:.6e}")
    }
}

fn describe_cycle(links: &[String], joints: &[String]) -> String {
    let mut s = String::new();
    for (l, j) in links.iter().zip(joints) {
        s.push_str(&format!("link '{l}' -> joint '{j}' -> "));
    }
    if let Some(first) = links.first() {
        s.push_str(&format!("link '{first}'"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_read_well() {
        assert_eq!(num(3.0), "3");
        assert_eq!(num(0.9999999999999998), "1");
        assert_eq!(num(-1.25), "-1.25");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-1e-20), "-1.000000e-20");
        assert_eq!(num(2.5e-5), "2.500000e-5");
    }
}
