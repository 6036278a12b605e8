//! A pass over the URDF's XML before urdf-rs sees it, so that malformed input is reported with
//! its line, column and element (urdf-rs' own errors name neither), and hostile input is
//! refused before a recursive parser meets it.
//!
//! Checked, for the elements urdf-rs reads (`<link>`, `<joint>`, `<material>` under `<robot>`
//! and everything below them): XML well-formedness; nesting depth at most [`MAX_DEPTH`]; every
//! numeric attribute urdf-rs parses holds the right count of numbers; the attributes and child
//! elements urdf-rs requires are present; the joint type is one URDF knows. Elements urdf-rs
//! drops (`<gazebo>`, `<transmission>`, …) are only checked for well-formedness. A document
//! with a `<!DOCTYPE>` is refused before its root element is read, so entities declared in a
//! DTD (an entity-expansion bomb) never reach urdf-rs' own XML reader.
//!
//! A child element URDF does not define inside `<link>`, `<joint>`, `<inertial>`, `<visual>`,
//! `<collision>` or `<material>` (a misspelt `<inertail>` or `<dynamcis>`, say) is dropped by
//! urdf-rs without a word; here it becomes a warning naming its line and the elements URDF
//! allows there, since the link or joint then loads without what the author meant it to have.

use xml::common::{Position, TextPosition};
use xml::reader::{ParserConfig, XmlEvent};

use crate::error::{ErrorKind, TextPos};

/// Deepest element nesting accepted (a URDF needs 5: robot, link, visual, geometry, mesh).
pub const MAX_DEPTH: usize = 64;

/// `(element, attribute, count)`: the numeric attributes urdf-rs parses, and how many numbers
/// each holds.
const NUMERIC: &[(&str, &str, usize)] = &[
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("axis", "xyz", 3),
    ("mass", "value", 1),
    ("inertia", "ixx", 1),
    ("inertia", "ixy", 1),
    ("inertia", "ixz", 1),
    ("inertia", "iyy", 1),
    ("inertia", "iyz", 1),
    ("inertia", "izz", 1),
    ("limit", "lower", 1),
    ("limit", "upper", 1),
    ("limit", "effort", 1),
    ("limit", "velocity", 1),
    ("limit", "acceleration", 1),
    ("limit", "deceleration", 1),
    ("limit", "jerk", 1),
    ("dynamics", "damping", 1),
    ("dynamics", "friction", 1),
    ("mimic", "multiplier", 1),
    ("mimic", "offset", 1),
    ("safety_controller", "soft_lower_limit", 1),
    ("safety_controller", "soft_upper_limit", 1),
    ("safety_controller", "k_position", 1),
    ("safety_controller", "k_velocity", 1),
    ("calibration", "rising", 1),
    ("calibration", "falling", 1),
    ("box", "size", 3),
    ("cylinder", "radius", 1),
    ("cylinder", "length", 1),
    ("capsule", "radius", 1),
    ("capsule", "length", 1),
    ("sphere", "radius", 1),
    ("mesh", "scale", 3),
    ("color", "rgba", 4),
];

/// `(parent element, element, required attributes)`; parent `""` means any.
const REQUIRED_ATTRIBUTES: &[(&str, &str, &[&str])] = &[
    ("robot", "link", &["name"]),
    ("robot", "joint", &["name", "type"]),
    ("robot", "material", &["name"]),
    ("joint", "parent", &["link"]),
    ("joint", "child", &["link"]),
    ("joint", "axis", &["xyz"]),
    ("joint", "limit", &["velocity"]),
    ("joint", "mimic", &["joint"]),
    ("joint", "safety_controller", &["k_velocity"]),
    ("inertial", "mass", &["value"]),
    (
        "inertial",
        "inertia",
        &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
    ),
    ("geometry", "box", &["size"]),
    ("geometry", "cylinder", &["radius", "length"]),
    ("geometry", "capsule", &["radius", "length"]),
    ("geometry", "sphere", &["radius"]),
    ("geometry", "mesh", &["filename"]),
    ("material", "color", &["rgba"]),
    ("material", "texture", &["filename"]),
];

/// `(element, required children)`.
const REQUIRED_CHILDREN: &[(&str, &[&str])] = &[
    ("joint", &["parent", "child"]),
    ("inertial", &["mass", "inertia"]),
    ("visual", &["geometry"]),
    ("collision", &["geometry"]),
];

