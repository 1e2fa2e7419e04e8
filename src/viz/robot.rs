//! A robot read from a URDF, drawn as its file draws it: each link's `<visual>` elements become
//! [`Shape`]s fixed in the link's frame, and mesh file names (`package://`, `file://`, relative) are
//! found under the directories the caller gives.

use super::scene::{Color, Geometry, Scene, Shape};
use crate::Error;
use crate::dynamics::Model;
use crate::urdf::{Robot, Shape as UrdfShape};
use std::path::{Path, PathBuf};

/// What [`Scene::from_robot`] made: the scene, and the mesh files it could not find (those links
/// keep the model's default drawing).
#[derive(Debug)]
pub struct RobotScene {
    /// The scene.
    pub scene: Scene,
    /// The mesh file names, as the URDF writes them, that no search directory holds.
    pub missing_meshes: Vec<String>,
}

/// Where a URDF mesh file name points under `roots`: `package://<pkg>/<rest>` as `<root>/<pkg>/<rest>`
/// or `<root>/<rest>` (a root may be a package's parent or the package itself), `file://<path>` and
/// absolute paths as they are, relative names under each root. The first file that exists wins.
pub fn resolve_mesh(filename: &str, roots: &[&Path]) -> Option<PathBuf> {
    if let Some(path) = filename.strip_prefix("file://") {
        let p = PathBuf::from(path);
        return p.is_file().then_some(p);
    }
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(rest) = filename.strip_prefix("package://") {
        let inside = rest.split_once('/').map(|(_, r)| r);
        for root in roots {
            candidates.push(root.join(rest));
            if let Some(r) = inside {
                candidates.push(root.join(r));
            }
        }
    } else if Path::new(filename).is_absolute() {
        candidates.push(PathBuf::from(filename));
    } else {
        candidates.extend(roots.iter().map(|r| r.join(filename)));
    }
    candidates.into_iter().find(|p| p.is_file())
}

impl Scene {
    /// The scene of a robot: [`Scene::from_model`]'s drawing, with every link's `<visual>` shapes
    /// (box, cylinder, sphere, capsule, mesh) placed as the file places them, in the file's colours
    /// (a palette colour otherwise); a body whose links have visuals is drawn by them alone (its
    /// default drawing is hidden, as [`Scene::hide_defaults_of`] does). Mesh files are searched for under `mesh_roots` (see
    /// [`resolve_mesh`]); those not found are listed in [`RobotScene::missing_meshes`], and their
    /// links keep the default drawing.
    ///
    /// ```
    /// use symdyn::urdf::{self, Options};
    /// let robot = urdf::parse(r#"
    ///   <robot name="pendulum">
    ///     <link name="base"/>
    ///     <link name="arm">
    ///       <inertial><origin xyz="0 0 -0.5"/><mass value="2"/>
    ///         <inertia ixx="0.1" iyy="0.1" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    ///       <visual><origin xyz="0 0 -0.5"/><geometry><cylinder radius="0.03" length="1"/></geometry></visual>
    ///     </link>
    ///     <joint name="hinge" type="continuous">
    ///       <parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    ///     </joint>
    ///   </robot>"#)?
    ///   .robot(&Options::default())?;
    /// let model = robot.model()?;
    /// let drawn = symdyn::viz::Scene::from_robot(&robot, &model, &[])?;
    /// assert_eq!(drawn.scene.shapes().len(), 1);
    /// assert!(drawn.missing_meshes.is_empty());
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Scene::from_model`]'s; [`Error::Urdf`] for a link of the description the robot does not have;
    /// [`Error::Scene`] for a shape with a size that is not positive and finite.
    pub fn from_robot(robot: &Robot, model: &Model, mesh_roots: &[&Path]) -> Result<RobotScene, Error> {
        let mut scene = Scene::from_model(model)?;
        let mut missing = Vec::new();
        let mut drawn_bodies: Vec<String> = Vec::new();
        let mut count = 0usize;
        for link in &robot.urdf.links {
            let frame = robot.link_frame(&link.name)?;
            let owner = robot.body_of_link(&link.name)?;
            for (k, visual) in link.visuals.iter().enumerate() {
                let geometry = match &visual.shape {
                    UrdfShape::Box { size } => Geometry::Box { size: *size },
                    UrdfShape::Cylinder { radius, length } => Geometry::Cylinder { radius: *radius, length: *length },
                    UrdfShape::Sphere { radius } => Geometry::Sphere { radius: *radius },
                    UrdfShape::Capsule { radius, length } => Geometry::Capsule { radius: *radius, length: *length },
                    UrdfShape::Mesh { filename, scale } => match resolve_mesh(filename, mesh_roots) {
                        Some(path) => Geometry::Mesh { path, scale: *scale },
                        None => {
                            missing.push(filename.clone());
                            continue;
                        }
                    },
                };
                check_size(&link.name, &geometry)?;
                let point = robot.link_point(&link.name, visual.origin.xyz)?;
                let name = match &visual.name {
                    Some(n) => format!("{} {n}", link.name),
                    None => format!("{} visual {}", link.name, k + 1),
                };
                let color = match visual.rgba {
                    Some([r, g, b, _]) => Color(r as f32, g as f32, b as f32),
                    None => Color::PALETTE[count % Color::PALETTE.len()],
                };
                let opacity = visual.rgba.map_or(1.0, |c| c[3] as f32);
                let mut shape = Shape::new(name, &point, &frame, geometry).color(color).opacity(opacity);
                shape.rotation = visual.origin.rotation();
                scene.add(shape);
                count += 1;
                if let Some(body) = &owner
                    && !drawn_bodies.contains(body)
                {
                    drawn_bodies.push(body.clone());
                }
            }
        }
        for body in &drawn_bodies {
            scene.hide_defaults_of(body);
        }
        Ok(RobotScene { scene, missing_meshes: missing })
    }
}

fn check_size(link: &str, g: &Geometry) -> Result<(), Error> {
    let sizes: Vec<f64> = match g {
        Geometry::Box { size } => size.to_vec(),
        Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => vec![*radius, *length],
        Geometry::Sphere { radius } => vec![*radius],
        Geometry::Ellipsoid { semi_axes } => semi_axes.to_vec(),
        Geometry::Mesh { scale, .. } => scale.to_vec(),
    };
    if sizes.iter().all(|s| s.is_finite() && *s > 0.0) {
        Ok(())
    } else {
        Err(Error::Scene { problem: format!("a visual of link `{link}` has a size that is not positive: {sizes:?}") })
    }
}
