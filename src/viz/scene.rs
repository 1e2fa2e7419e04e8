//! What a scene holds: shapes fixed in frames of a model, lines between points, point trails, and the
//! defaults a model gives without being asked (a link from joint point to joint point, each body's
//! mass centre and its ellipsoid of equal inertia, axes on each frame, a grid on the ground).

use crate::dynamics::{Body, Model};
use crate::kinematics::{Frame, Point, Vector};

/// A colour as red, green, blue in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Color(pub f32, pub f32, pub f32);

impl Color {
    /// The palette bodies are drawn from, in turn.
    pub const PALETTE: [Color; 6] = [
        Color(0.26, 0.52, 0.96),
        Color(0.96, 0.55, 0.15),
        Color(0.30, 0.69, 0.31),
        Color(0.86, 0.22, 0.27),
        Color(0.58, 0.40, 0.74),
        Color(0.55, 0.34, 0.29),
    ];
}

/// A solid's geometry, in its own axes (fixed in the frame it is attached to).
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A box of the given full edge lengths along x, y and z.
    Box {
        /// Edge lengths.
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// An ellipsoid of the given semi-axes along x, y and z.
    Ellipsoid {
        /// Semi-axes.
        semi_axes: [f64; 3],
    },
    /// A cylinder along z, centred on the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along z.
        length: f64,
    },
    /// A capsule along z (a cylinder with hemispherical ends), centred on the origin.
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part along z.
        length: f64,
    },
    /// A triangle mesh read from an STL (ASCII or binary) or OBJ file when the page is written, scaled
    /// by `scale` along each axis.
    Mesh {
        /// The file.
        path: std::path::PathBuf,
        /// Scale along x, y, z.
        scale: [f64; 3],
    },
}

/// A solid fixed in a frame, with its origin at a point of that frame.
#[derive(Clone, Debug)]
pub struct Shape {
    /// A name for the legend and for errors.
    pub name: String,
    /// The point the shape's origin sits at.
    pub point: Point,
    /// The frame the shape's axes are fixed in.
    pub frame: Frame,
    /// The geometry.
    pub geometry: Geometry,
    /// A constant offset of the shape's origin from `point`, in `frame`'s axes.
    pub offset: [f64; 3],
    /// A constant rotation of the shape's axes in `frame` (columns are the shape's axes in `frame`).
    pub rotation: [[f64; 3]; 3],
    /// Its colour.
    pub color: Color,
    /// Opacity in `[0, 1]`.
    pub opacity: f32,
}

impl Shape {
    /// A shape at `point`, axes along `frame`'s.
    pub fn new(name: impl Into<String>, point: &Point, frame: &Frame, geometry: Geometry) -> Shape {
        Shape {
            name: name.into(),
            point: point.clone(),
            frame: frame.clone(),
            geometry,
            offset: [0.0; 3],
            rotation: IDENTITY,
            color: Color::PALETTE[0],
            opacity: 1.0,
        }
    }

    /// The same shape moved by `offset` (in the frame's axes).
    pub fn offset(mut self, offset: [f64; 3]) -> Shape {
        self.offset = offset;
        self
    }

    /// The same shape turned so that its z axis lies along `axis` (in the frame's axes; cylinders and
    /// capsules are along their z).
    pub fn along(mut self, axis: [f64; 3]) -> Shape {
        self.rotation = rotation_taking_z_to(axis);
        self
    }

    /// The same shape in `color`.
    pub fn color(mut self, color: Color) -> Shape {
        self.color = color;
        self
    }

    /// The same shape with `opacity`.
    pub fn opacity(mut self, opacity: f32) -> Shape {
        self.opacity = opacity.clamp(0.0, 1.0);
        self
    }
}

/// A straight line between two points, redrawn as they move; with a `tension` expression its colour
/// shows the tension (blue slack or compressed, red pulling), as for springs and muscles.
#[derive(Clone, Debug)]
pub struct Line {
    /// A name.
    pub name: String,
    /// One end.
    pub from: Point,
    /// The other end.
    pub to: Point,
    /// Its colour when no tension is given.
    pub color: Color,
    /// The tension along the line, an expression of the state (positive pulling the ends together).
    pub tension: Option<crate::symbolic::Expr>,
    /// Drawn as a thick link (a capsule) rather than a thin line.
    pub link: bool,
}

/// The path a point leaves behind it.
#[derive(Clone, Debug)]
pub struct Trail {
    /// A name.
    pub name: String,
    /// The point.
    pub point: Point,
    /// Its colour.
    pub color: Color,
}

