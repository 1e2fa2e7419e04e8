//! Reading a URDF document into a [`Urdf`] with `roxmltree`: every element and attribute the format
//! defines for dynamics and drawing, checked as it is read, each error naming the element and its line.

use super::description::{Inertial, Joint, JointDynamics, JointType, Limit, Link, Mimic, Placed, Pose, Shape, Urdf};
use crate::Error;
use roxmltree::{Document, Node};
use std::collections::HashMap;

/// The error for `node`: `what` names the element (`joint \`elbow\``), `problem` says what is wrong.
fn bad(node: Node, what: impl Into<String>, problem: impl Into<String>) -> Error {
    let line = node.document().text_pos_at(node.range().start).row;
    Error::Urdf { element: what.into(), line, problem: problem.into() }
}

fn describe(node: Node) -> String {
    match node.attribute("name") {
        Some(n) => format!("{} `{n}`", node.tag_name().name()),
        None => format!("<{}>", node.tag_name().name()),
    }
}

fn children<'a, 'i>(node: Node<'a, 'i>, tag: &'static str) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children().filter(move |c| c.is_element() && c.tag_name().name() == tag)
}

fn child<'a, 'i>(node: Node<'a, 'i>, tag: &'static str, owner: &str) -> Result<Option<Node<'a, 'i>>, Error> {
    let mut it = children(node, tag);
    let first = it.next();
    if let Some(second) = it.next() {
        return Err(bad(second, owner, format!("has more than one <{tag}>")));
    }
    Ok(first)
}

/// The numbers of attribute `attr` of `node` (`n` of them), or `default` when it is absent.
fn numbers<const N: usize>(node: Node, attr: &str, owner: &str, default: Option<[f64; N]>) -> Result<[f64; N], Error> {
    let Some(text) = node.attribute(attr) else {
        return default.ok_or_else(|| bad(node, owner, format!("<{}> has no `{attr}`", node.tag_name().name())));
    };
    let mut out = [0.0; N];
    let mut words = text.split_whitespace();
    for slot in out.iter_mut() {
        let w = words.next().ok_or_else(|| {
            bad(node, owner, format!("`{attr}=\"{text}\"` of <{}> needs {N} numbers", node.tag_name().name()))
        })?;
        *slot = w.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
            bad(node, owner, format!("`{attr}` of <{}> has `{w}`, not a finite number", node.tag_name().name()))
        })?;
    }
    if words.next().is_some() {
        return Err(bad(
            node,
            owner,
            format!("`{attr}=\"{text}\"` of <{}> has more than {N} numbers", node.tag_name().name()),
        ));
    }
    Ok(out)
}

fn number(node: Node, attr: &str, owner: &str, default: Option<f64>) -> Result<f64, Error> {
    numbers::<1>(node, attr, owner, default.map(|d| [d])).map(|[v]| v)
}

fn pose(node: Node, owner: &str) -> Result<Pose, Error> {
    match child(node, "origin", owner)? {
        None => Ok(Pose::default()),
        Some(o) => {
            Ok(Pose { xyz: numbers(o, "xyz", owner, Some([0.0; 3]))?, rpy: numbers(o, "rpy", owner, Some([0.0; 3]))? })
        }
    }
}

fn name<'a>(node: Node<'a, '_>) -> Result<&'a str, Error> {
    match node.attribute("name") {
        Some(n) if !n.trim().is_empty() => Ok(n),
        _ => Err(bad(node, format!("<{}>", node.tag_name().name()), "has no name")),
    }
}

fn inertial(node: Node, owner: &str) -> Result<Inertial, Error> {
    let origin = pose(node, owner)?;
    let m = child(node, "mass", owner)?.ok_or_else(|| bad(node, owner, "<inertial> has no <mass>"))?;
    let mass = number(m, "value", owner, None)?;
    if mass < 0.0 {
        return Err(bad(m, owner, format!("has a negative mass ({mass})")));
    }
    let i = child(node, "inertia", owner)?.ok_or_else(|| bad(node, owner, "<inertial> has no <inertia>"))?;
    let get = |a: &str| number(i, a, owner, None);
    let inertia = [get("ixx")?, get("iyy")?, get("izz")?, get("ixy")?, get("iyz")?, get("ixz")?];
    if let Some(problem) = unphysical(&inertia) {
        return Err(bad(i, owner, problem));
    }
    Ok(Inertial { origin, mass, inertia })
}

