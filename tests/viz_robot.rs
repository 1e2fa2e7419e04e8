//! A URDF robot drawn as its file draws it: visuals become shapes in their links' frames, at the
//! places the file gives (checked by hand at zero coordinates), in the file's colours; mesh names
//! are found under the given directories, and those not found are reported, not dropped quietly.
#![cfg(feature = "viz")]

use std::path::Path;
use symdyn::symbolic::Bindings;
use symdyn::urdf::{self, Options};
use symdyn::viz::{Color, Geometry, Scene, resolve_mesh};

fn data() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data"))
}

#[test]
fn the_arms_visuals_are_placed_as_the_file_places_them() {
    let robot = urdf::read(data().join("arm.urdf")).unwrap().robot(&Options::default()).unwrap();
    let model = robot.model().unwrap();
    // Without a search directory the tool's mesh is missing, and said to be.
    let bare = Scene::from_robot(&robot, &model, &[]).unwrap();
    assert_eq!(bare.missing_meshes, ["package://test_arm/meshes/tool.stl"]);
    assert_eq!(bare.scene.shapes().len(), 3);
    let drawn = Scene::from_robot(&robot, &model, &[data()]).unwrap();
    assert!(drawn.missing_meshes.is_empty());
    let shapes = drawn.scene.shapes();
    assert_eq!(shapes.len(), 4);

    let at_zero = {
        let mut b = Bindings::new();
        for q in model.coordinate_symbols() {
            b.set(q, 0.0);
        }
        b
    };
    let origin = robot.system.origin().clone();
    let n = robot.system.newtonian().clone();
    let position = |name: &str| {
        let s = shapes.iter().find(|s| s.name.starts_with(name)).unwrap_or_else(|| panic!("no shape of {name}"));
        let r = s.point.pos_from(&origin).unwrap();
        [n.x(), n.y(), n.z()].map(|e| r.dot(&e).unwrap().eval(&at_zero).unwrap())
    };
    // The base's cylinder at the base's origin, in the file's steel.
    let base = shapes.iter().find(|s| s.name.starts_with("base_link")).unwrap();
    assert_eq!(base.geometry, Geometry::Cylinder { radius: 0.08, length: 0.1 });
    assert_eq!(base.color, Color(0.6, 0.6, 0.65));
    assert!(position("base_link").iter().all(|v| v.abs() < 1e-15));
    // The shoulder's box: the joint at (0, 0, 0.1) turned 0.4 about z, then (0, 0, 0.07) in it.
    let p = position("shoulder");
    assert!((p[0]).abs() < 1e-15 && p[1].abs() < 1e-15 && (p[2] - 0.17).abs() < 1e-15, "{p:?}");
    // The mesh, scaled from millimetres.
    let tool = shapes.iter().find(|s| s.name.starts_with("tool")).unwrap();
    assert!(matches!(&tool.geometry, Geometry::Mesh { scale, .. } if *scale == [0.001; 3]));
}

#[test]
fn mesh_names_resolve_under_the_roots() {
    let stl = data().join("test_arm/meshes/tool.stl");
    assert_eq!(resolve_mesh("package://test_arm/meshes/tool.stl", &[data()]), Some(stl.clone()));
    // A root may be the package itself.
    assert_eq!(resolve_mesh("package://test_arm/meshes/tool.stl", &[&data().join("test_arm")]), Some(stl.clone()));
    assert_eq!(resolve_mesh("test_arm/meshes/tool.stl", &[data()]), Some(stl.clone()));
    assert_eq!(resolve_mesh(&format!("file://{}", stl.display()), &[]), Some(stl.clone()));
    assert_eq!(resolve_mesh(&stl.display().to_string(), &[]), Some(stl));
    assert_eq!(resolve_mesh("package://test_arm/meshes/none.stl", &[data()]), None);
}

#[test]
fn a_visual_of_no_size_is_refused_by_name() {
    // The parser refuses such a file; a description edited after reading is checked again here.
    let mut robot = urdf::parse(
        r#"<robot name="r"><link name="base"/>
           <link name="arm"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
             <visual><geometry><sphere radius="0.1"/></geometry></visual></link>
           <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint></robot>"#,
    )
    .unwrap()
    .robot(&Options::default())
    .unwrap();
    robot.urdf.links[1].visuals[0].shape = urdf::Shape::Sphere { radius: -1.0 };
    let model = robot.model().unwrap();
    assert!(matches!(
        Scene::from_robot(&robot, &model, &[]),
        Err(symdyn::Error::Scene { problem }) if problem.contains("arm")
    ));
}