/// A scene: what is drawn of a model, all of it posed by expressions of the state.
#[derive(Clone, Debug)]
pub struct Scene {
    pub(crate) ground: Frame,
    pub(crate) origin: Point,
    pub(crate) shapes: Vec<Shape>,
    pub(crate) lines: Vec<Line>,
    pub(crate) trails: Vec<Trail>,
    pub(crate) frames: Vec<(String, Frame, Point)>,
    pub(crate) markers: Vec<(String, Point, Color)>,
    pub(crate) ellipsoids: Vec<(usize, Color)>,
    pub(crate) bodies: Vec<Body>,
    pub(crate) gravity: Option<Vector>,
    pub(crate) grid: bool,
}

pub(crate) const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

impl Scene {
    /// An empty scene in the model's ground frame and origin (a grid on the ground, nothing else).
    ///
    /// # Errors
    /// [`crate::Error::NoOrigin`] when the model has no origin point.
    pub fn empty(model: &Model) -> Result<Scene, crate::Error> {
        let origin = model.origin().cloned().ok_or(crate::Error::NoOrigin)?;
        Ok(Scene {
            ground: model.newtonian().clone(),
            origin,
            shapes: Vec::new(),
            lines: Vec::new(),
            trails: Vec::new(),
            frames: Vec::new(),
            markers: Vec::new(),
            ellipsoids: Vec::new(),
            bodies: model.bodies().to_vec(),
            gravity: model.gravity().cloned(),
            grid: true,
        })
    }

    /// What the model gives by itself: for each body a link from its joint point through its mass
    /// centre to the joint points of the bodies hung from it (to the far end of a uniform link when it
    /// has no other), a mark at its mass centre, the ellipsoid of equal inertia of a rigid body, and
    /// the axes of its frame; the ground's axes and a grid.
    ///
    /// A body's joint points are read off the points' positions: the point its mass centre is located
    /// from, and the points other bodies' mass centres are located from that are located from it.
    ///
    /// # Errors
    /// As for [`Scene::empty`].
    pub fn from_model(model: &Model) -> Result<Scene, crate::Error> {
        let mut s = Scene::empty(model)?;
        s.frames.push((model.newtonian().name().to_string(), model.newtonian().clone(), s.origin.clone()));
        let centres: Vec<Point> = model.bodies().iter().map(body_point).collect();
        for (i, b) in model.bodies().iter().enumerate() {
            let color = Color::PALETTE[i % Color::PALETTE.len()];
            let mc = &centres[i];
            // The joint to the parent: the point the mass centre is located from (the origin too, for
            // a body pinned there).
            let mut joints: Vec<Point> = Vec::new();
            if let Some((p, _)) = mc.parent() {
                joints.push(p.clone());
            }
            // The joints of the bodies hung from this one: the point another body's mass centre is
            // located from, itself located from this mass centre directly or through one point (a
            // slider's moving point on the parent's joint point).
            for (j, other) in centres.iter().enumerate() {
                if j == i {
                    continue;
                }
                let Some((p, _)) = other.parent() else { continue };
                let up1 = p.parent().map(|(q, _)| q);
                let up2 = up1.and_then(|q| q.parent()).map(|(q, _)| q);
                let hung = if up1 == Some(mc) {
                    Some(p)
                } else if up2 == Some(mc) {
                    up1
                } else {
                    None
                };
                if let Some(h) = hung
                    && h != mc
                    && !joints.contains(h)
                {
                    joints.push(h.clone());
                }
            }
            let name = body_name(b);
            for (k, j) in joints.iter().enumerate() {
                s.lines.push(Line {
                    name: format!("{name} link {k}"),
                    from: j.clone(),
                    to: mc.clone(),
                    color,
                    tension: None,
                    link: true,
                });
            }
            if joints.len() == 1 {
                // A uniform link: its far end as far beyond the mass centre as the joint is before it.
                if let Ok(r) = mc.pos_from(&joints[0]) {
                    let end = mc.locate(format!("{name}_end"), r);
                    s.lines.push(Line {
                        name: format!("{name} link end"),
                        from: mc.clone(),
                        to: end,
                        color,
                        tension: None,
                        link: true,
                    });
                }
            }
            s.markers.push((name.to_string(), mc.clone(), color));
            if let Body::Rigid(rb) = b {
                s.ellipsoids.push((i, color));
                s.frames.push((rb.frame.name().to_string(), rb.frame.clone(), rb.mass_center.clone()));
            }
        }
        Ok(s)
    }

