//! Reading URDF: what a file says is kept (shapes, limits, dynamics), malformed files are refused with
//! the element named, a URDF gives the same equations as the mechanism built by hand through
//! `symdyn::system`, constants on request give the same numbers as decimals, mimic joints hold, and
//! poses and Jacobians are those of the mechanism.

use symdyn::Error;
use symdyn::dynamics::kane;
use symdyn::kinematics::Mat3;
use symdyn::numeric::{Outputs, StateDerivative};
use symdyn::symbolic::Expr;
use symdyn::system::{Inertia, Joint, JointFrame, System, xyz};
use symdyn::urdf::{self, Base, Numbers, Options, Shape};

fn file(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The problem and element of a URDF error, or a description of what came instead.
fn urdf_error(r: Result<impl std::fmt::Debug, Error>) -> (String, String) {
    match r {
        Err(Error::Urdf { element, problem, .. }) => (element, problem),
        other => (format!("not a URDF error: {other:?}"), String::new()),
    }
}

const PENDULUM: &str = r#"<robot name="p">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 -0.5"/><mass value="2"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="hinge" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/></joint>
</robot>"#;

#[test]
fn what_the_file_says_is_kept() {
    let u = urdf::read(file("arm.urdf")).unwrap();
    assert_eq!(u.name, "test_arm");
    assert_eq!(u.links.len(), 7);
    assert_eq!(u.joints.len(), 6);
    let base = &u.links[0];
    assert_eq!(base.visuals[0].shape, Shape::Cylinder { radius: 0.08, length: 0.1 });
    assert_eq!(base.visuals[0].rgba, Some([0.6, 0.6, 0.65, 1.0]), "a named material's colour");
    let tool = u.links.iter().find(|l| l.name == "tool").unwrap();
    assert_eq!(
        tool.visuals[0].shape,
        Shape::Mesh { filename: "package://test_arm/meshes/tool.stl".into(), scale: [0.001; 3] }
    );
    let upper = u.links.iter().find(|l| l.name == "upper_arm").unwrap();
    assert_eq!(upper.collisions[0].shape, Shape::Capsule { radius: 0.04, length: 0.3 });
    let yaw = &u.joints[0];
    assert_eq!(yaw.limit.unwrap().upper, 3.0);
    assert_eq!(yaw.limit.unwrap().effort, 150.0);
    assert_eq!(yaw.dynamics.unwrap().damping, 0.5);
    assert_eq!(yaw.dynamics.unwrap().friction, 0.1);
    // Only the moving joints remain, named as in the file; the fixed tool is merged into the wrist.
    let robot = u.robot(&Options::default()).unwrap();
    let names: Vec<&str> = robot.joints.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["base_yaw", "shoulder_pitch", "extend", "wrist_roll"]);
    assert_eq!(robot.bodies.len(), 4);
    assert!(robot.joint("tool_mount").is_err());
    let torques: Vec<&str> = robot.torques.iter().map(|t| t.name()).collect();
    assert_eq!(torques, ["tau_base_yaw", "tau_shoulder_pitch", "tau_extend", "tau_wrist_roll"]);
}

