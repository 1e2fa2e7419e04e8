//! A URDF's links and joints checked as a tree and reduced to the bodies that move: every fixed joint's
//! child merged into its parent (mass, mass centre and inertia combined), every link placed in the body
//! that carries it. All in `f64`, before any symbol is made.

use super::description::{Joint, JointType, Urdf};
use crate::Error;
use std::collections::HashMap;

/// A 3x3 matrix, rows first.
pub(crate) type M3 = [[f64; 3]; 3];

pub(crate) const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(crate) fn mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

pub(crate) fn apply(a: &M3, v: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

pub(crate) fn transpose(a: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

/// A rigid placement: the frame's unit vectors (columns of `rotation`) and origin in another frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Placement {
    pub rotation: M3,
    pub translation: [f64; 3],
}

impl Placement {
    pub(crate) const IDENTITY: Placement = Placement { rotation: IDENTITY, translation: [0.0; 3] };
    /// `self` followed by `inner` (a frame placed by `inner` in the frame `self` places).
    pub(crate) fn then(&self, inner: &Placement) -> Placement {
        let t = apply(&self.rotation, &inner.translation);
        Placement {
            rotation: mul(&self.rotation, &inner.rotation).map(|r| r.map(super::description::snap)),
            translation: std::array::from_fn(|i| self.translation[i] + t[i]),
        }
    }
}

/// The mass properties gathered on one body, about its frame's origin.
#[derive(Clone, Copy, Debug, Default)]
struct Gathered {
    mass: f64,
    first_moment: [f64; 3],
    /// About the body frame's origin, in its frame.
    inertia_origin: M3,
    /// How many inertials were gathered, and the first one's mass centre and central inertia (used as
    /// they are when it is the only one, with no round trip through the origin).
    count: usize,
    first: ([f64; 3], M3),
}

/// A body that moves: the link whose frame is its frame, and its mass properties.
#[derive(Clone, Debug)]
pub(crate) struct BodyPlan {
    /// The link whose frame is the body's.
    pub link: String,
    pub mass: f64,
    /// The mass centre in the body's frame.
    pub mass_center: [f64; 3],
    /// About the mass centre, in the body's frame: `[Ixx, Iyy, Izz, Ixy, Iyz, Izx]`.
    pub inertia: [f64; 6],
}

/// Where a link is: on which body (`None`: the ground), placed how in that body's frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LinkPlace {
    pub body: Option<usize>,
    pub placement: Placement,
}

/// A joint that moves: the URDF joint, the bodies it joins, and its child's frame in the parent body's
/// frame at zero coordinate.
#[derive(Clone, Debug)]
pub(crate) struct JointPlan {
    pub joint: usize,
    pub parent: Option<usize>,
    pub child: usize,
    pub placement: Placement,
}

/// The reduced tree: bodies in an order where a parent comes before its children.
#[derive(Clone, Debug)]
pub(crate) struct Tree {
    pub root: String,
    pub bodies: Vec<BodyPlan>,
    pub joints: Vec<JointPlan>,
    pub places: HashMap<String, LinkPlace>,
    /// With a floating base: the root body (index 0), on a free joint to the ground.
    pub floating: bool,
}

fn urdf_error(j: &Joint, problem: String) -> Error {
    Error::Urdf { element: format!("joint `{}`", j.name), line: j.line, problem }
}