    /// Adds a shape.
    pub fn add(&mut self, shape: Shape) -> &mut Scene {
        self.shapes.push(shape);
        self
    }

    /// The shapes added so far (a robot's visuals among them).
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// Adds a line between two points (a spring, a cable, a muscle's path), coloured by `tension` if
    /// one is given.
    pub fn add_line(
        &mut self,
        name: impl Into<String>,
        from: &Point,
        to: &Point,
        tension: Option<crate::symbolic::Expr>,
    ) -> &mut Scene {
        self.lines.push(Line {
            name: name.into(),
            from: from.clone(),
            to: to.clone(),
            color: Color(0.2, 0.2, 0.2),
            tension,
            link: false,
        });
        self
    }

    /// Adds the pathways of a [`crate::system::System`]'s force elements (springs, dampers,
    /// actuators, musculotendons along a pathway), each drawn along its path (over a wrapping surface
    /// in 16 pieces) and coloured by its tension: blue slack, turning red as it pulls (green as it
    /// pushes) towards the run's largest tension.
    ///
    /// # Errors
    /// [`crate::Error::PointsNotConnected`] for a pathway whose points have no chain of positions between
    /// them.
    pub fn add_pathways(&mut self, sys: &crate::system::System) -> Result<&mut Scene, crate::Error> {
        for (name, path, tension) in sys.pathways() {
            for w in path.polyline(16)?.windows(2) {
                self.add_line(name.clone(), &w[0], &w[1], Some(tension.clone()));
            }
        }
        Ok(self)
    }

    /// Adds the trail of a point.
    pub fn add_trail(&mut self, name: impl Into<String>, point: &Point, color: Color) -> &mut Scene {
        self.trails.push(Trail { name: name.into(), point: point.clone(), color });
        self
    }

    /// Hides or shows the ground grid.
    pub fn grid(&mut self, on: bool) -> &mut Scene {
        self.grid = on;
        self
    }

    /// Removes the default shapes of the body `name` (its link, mark, ellipsoid and axes), so that
    /// shapes of one's own stand in for them.
    pub fn hide_defaults_of(&mut self, name: &str) -> &mut Scene {
        let prefix = format!("{name} link");
        self.lines.retain(|l| !l.name.starts_with(&prefix));
        self.markers.retain(|m| m.0 != name);
        let bodies = &self.bodies;
        self.ellipsoids.retain(|(i, _)| body_name(&bodies[*i]) != name);
        let frame = bodies.iter().find(|b| body_name(b) == name).and_then(|b| match b {
            Body::Rigid(rb) => Some(rb.frame.clone()),
            Body::Particle(_) => None,
        });
        if let Some(f) = frame {
            self.frames.retain(|(_, g, _)| g != &f);
        }
        self
    }
}

pub(crate) fn body_name(b: &Body) -> &str {
    match b {
        Body::Rigid(rb) => &rb.name,
        Body::Particle(p) => &p.name,
    }
}

pub(crate) fn body_point(b: &Body) -> Point {
    match b {
        Body::Rigid(rb) => rb.mass_center.clone(),
        Body::Particle(p) => p.point.clone(),
    }
}

/// A rotation whose third column is `axis` normalized (the identity for z itself or a zero vector).
pub(crate) fn rotation_taking_z_to(axis: [f64; 3]) -> [[f64; 3]; 3] {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    if n.is_nan() || n <= 0.0 || !n.is_finite() {
        return IDENTITY;
    }
    let z = [axis[0] / n, axis[1] / n, axis[2] / n];
    // Any unit vector not along z, made perpendicular to it.
    let helper = if z[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let d = helper[0] * z[0] + helper[1] * z[1] + helper[2] * z[2];
    let mut x = [helper[0] - d * z[0], helper[1] - d * z[1], helper[2] - d * z[2]];
    let nx = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    x = [x[0] / nx, x[1] / nx, x[2] / nx];
    let y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]];
    // Rows of the matrix: component i of the columns x, y, z.
    [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotation_taking_z_to_an_axis_is_orthonormal_and_does() {
        for axis in [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.3, -2.0, 0.5], [0.0, 0.0, -1.0]] {
            let r = rotation_taking_z_to(axis);
            let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
            for i in 0..3 {
                assert!((r[i][2] - axis[i] / n).abs() < 1e-15);
                for j in 0..3 {
                    let dot: f64 = (0..3).map(|k| r[k][i] * r[k][j]).sum();
                    assert!((dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
                }
            }
        }
        assert_eq!(rotation_taking_z_to([0.0; 3]), IDENTITY);
    }
}