#[test]
fn malformed_files_name_the_element() {
    let robot = |body: &str| urdf::parse(&format!("<robot name=\"r\">{body}</robot>"));
    let link = |name: &str| {
        format!(
            "<link name=\"{name}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
        )
    };
    let joint = |name: &str, p: &str, c: &str| {
        format!("<joint name=\"{name}\" type=\"revolute\"><parent link=\"{p}\"/><child link=\"{c}\"/></joint>")
    };
    let two = format!("{}{}", link("a"), link("b"));
    // A joint to a link that is not there.
    let (e, p) =
        urdf_error(robot(&format!("{two}{}", joint("j", "a", "nope"))).and_then(|u| u.robot(&Options::default())));
    assert_eq!(e, "joint `j`");
    assert!(p.contains("child link `nope`"), "{p}");
    let (e, p) =
        urdf_error(robot(&format!("{two}{}", joint("j", "ghost", "b"))).and_then(|u| u.robot(&Options::default())));
    assert_eq!(e, "joint `j`");
    assert!(p.contains("parent link `ghost`"), "{p}");
    // A cycle.
    let cycle = format!("{}{}{}{}", link("a"), link("b"), joint("ab", "a", "b"), joint("ba", "b", "a"));
    let (e, p) = urdf_error(robot(&cycle).and_then(|u| u.robot(&Options::default())));
    assert!(e.starts_with("joint `"), "{e}");
    assert!(p.contains("cycle"), "{p}");
    // Two links each the child of one joint.
    let twice = format!("{}{}{}{}{}", link("a"), link("b"), link("c"), joint("ab", "a", "b"), joint("cb", "c", "b"));
    let (e, p) = urdf_error(robot(&twice).and_then(|u| u.robot(&Options::default())));
    assert_eq!(e, "joint `cb`");
    assert!(p.contains("already the child of joint `ab`"), "{p}");
    // Two trees.
    let (e, p) = urdf_error(robot(&two).and_then(|u| u.robot(&Options::default())));
    assert!(e.starts_with("link `"), "{e}");
    assert!(p.contains("not connected"), "{p}");
    // A missing mass, a negative mass, an inertia that is not positive semidefinite.
    let (e, p) = urdf_error(robot(
        "<link name=\"a\"><inertial><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>",
    ));
    assert_eq!((e.as_str(), p.as_str()), ("link `a`", "<inertial> has no <mass>"));
    let (e, p) = urdf_error(robot(
        "<link name=\"a\"><inertial><mass value=\"-2\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>",
    ));
    assert_eq!(e, "link `a`");
    assert!(p.contains("negative mass"), "{p}");
    let (e, p) = urdf_error(robot(
        "<link name=\"a\"><inertial><mass value=\"2\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"3\" ixz=\"0\" iyz=\"0\"/></inertial></link>",
    ));
    assert_eq!(e, "link `a`");
    assert!(p.contains("not positive semidefinite"), "{p}");
    // A number that is not one, an inertia entry missing, an unknown joint type, a zero axis.
    let (e, p) = urdf_error(robot("<link name=\"a\"><inertial><mass value=\"two\"/></inertial></link>"));
    assert_eq!(e, "link `a`");
    assert!(p.contains("`two`, not a finite number"), "{p}");
    let (_, p) = urdf_error(robot(
        "<link name=\"a\"><inertial><mass value=\"2\"/><inertia ixx=\"1\" iyy=\"1\"/></inertial></link>",
    ));
    assert!(p.contains("no `izz`"), "{p}");
    let (e, p) = urdf_error(robot(&format!(
        "{two}<joint name=\"j\" type=\"ball\"><parent link=\"a\"/><child link=\"b\"/></joint>"
    )));
    assert_eq!((e.as_str(), p.as_str()), ("joint `j`", "has an unknown type `ball`"));
    let (e, p) = urdf_error(robot(&format!(
        "{two}<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 0\"/></joint>"
    )));
    assert_eq!((e.as_str(), p.as_str()), ("joint `j`", "has a zero axis"));
    // Names twice, a joint without a parent, a document that is not a robot or not XML.
    let (e, p) = urdf_error(robot(&format!("{}{}", link("a"), link("a"))));
    assert_eq!((e.as_str(), p.as_str()), ("link `a`", "is defined twice"));
    let (e, p) = urdf_error(robot(&format!("{two}<joint name=\"j\" type=\"fixed\"><child link=\"b\"/></joint>")));
    assert_eq!((e.as_str(), p.as_str()), ("joint `j`", "has no <parent>"));
    let (_, p) = urdf_error(urdf::parse("<model name=\"m\"/>"));
    assert!(p.contains("a URDF's root is <robot>"), "{p}");
    let (e, p) = urdf_error(urdf::parse("<robot name=\"r\"><link name=\"a\"></robot>"));
    assert_eq!(e, "the document");
    assert!(p.contains("not well-formed XML"), "{p}");
    // The line is reported.
    match urdf::parse("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"a\"/>\n</robot>") {
        Err(Error::Urdf { line, .. }) => assert_eq!(line, 3),
        other => panic!("{other:?}"),
    }
    // A mimic of a joint that is not there.
    let mimic = format!(
        "{}{}{}{}<joint name=\"m\" type=\"revolute\"><parent link=\"a\"/><child link=\"c\"/><mimic joint=\"nope\"/></joint>",
        link("a"),
        link("b"),
        link("c"),
        joint("ab", "a", "b")
    );
    let (e, p) = urdf_error(robot(&mimic).and_then(|u| u.robot(&Options::default())));
    assert_eq!(e, "joint `m`");
    assert!(p.contains("mimics `nope`"), "{p}");
    // A file that is not there.
    assert!(matches!(urdf::read("/no/such/file.urdf"), Err(Error::Io { .. })));
}