/// `(element, the children URDF defines for it)`: any other child is warned about.
const KNOWN_CHILDREN: &[(&str, &[&str])] = &[
    ("link", &["inertial", "visual", "collision"]),
    (
        "joint",
        &[
            "origin",
            "parent",
            "child",
            "axis",
            "calibration",
            "dynamics",
            "limit",
            "mimic",
            "safety_controller",
        ],
    ),
    ("inertial", &["origin", "mass", "inertia"]),
    ("visual", &["origin", "geometry", "material"]),
    ("collision", &["origin", "geometry"]),
    ("material", &["color", "texture"]),
];

/// The children a `<geometry>` may have (urdf-rs's variants).
const GEOMETRY_KINDS: [&str; 5] = ["box", "cylinder", "capsule", "sphere", "mesh"];

const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// Whether urdf-rs reads `element` opened below `stack`: `<link>`, `<joint>` and `<material>`
/// under `<robot>` and everything inside them.
fn is_read(stack: &[Open], element: &str) -> bool {
    const READ: [&str; 3] = ["link", "joint", "material"];
    match stack.len() {
        0 => false,
        1 => READ.contains(&element),
        _ => READ.contains(&stack[1].name.as_str()),
    }
}

struct Open {
    name: String,
    /// `link 'x'` or `joint 'y'` for those elements.
    label: Option<String>,
    pos: TextPos,
    children: Vec<String>,
}

fn pos(p: TextPosition) -> TextPos {
    TextPos {
        line: p.row as usize + 1,
        column: p.column as usize + 1,
    }
}

/// `link 'x' <inertial><origin>`: the nearest link/joint and the elements below it.
fn describe(stack: &[Open], leaf: &str) -> String {
    let from = stack.iter().rposition(|o| o.label.is_some());
    let mut s = String::new();
    let start = match from {
        Some(i) => {
            s.push_str(stack[i].label.as_deref().unwrap_or_default());
            s.push(' ');
            i + 1
        }
        None => stack.len().saturating_sub(1).min(1),
    };
    for o in &stack[start..] {
        s.push_str(&format!("<{}>", o.name));
    }
    s.push_str(&format!("<{leaf}>"));
    s
}