/// Why `[ixx, iyy, izz, ixy, iyz, ixz]` is not the inertia of a body, if it is not: it must be positive
/// semidefinite (to a tolerance of `1e-9` of its largest moment, as files round their decimals).
fn unphysical(i: &[f64; 6]) -> Option<String> {
    let m = nalgebra::Matrix3::new(i[0], i[3], i[5], i[3], i[1], i[4], i[5], i[4], i[2]);
    let scale = i.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let ev = m.symmetric_eigenvalues();
    let low = ev.min();
    (low < -1e-9 * scale.max(1e-300))
        .then(|| format!("has an inertia that is not positive semidefinite (principal moment {low:e})"))
}

fn shape(node: Node, owner: &str) -> Result<Shape, Error> {
    let g = child(node, "geometry", owner)?
        .ok_or_else(|| bad(node, owner, format!("<{}> has no <geometry>", node.tag_name().name())))?;
    let s = g.children().find(|c| c.is_element()).ok_or_else(|| bad(g, owner, "<geometry> is empty"))?;
    let positive = |v: f64, what: &str| {
        if v > 0.0 { Ok(v) } else { Err(bad(s, owner, format!("has a {} whose {what} is {v}", s.tag_name().name()))) }
    };
    Ok(match s.tag_name().name() {
        "box" => {
            let size = numbers::<3>(s, "size", owner, None)?;
            for v in size {
                positive(v, "side")?;
            }
            Shape::Box { size }
        }
        "cylinder" => Shape::Cylinder {
            radius: positive(number(s, "radius", owner, None)?, "radius")?,
            length: positive(number(s, "length", owner, None)?, "length")?,
        },
        "capsule" => Shape::Capsule {
            radius: positive(number(s, "radius", owner, None)?, "radius")?,
            length: number(s, "length", owner, None)?.max(0.0),
        },
        "sphere" => Shape::Sphere { radius: positive(number(s, "radius", owner, None)?, "radius")? },
        "mesh" => Shape::Mesh {
            filename: s.attribute("filename").ok_or_else(|| bad(s, owner, "<mesh> has no `filename`"))?.to_string(),
            scale: numbers(s, "scale", owner, Some([1.0; 3]))?,
        },
        other => return Err(bad(s, owner, format!("has an unknown geometry <{other}>"))),
    })
}

fn rgba(material: Node, owner: &str, named: &HashMap<String, [f64; 4]>) -> Result<Option<[f64; 4]>, Error> {
    if let Some(c) = child(material, "color", owner)? {
        return Ok(Some(numbers(c, "rgba", owner, None)?));
    }
    Ok(material.attribute("name").and_then(|n| named.get(n).copied()))
}

fn placed(node: Node, owner: &str, named: &HashMap<String, [f64; 4]>) -> Result<Placed, Error> {
    let rgba = match child(node, "material", owner)? {
        Some(m) => rgba(m, owner, named)?,
        None => None,
    };
    Ok(Placed {
        name: node.attribute("name").map(str::to_string),
        origin: pose(node, owner)?,
        shape: shape(node, owner)?,
        rgba,
    })
}

fn link(node: Node, named: &HashMap<String, [f64; 4]>) -> Result<Link, Error> {
    let n = name(node)?;
    let owner = format!("link `{n}`");
    let inertial = child(node, "inertial", &owner)?.map(|i| inertial(i, &owner)).transpose()?;
    let visuals = children(node, "visual").map(|v| placed(v, &owner, named)).collect::<Result<_, _>>()?;
    let collisions = children(node, "collision").map(|v| placed(v, &owner, named)).collect::<Result<_, _>>()?;
    Ok(Link { name: n.to_string(), inertial, visuals, collisions })
}