/// The pendulum of `PENDULUM`, built by hand: the same x' at every state.
#[test]
fn a_urdf_gives_the_mechanism_built_by_hand() {
    let robot = urdf::parse(PENDULUM).unwrap().robot(&Options::default()).unwrap();
    let from_file = StateDerivative::new(&kane(&robot.model().unwrap()).unwrap()).unwrap();
    let mut sys = System::new();
    let arm = sys.rigid_body("arm", Expr::int(2), Inertia::principal(0.1, 0.1, 0.01)).unwrap();
    let hinge =
        sys.join(Joint::pin("hinge", sys.ground(), arm).axis(xyz(0, 1, 0)).child_point(xyz(0, 0, 0.5))).unwrap();
    let tau = symdyn::symbolic::Symbol::input("tau_hinge");
    sys.add(&symdyn::system::Actuator::new(&tau, hinge)).unwrap();
    sys.gravity(-(sys.newtonian().z() * Expr::float(9.81)));
    sys.inputs(&[tau]);
    let by_hand = StateDerivative::new(&kane(&sys.build().unwrap()).unwrap()).unwrap();
    let p = from_file.layout().bind().finish().unwrap();
    let ph = by_hand.layout().bind().finish().unwrap();
    for (q, u, t) in [(0.3, -0.2, 0.5), (-2.0, 1.5, 0.0), (1.0, 0.0, -3.0)] {
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        from_file.eval(&mut from_file.workspace(), 0.0, &[q, u], &[t], &p, &mut a).unwrap();
        by_hand.eval(&mut by_hand.workspace(), 0.0, &[q, u], &[t], &ph, &mut b).unwrap();
        assert_eq!(a, b);
        // And the hand derivation: (I + m l^2) q'' = -m g l sin q + tau, with I = 0.1, m = 2, l = 0.5.
        let expected = (-2.0 * 9.81 * 0.5 * q.sin() + t) / (0.1 + 2.0 * 0.25);
        assert!((a[1] - expected).abs() < 1e-14, "{} against {expected}", a[1]);
    }
}

/// A joint origin turned by roll, pitch and yaw and an inertial frame turned too, against the same
/// mechanism built by hand with the rotations written out: a quarter turn about x places the joint
/// frame, the inertial frame is a quarter turn about z.
#[test]
fn rotated_origins_and_inertials_are_the_hand_built_ones() {
    let text = r#"<robot name="r">
      <link name="base"/>
      <link name="link"><inertial><origin xyz="0.1 0 0.2" rpy="0 0 1.5707963267948966"/><mass value="3"/>
        <inertia ixx="0.4" iyy="0.1" izz="0.2" ixy="0.05" ixz="0" iyz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="link"/>
        <origin xyz="0 0.3 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/></joint>
    </robot>"#;
    let robot = urdf::parse(text).unwrap().robot(&Options::default().torques(false)).unwrap();
    let from_file = StateDerivative::new(&kane(&robot.model().unwrap()).unwrap()).unwrap();
    // By hand: the inertia turned a quarter about z swaps x and y and flips the product's sign.
    let mut sys = System::new();
    let link =
        sys.rigid_body("link", Expr::int(3), Inertia::new([0.1, 0.4, 0.2, -0.05, 0.0, 0.0].map(Expr::float))).unwrap();
    // The joint frame in the ground: x along n_x, y along n_z, z along -n_y (rows of the DCM).
    let e = |v: f64| Expr::int(v as i64);
    let dcm = Mat3::from_row_slice(&[e(1.0), e(0.0), e(0.0), e(0.0), e(0.0), e(1.0), e(0.0), e(-1.0), e(0.0)]);
    sys.join(
        Joint::pin("j", sys.ground(), link)
            .axis(xyz(0, 0, 1))
            .parent_point(xyz(0, 0.3, 0))
            .parent_frame(JointFrame::Dcm(dcm))
            .child_point(xyz(-0.1, 0, -0.2)),
    )
    .unwrap();
    sys.gravity(-(sys.newtonian().z() * Expr::float(9.81)));
    let by_hand = StateDerivative::new(&kane(&sys.build().unwrap()).unwrap()).unwrap();
    let p = from_file.layout().bind().finish().unwrap();
    let ph = by_hand.layout().bind().finish().unwrap();
    for (q, u) in [(0.3, -0.2), (-2.0, 1.5), (1.0, 0.0)] {
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        from_file.eval(&mut from_file.workspace(), 0.0, &[q, u], &[], &p, &mut a).unwrap();
        by_hand.eval(&mut by_hand.workspace(), 0.0, &[q, u], &[], &ph, &mut b).unwrap();
        assert!((a[1] - b[1]).abs() < 1e-13, "{a:?} against {b:?}");
    }
}