/// Checks the XML as described in the module documentation; the warnings about unknown
/// elements are returned.
pub(crate) fn check(xml: &str) -> Result<Vec<String>, ErrorKind> {
    let config = ParserConfig::new()
        .trim_whitespace(true)
        .ignore_comments(true)
        .coalesce_characters(true);
    let mut reader = config.create_reader(xml.as_bytes());
    let mut stack: Vec<Open> = Vec::new();
    let mut seen_root = false;
    let mut warnings = Vec::new();
    loop {
        let event = reader.next().map_err(|e| ErrorKind::XmlSyntax {
            pos: pos(e.position()),
            message: e.msg().to_owned(),
        })?;
        match event {
            XmlEvent::StartElement {
                name, attributes, ..
            } => {
                let here = pos(reader.position());
                let element = name.local_name;
                // urdf-rs reads <link>, <joint> and <material> under <robot> and drops the rest.
                let read = is_read(&stack, &element);
                let attr = |n: &str| {
                    attributes
                        .iter()
                        .find(|a| a.name.local_name == n)
                        .map(|a| a.value.as_str())
                };
                let label = match (stack.len(), element.as_str()) {
                    (1, "link" | "joint") => {
                        Some(format!("{element} '{}'", attr("name").unwrap_or_default()))
                    }
                    _ => None,
                };
                let bad = |what: String| ErrorKind::XmlElement {
                    pos: here,
                    element: label.clone().unwrap_or_else(|| describe(&stack, &element)),
                    problem: what,
                };
                if stack.len() >= MAX_DEPTH {
                    return Err(bad(format!(
                        "elements are nested more than {MAX_DEPTH} levels deep"
                    )));
                }
                if stack.is_empty() {
                    if reader.doctype().is_some() {
                        return Err(ErrorKind::XmlSyntax {
                            pos: here,
                            message: "the document has a <!DOCTYPE> declaration: DTDs and their \
                                      entities are refused (no URDF needs one, and entity \
                                      expansion is an attack vector)"
                                .to_owned(),
                        });
                    }
                    if seen_root {
                        return Err(bad("a second root element".to_owned()));
                    }
                    seen_root = true;
                    if element != "robot" {
                        return Err(bad("the root element must be <robot>".to_owned()));
                    }
                }
                if read {
                    let parent = stack.last().map_or("", |o| o.name.as_str());
                    for (p, e, required) in REQUIRED_ATTRIBUTES {
                        if *e == element && (p.is_empty() || *p == parent) {
                            if let Some(missing) = required.iter().find(|a| attr(a).is_none()) {
                                return Err(bad(format!(
                                    "the required attribute '{missing}' is missing"
                                )));
                            }
                        }
                    }
                    for (e, a, count) in NUMERIC {
                        if *e != element {
                            continue;
                        }
                        if let Some(text) = attr(a) {
                            numbers(text, *count).map_err(|problem| {
                                bad(format!("attribute {a}=\"{text}\": {problem}"))
                            })?;
                        }
                    }
                    if let Some((_, known)) = KNOWN_CHILDREN.iter().find(|(e, _)| *e == parent) {
                        if !known.contains(&element.as_str()) {
                            let owner = stack.last().and_then(|o| o.label.clone());
                            warnings.push(format!(
                                "line {}, column {}: {} has an element <{element}> that URDF \
                                 does not define there, and it is ignored (URDF allows {})",
                                here.line,
                                here.column,
                                owner
                                    .unwrap_or_else(|| describe(&stack[..stack.len() - 1], parent)),
                                known
                                    .iter()
                                    .map(|k| format!("<{k}>"))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ));
                        }
                    }
                    if parent == "geometry" && !GEOMETRY_KINDS.contains(&element.as_str()) {
                        return Err(bad(format!(
                            "<{element}> is not a URDF geometry (box, cylinder, capsule, sphere, \
                             mesh)"
                        )));
                    }
                    if element == "joint" && stack.len() == 1 {
                        let t = attr("type").unwrap_or_default();
                        if !JOINT_TYPES.contains(&t) {
                            return Err(bad(format!(
                                "type '{t}' is not a URDF joint type (revolute, continuous, \
                                 prismatic, fixed, floating, planar, spherical)"
                            )));
                        }
                    }
                }
                if let Some(top) = stack.last_mut() {
                    top.children.push(element.clone());
                }
                stack.push(Open {
                    name: element,
                    label,
                    pos: here,
                    children: Vec::new(),
                });
            }
            XmlEvent::EndElement { .. } => {
                let Some(open) = stack.pop() else { continue };
                if !is_read(&stack, &open.name) {
                    continue;
                }
                if open.name == "geometry" && open.children.len() != 1 {
                    return Err(ErrorKind::XmlElement {
                        pos: open.pos,
                        element: describe(&stack, &open.name),
                        problem: format!(
                            "needs exactly one shape (box, cylinder, capsule, sphere or mesh), \
                             found {}",
                            open.children.len()
                        ),
                    });
                }
                for (e, children) in REQUIRED_CHILDREN {
                    if *e != open.name {
                        continue;
                    }
                    if let Some(missing) = children
                        .iter()
                        .find(|c| !open.children.contains(&c.to_string()))
                    {
                        return Err(ErrorKind::XmlElement {
                            pos: open.pos,
                            element: open
                                .label
                                .clone()
                                .unwrap_or_else(|| describe(&stack, &open.name)),
                            problem: format!("the required element <{missing}> is missing"),
                        });
                    }
                }
            }
            XmlEvent::EndDocument => return Ok(warnings),
            _ => {}
        }
    }
}