fn joint(node: Node) -> Result<Joint, Error> {
    let n = name(node)?;
    let owner = format!("joint `{n}`");
    let kind = match node.attribute("type") {
        Some("revolute") => JointType::Revolute,
        Some("continuous") => JointType::Continuous,
        Some("prismatic") => JointType::Prismatic,
        Some("fixed") => JointType::Fixed,
        Some("floating") => JointType::Floating,
        Some("planar") => JointType::Planar,
        Some("spherical") => JointType::Spherical,
        Some(other) => return Err(bad(node, &owner, format!("has an unknown type `{other}`"))),
        None => return Err(bad(node, &owner, "has no type")),
    };
    let link_of = |tag: &'static str| -> Result<String, Error> {
        let e = child(node, tag, &owner)?.ok_or_else(|| bad(node, &owner, format!("has no <{tag}>")))?;
        e.attribute("link")
            .filter(|l| !l.trim().is_empty())
            .map(str::to_string)
            .ok_or_else(|| bad(e, &owner, format!("<{tag}> has no `link`")))
    };
    let (parent, child_link) = (link_of("parent")?, link_of("child")?);
    let axis = match child(node, "axis", &owner)? {
        None => [1.0, 0.0, 0.0],
        Some(a) => {
            let v = numbers::<3>(a, "xyz", &owner, Some([1.0, 0.0, 0.0]))?;
            let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if norm == 0.0 && kind != JointType::Fixed && kind != JointType::Floating {
                return Err(bad(a, &owner, "has a zero axis"));
            }
            if norm == 0.0 { [1.0, 0.0, 0.0] } else { v.map(|c| super::description::snap(c / norm)) }
        }
    };
    let limit = match child(node, "limit", &owner)? {
        None => None,
        Some(l) => {
            let lower = number(l, "lower", &owner, Some(f64::NEG_INFINITY))?;
            let upper = number(l, "upper", &owner, Some(f64::INFINITY))?;
            let (lower, upper) =
                if kind == JointType::Continuous { (f64::NEG_INFINITY, f64::INFINITY) } else { (lower, upper) };
            if lower > upper {
                return Err(bad(l, &owner, format!("has a lower limit {lower} above its upper limit {upper}")));
            }
            let effort = number(l, "effort", &owner, Some(f64::INFINITY))?;
            let velocity = number(l, "velocity", &owner, Some(f64::INFINITY))?;
            if effort < 0.0 || velocity < 0.0 {
                return Err(bad(l, &owner, "has a negative effort or velocity limit"));
            }
            Some(Limit { lower, upper, effort, velocity })
        }
    };
    let dynamics = match child(node, "dynamics", &owner)? {
        None => None,
        Some(d) => {
            let dy = JointDynamics {
                damping: number(d, "damping", &owner, Some(0.0))?,
                friction: number(d, "friction", &owner, Some(0.0))?,
            };
            if dy.damping < 0.0 || dy.friction < 0.0 {
                return Err(bad(d, &owner, "has a negative damping or friction"));
            }
            Some(dy)
        }
    };
    let mimic = match child(node, "mimic", &owner)? {
        None => None,
        Some(m) => Some(Mimic {
            joint: m.attribute("joint").map(str::to_string).ok_or_else(|| bad(m, &owner, "<mimic> has no `joint`"))?,
            multiplier: number(m, "multiplier", &owner, Some(1.0))?,
            offset: number(m, "offset", &owner, Some(0.0))?,
        }),
    };
    let line = node.document().text_pos_at(node.range().start).row;
    Ok(Joint {
        name: n.to_string(),
        kind,
        parent,
        child: child_link,
        origin: pose(node, &owner)?,
        axis,
        limit,
        dynamics,
        mimic,
        line,
    })
}

/// Reads a URDF document.
///
/// # Errors
/// [`Error::Urdf`] naming the element and line: XML that does not parse, a root that is not `<robot>`,
/// an element without a name, a link or joint named twice, a number that does not parse, an
/// `<inertial>` without a mass or with a negative one or an inertia that is not positive semidefinite,
/// an unknown joint type or geometry.
pub fn parse(xml: &str) -> Result<Urdf, Error> {
    let doc = Document::parse(xml).map_err(|e| Error::Urdf {
        element: "the document".into(),
        line: e.pos().row,
        problem: format!("is not well-formed XML: {e}"),
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(bad(root, describe(root), "is the root element: a URDF's root is <robot>"));
    }
    let robot_name = root.attribute("name").unwrap_or("robot").to_string();
    let mut named = HashMap::new();
    for m in children(root, "material") {
        let n = name(m)?;
        let owner = format!("material `{n}`");
        if let Some(c) = child(m, "color", &owner)? {
            named.insert(n.to_string(), numbers::<4>(c, "rgba", &owner, None)?);
        }
    }
    let mut links = Vec::new();
    let mut seen = HashMap::new();
    for l in children(root, "link") {
        let parsed = link(l, &named)?;
        if seen.insert(parsed.name.clone(), ()).is_some() {
            return Err(bad(l, format!("link `{}`", parsed.name), "is defined twice"));
        }
        links.push(parsed);
    }
    let mut joints = Vec::new();
    let mut seen = HashMap::new();
    for j in children(root, "joint") {
        let parsed = joint(j)?;
        if seen.insert(parsed.name.clone(), ()).is_some() {
            return Err(bad(j, format!("joint `{}`", parsed.name), "is defined twice"));
        }
        joints.push(parsed);
    }
    if links.is_empty() {
        return Err(bad(root, format!("robot `{robot_name}`"), "has no links"));
    }
    Ok(Urdf { name: robot_name, links, joints })
}