#[test]
fn constants_on_request_give_the_numbers_as_written() {
    let u = urdf::read(file("arm.urdf")).unwrap();
    let numeric = u.robot(&Options::default()).unwrap();
    let symbolic = u.robot(&Options::default().numbers(Numbers::Symbolic)).unwrap();
    assert!(numeric.constants.is_empty());
    let names: Vec<&str> = symbolic.constants.iter().map(|c| c.name()).collect();
    for n in ["m_shoulder", "Ixx_upper_arm", "cx_slider", "x_shoulder_pitch", "damping_base_yaw", "g"] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
    let a = StateDerivative::new(&kane(&numeric.model().unwrap()).unwrap()).unwrap();
    let b = StateDerivative::new(&kane(&symbolic.model().unwrap()).unwrap()).unwrap();
    let pa = a.layout().bind().finish().unwrap();
    let pb = b.layout().parameters_from(&symbolic.values).unwrap();
    let x = [0.3, -0.4, 0.05, 1.1, 0.2, -0.3, 0.1, 0.7];
    let r = [0.5, -1.0, 2.0, 0.1];
    let (mut da, mut db) = ([0.0; 8], [0.0; 8]);
    a.eval(&mut a.workspace(), 0.0, &x, &r, &pa, &mut da).unwrap();
    b.eval(&mut b.workspace(), 0.0, &x, &r, &pb, &mut db).unwrap();
    for (x, y) in da.iter().zip(&db) {
        assert!((x - y).abs() < 1e-10 * (1.0 + y.abs()), "{da:?} against {db:?}");
    }
}

#[test]
fn a_mimic_joint_follows_its_leader() {
    let text = r#"<robot name="gripper">
      <link name="palm"/>
      <link name="left"><inertial><origin xyz="0 0.02 0"/><mass value="0.1"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="right"><inertial><origin xyz="0 -0.02 0"/><mass value="0.1"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="finger_left" type="prismatic"><parent link="palm"/><child link="left"/><axis xyz="0 1 0"/></joint>
      <joint name="finger_right" type="prismatic"><parent link="palm"/><child link="right"/><axis xyz="0 -1 0"/>
        <mimic joint="finger_left" multiplier="1" offset="0"/></joint>
    </robot>"#;
    let robot = urdf::parse(text).unwrap().robot(&Options::default().gravity([0.0; 3])).unwrap();
    assert_eq!(robot.torques.len(), 1, "the mimic joint has no torque of its own");
    let eom = kane(&robot.model().unwrap()).unwrap();
    let rhs = StateDerivative::new(&eom).unwrap();
    let p = rhs.layout().bind().finish().unwrap();
    // Both fingers open together: the torque drives both masses, u' = F / (2 m).
    let x = [0.01, 0.01, 0.0, 0.0];
    let mut dx = [0.0; 4];
    rhs.eval(&mut rhs.workspace(), 0.0, &x, &[1.0], &p, &mut dx).unwrap();
    assert!((dx[2] - 5.0).abs() < 1e-9 && (dx[3] - 5.0).abs() < 1e-9, "{dx:?}");
}

#[test]
fn pose_and_jacobian_are_the_mechanisms() {
    // The pendulum: the arm's origin is at the hinge; a point 0.5 below it on the arm is at
    // (-0.5 sin q, 0, -0.5 cos q) for a rotation q about y, moving at 0.5 u (-cos q, 0, sin q).
    let robot = urdf::parse(PENDULUM).unwrap().robot(&Options::default()).unwrap();
    let eom = kane(&robot.model().unwrap()).unwrap();
    let tip = robot.link_point("arm", [0.0, 0.0, -0.5]).unwrap();
    let frame = robot.link_frame("arm").unwrap();
    let (n, o) = (robot.system.newtonian().clone(), robot.system.origin().clone());
    let pose = Outputs::pose(&eom, &tip, &frame, &o, &n).unwrap();
    let jac = Outputs::jacobian(&eom, &tip, &frame, &n).unwrap();
    let p = pose.layout().bind().finish().unwrap();
    let q: f64 = 0.7;
    let x = [q, 0.0];
    let mut y = [0.0; 12];
    pose.eval(&mut pose.workspace(), 0.0, &x, &[0.0], &p, &[], &mut y).unwrap();
    let (s, c) = q.sin_cos();
    let want = [-0.5 * s, 0.0, -0.5 * c, c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c];
    for (a, b) in y.iter().zip(want) {
        assert!((a - b).abs() < 1e-15, "{y:?} against {want:?}");
    }
    let mut j = [0.0; 6];
    jac.eval(&mut jac.workspace(), 0.0, &x, &[0.0], &p, &[], &mut j).unwrap();
    let want = [0.0, 1.0, 0.0, -0.5 * c, 0.0, 0.5 * s];
    for (a, b) in j.iter().zip(want) {
        assert!((a - b).abs() < 1e-15, "{j:?} against {want:?}");
    }
    assert_eq!(jac.names()[1], "Jwy_u_hinge");
}