/// Checks `urdf` as a tree and reduces it.
///
/// # Errors
/// [`Error::Urdf`] for a joint whose parent or child is not a link, a link that is the child of two
/// joints, a joint from a link to itself, a cycle, or links in more than one tree.
pub(crate) fn reduce(urdf: &Urdf, floating: bool) -> Result<Tree, Error> {
    let index: HashMap<&str, usize> = urdf.links.iter().enumerate().map(|(i, l)| (l.name.as_str(), i)).collect();
    let mut parent_joint: Vec<Option<usize>> = vec![None; urdf.links.len()];
    let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); urdf.links.len()];
    for (k, j) in urdf.joints.iter().enumerate() {
        let p = *index
            .get(j.parent.as_str())
            .ok_or_else(|| urdf_error(j, format!("has parent link `{}`, which is not a link of the file", j.parent)))?;
        let c = *index
            .get(j.child.as_str())
            .ok_or_else(|| urdf_error(j, format!("has child link `{}`, which is not a link of the file", j.child)))?;
        if p == c {
            return Err(urdf_error(j, format!("joins link `{}` to itself", j.parent)));
        }
        if let Some(other) = parent_joint[c] {
            return Err(urdf_error(
                j,
                format!(
                    "has child link `{}`, which is already the child of joint `{}`",
                    j.child, urdf.joints[other].name
                ),
            ));
        }
        parent_joint[c] = Some(k);
        child_joints[p].push(k);
    }
    let roots: Vec<usize> = (0..urdf.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            let j = &urdf.joints[parent_joint[0].expect("every link has a parent")];
            return Err(urdf_error(j, "is on a cycle: every link is some joint's child, so there is no root".into()));
        }
        many => {
            let names: Vec<String> = many.iter().map(|&l| format!("`{}`", urdf.links[l].name)).collect();
            return Err(Error::Urdf {
                element: format!("link `{}`", urdf.links[many[1]].name),
                line: 0,
                problem: format!("is not connected to the rest: the links {} are each a root", names.join(", ")),
            });
        }
    };
    let mut tree = Tree {
        root: urdf.links[root].name.clone(),
        bodies: Vec::new(),
        joints: Vec::new(),
        places: HashMap::new(),
        floating,
    };
    let mut gathered: Vec<Gathered> = Vec::new();
    let root_body = if floating {
        tree.bodies.push(BodyPlan { link: tree.root.clone(), mass: 0.0, mass_center: [0.0; 3], inertia: [0.0; 6] });
        gathered.push(Gathered::default());
        Some(0)
    } else {
        None
    };
    let mut place: Vec<Option<LinkPlace>> = vec![None; urdf.links.len()];
    place[root] = Some(LinkPlace { body: root_body, placement: Placement::IDENTITY });
    // Depth first, children in the file's order (Pinocchio's order too): each branch's speeds are
    // contiguous, parents before children.
    let mut stack: Vec<(usize, Option<usize>)> = vec![(root, None)];
    while let Some((l, via)) = stack.pop() {
        if let Some(k) = via {
            let j = &urdf.joints[k];
            let parent = place[index[j.parent.as_str()]].expect("a parent is placed before its children");
            let placement = parent.placement.then(&Placement::from(j.origin));
            place[l] = Some(if j.kind == JointType::Fixed {
                LinkPlace { body: parent.body, placement }
            } else {
                let b = tree.bodies.len();
                tree.bodies.push(BodyPlan {
                    link: j.child.clone(),
                    mass: 0.0,
                    mass_center: [0.0; 3],
                    inertia: [0.0; 6],
                });
                gathered.push(Gathered::default());
                tree.joints.push(JointPlan { joint: k, parent: parent.body, child: b, placement });
                LinkPlace { body: Some(b), placement: Placement::IDENTITY }
            });
        }
        let here = place[l].expect("placed");
        if let (Some(b), Some(inertial)) = (here.body, &urdf.links[l].inertial) {
            gather(&mut gathered[b], &here.placement.then(&Placement::from(inertial.origin)), inertial);
        }
        stack.extend(child_joints[l].iter().rev().map(|&k| (index[urdf.joints[k].child.as_str()], Some(k))));
    }
    if let Some(l) = (0..urdf.links.len()).find(|&l| place[l].is_none()) {
        let j = &urdf.joints[parent_joint[l].expect("an unreached link has a parent")];
        return Err(urdf_error(j, format!("is on a cycle through link `{}`", urdf.links[l].name)));
    }
    for (b, g) in tree.bodies.iter_mut().zip(&gathered) {
        finish(b, g);
    }
    tree.places = urdf.links.iter().zip(place).map(|(l, p)| (l.name.clone(), p.expect("every link placed"))).collect();
    Ok(tree)
}

impl From<super::description::Pose> for Placement {
    fn from(p: super::description::Pose) -> Placement {
        Placement { rotation: p.rotation(), translation: p.xyz }
    }
}

/// Adds a link's inertial, whose frame sits at `at` in the body's frame, to what the body carries.
fn gather(g: &mut Gathered, at: &Placement, inertial: &super::description::Inertial) {
    let [ixx, iyy, izz, ixy, iyz, ixz] = inertial.inertia;
    let local = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
    let r = &at.rotation;
    let central = mul(&mul(r, &local), &transpose(r));
    let (m, c) = (inertial.mass, at.translation);
    let cc: f64 = c.iter().map(|x| x * x).sum();
    if g.count == 0 {
        g.first = (c, central);
    }
    g.count += 1;
    g.mass += m;
    for i in 0..3 {
        g.first_moment[i] += m * c[i];
        for j in 0..3 {
            let shift = m * (if i == j { cc } else { 0.0 } - c[i] * c[j]);
            g.inertia_origin[i][j] += central[i][j] + shift;
        }
    }
}

/// The gathered properties about the mass centre.
fn finish(b: &mut BodyPlan, g: &Gathered) {
    b.mass = g.mass;
    if g.count == 1 {
        let (c, i) = g.first;
        b.mass_center = c;
        b.inertia = [i[0][0], i[1][1], i[2][2], i[0][1], i[1][2], i[2][0]];
        return;
    }
    let c = if g.mass > 0.0 { g.first_moment.map(|f| f / g.mass) } else { [0.0; 3] };
    let cc: f64 = c.iter().map(|x| x * x).sum();
    let i = |r: usize, s: usize| g.inertia_origin[r][s] - g.mass * (if r == s { cc } else { 0.0 } - c[r] * c[s]);
    // Round-off of the shift back and forth is cleaned: an entry below 1e-15 of the largest is zero.
    let raw = [i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(1, 2), i(2, 0)];
    let scale = raw.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    b.inertia = raw.map(|v| if v.abs() <= 1e-15 * scale { 0.0 } else { v });
    b.mass_center = c;
}