/// `count` whitespace-separated numbers (any f64 spelling; non-finite ones are caught later
/// with the field named).
fn numbers(text: &str, count: usize) -> Result<(), String> {
    let tokens: Vec<&str> = text.split_whitespace().collect();
    if tokens.len() != count {
        return Err(if count == 1 {
            "expected one number".to_owned()
        } else {
            format!("expected {count} numbers, found {}", tokens.len())
        });
    }
    match tokens.iter().find(|t| t.parse::<f64>().is_err()) {
        Some(t) => Err(format!("'{t}' is not a number")),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(xml: &str) -> String {
        check(xml).err().map(|e| e.to_string()).unwrap_or_default()
    }

    #[test]
    fn errors_carry_position_and_element() {
        let m = msg(
            "<robot name=\"r\">\n  <link name=\"a\">\n    <inertial>\n      <mass value=\"x\"/>\n",
        );
        assert!(
            m.contains("line 4") && m.contains("link 'a' <inertial><mass>"),
            "{m}"
        );
        assert!(m.contains("'x' is not a number"), "{m}");
        let m = msg("<robot name=\"r\"><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint></robot>");
        assert!(
            m.contains("joint 'j'") && m.contains("<child> is missing"),
            "{m}"
        );
        let m = msg("<robot name=\"r\"><link name=\"a\"></robot>");
        assert!(m.contains("line 1"), "{m}");
        let m = msg("<robot name=\"r\"><joint name=\"j\" type=\"hinge\"/></robot>");
        assert!(m.contains("type 'hinge'"), "{m}");
    }

    #[test]
    fn a_geometry_holds_exactly_one_known_shape() {
        let m = msg("<robot name=\"r\">\n<link name=\"a\"><collision><geometry>\n<cylindeA radius=\"1\"/></geometry></collision></link></robot>");
        assert!(
            m.contains("line 3")
                && m.contains("link 'a' <collision><geometry><cylindeA>")
                && m.contains("is not a URDF geometry"),
            "{m}"
        );
        let m = msg("<robot name=\"r\"><link name=\"a\"><visual><geometry></geometry></visual></link></robot>");
        assert!(
            m.contains("<visual><geometry>")
                && m.contains("needs exactly one shape")
                && m.contains("found 0"),
            "{m}"
        );
        let two = "<robot name=\"r\"><link name=\"a\"><collision><geometry><sphere radius=\"1\"/><box size=\"1 1 1\"/></geometry></collision></link></robot>";
        assert!(msg(two).contains("found 2"), "{}", msg(two));
        let ok = "<robot name=\"r\"><link name=\"a\"><collision><geometry><sphere radius=\"1\"/></geometry></collision></link></robot>";
        assert!(check(ok).is_ok(), "{}", msg(ok));
    }

    #[test]
    fn ignored_elements_are_not_checked() {
        let ok =
            "<robot name=\"r\"><gazebo><origin xyz=\"bad\"/></gazebo><link name=\"a\"/></robot>";
        assert!(check(ok).is_ok(), "{}", msg(ok));
    }

    /// A misspelt child of a link, joint or inertial is warned about with its line, the link or
    /// joint it sits in and the elements URDF allows there; URDF's own children and elements
    /// outside `<link>`/`<joint>`/`<material>` (extensions such as `<gazebo>`) are not.
    #[test]
    fn unknown_elements_are_warned_about() {
        let xml = "<robot name=\"r\">\n<link name=\"a\">\n  <inertail><mass value=\"1\"/></inertail>\n</link>\n\
                   <link name=\"b\"><inertial><mas value=\"1\"/><mass value=\"1\"/>\
                   <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>\
                   </inertial></link>\n\
                   <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
                   <dynamcis damping=\"1\"/><limit velocity=\"1\"/></joint></robot>";
        let warnings = match check(xml) {
            Ok(w) => w,
            Err(e) => panic!("{e}"),
        };
        assert_eq!(warnings.len(), 3, "{warnings:?}");
        assert!(
            warnings[0].starts_with("line 3, column 3: link 'a' has an element <inertail>")
                && warnings[0].contains("URDF allows <inertial>, <visual>, <collision>"),
            "{}",
            warnings[0]
        );
        assert!(
            warnings[1].contains("link 'b' <inertial> has an element <mas>")
                && warnings[1].contains("<origin>, <mass>, <inertia>"),
            "{}",
            warnings[1]
        );
        assert!(
            warnings[2].contains("joint 'j' has an element <dynamcis>")
                && warnings[2].contains("<dynamics>"),
            "{}",
            warnings[2]
        );
        let clean = "<robot name=\"r\"><gazebo><plugin/></gazebo><material name=\"m\"><color rgba=\"1 0 0 1\"/></material>\
                     <link name=\"a\"><inertial><origin xyz=\"0 0 0\"/><mass value=\"1\"/>\
                     <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\
                     <visual><geometry><box size=\"1 1 1\"/></geometry><material name=\"m\"/></visual>\
                     <collision><origin xyz=\"0 0 0\"/><geometry><sphere radius=\"1\"/></geometry></collision></link>\
                     <link name=\"b\"/><joint name=\"j\" type=\"revolute\"><origin xyz=\"0 0 0\"/><parent link=\"a\"/>\
                     <child link=\"b\"/><axis xyz=\"0 0 1\"/><calibration rising=\"0\"/><dynamics damping=\"1\"/>\
                     <limit velocity=\"1\"/><safety_controller k_velocity=\"1\"/></joint></robot>";
        assert_eq!(check(clean).map_err(|e| e.to_string()), Ok(Vec::new()));
    }

    #[test]
    fn deep_nesting_is_refused() {
        let mut s = String::from("<robot name=\"r\">");
        for _ in 0..10_000 {
            s.push_str("<a>");
        }
        let m = msg(&s);
        assert!(m.contains("nested more than 64"), "{m}");
    }
}