#[test]
fn a_floating_base_has_a_free_root_joint() {
    let robot = urdf::read(file("quadruped.urdf")).unwrap().robot(&Options::default().base(Base::Floating)).unwrap();
    assert_eq!(robot.joints[0].0, "root_joint");
    let model = robot.model().unwrap();
    assert_eq!(model.coordinates().len(), 7 + 12);
    assert_eq!(model.speeds().len(), 6 + 12);
    assert_eq!(robot.torques.len(), 12);
}

#[test]
fn outputs_refuse_wrong_arguments_by_name() {
    let robot = urdf::parse(PENDULUM).unwrap().robot(&Options::default()).unwrap();
    let eom = kane(&robot.model().unwrap()).unwrap();
    let id = Outputs::inverse_dynamics(&eom).unwrap();
    let p = id.layout().bind().finish().unwrap();
    let mut out = [0.0];
    let mut ws = id.workspace();
    let e = id.eval(&mut ws, 0.0, &[0.0, 0.0], &[0.0], &p, &[], &mut out).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { what: "speed derivatives", expected: 1, got: 0 }), "{e:?}");
    let e = id.eval(&mut ws, 0.0, &[0.0], &[0.0], &p, &[0.0], &mut out).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { what: "state", .. }), "{e:?}");
    let e = id.eval(&mut ws, 0.0, &[f64::NAN, 0.0], &[0.0], &p, &[0.0], &mut out).unwrap_err();
    assert!(matches!(e, Error::NonFiniteState { .. }), "{e:?}");
    let e = id.eval(&mut ws, 0.0, &[0.0, 0.0], &[0.0], &p, &[f64::INFINITY], &mut out).unwrap_err();
    assert!(matches!(e, Error::NonFiniteValue { what: "speed derivatives", .. }), "{e:?}");
    let other = Outputs::mass_matrix(&eom).unwrap();
    let e = id.eval(&mut other.workspace(), 0.0, &[0.0, 0.0], &[0.0], &p, &[0.0], &mut out).unwrap_err();
    assert!(matches!(e, Error::ForeignWorkspace { .. }), "{e:?}");
    // At rest, inverse dynamics is gravity's torque: zero hanging straight down.
    id.eval(&mut ws, 0.0, &[0.0, 0.0], &[0.0], &p, &[0.0], &mut out).unwrap();
    assert_eq!(out[0], 0.0);
    // An unknown symbol in an output is refused by name.
    let e = Outputs::new(&eom, &[("bad", symdyn::symbolic::Symbol::constant("zeta").expr())]).unwrap_err();
    assert!(matches!(e, Error::UnboundSymbol { ref name } if name == "zeta"), "{e:?}");
}

#[test]
fn limits_on_request_push_a_joint_back_past_its_ends_only() {
    // The pendulum with its hinge limited to [-0.5, 0.5]: past an end, the limit's k d acts on the
    // joint (M = 2 * 0.5^2 + 0.1 = 0.6 about y), inside nothing; on by request only.
    let limited = PENDULUM.replace(
        r#"type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>"#,
        r#"type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.5" effort="10" velocity="1"/>"#,
    );
    let file = urdf::parse(&limited).unwrap();
    let u_dot = |options: &Options, q: f64| {
        let robot = file.robot(options).unwrap();
        let rhs = StateDerivative::new(&kane(&robot.model().unwrap()).unwrap()).unwrap();
        let p = rhs.layout().bind().finish().unwrap();
        let mut dx = [0.0; 2];
        rhs.eval(&mut rhs.workspace(), 0.0, &[q, 0.0], &[0.0], &p, &mut dx).unwrap();
        (dx[1], robot.system.gaps().len())
    };
    let plain = Options::default();
    let with = Options::default().limits(Some((100.0, 0.5)));
    assert_eq!(u_dot(&plain, 0.0).1, 0);
    assert_eq!(u_dot(&with, 0.0).1, 2);
    for (q, push) in [(0.6, -100.0 * 0.1), (-0.7, 100.0 * 0.2), (0.3, 0.0)] {
        let change = u_dot(&with, q).0 - u_dot(&plain, q).0;
        assert!((change - push / 0.6).abs() < 1e-12, "q = {q}: {change} against {}", push / 0.6);
    }
}
