//! Every URDF problem gives the specific `LoadError`, naming the element; no input panics.

mod model_support;

use model_support::LWR;
use otg_servo::model::{Data, DynamicsError, LoadError, Model, aba, crba, mass_matrix_factorize};
use proptest::prelude::*;

/// A two-link robot whose parts the tests replace.
fn robot(links: &str, joints: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="t">{links}{joints}</robot>"#)
}

fn link(name: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>"#
    )
}

fn two_links() -> String {
    link("a") + &link("b")
}

fn load(text: &str) -> Result<Model, LoadError> {
    Model::from_urdf_str(text)
}

#[test]
fn the_template_is_valid() {
    let m = load(&robot(&two_links(), &joint("j", "revolute", "a", "b"))).unwrap();
    assert_eq!(m.nv(), 1);
}

#[test]
fn missing_file() {
    let e = Model::from_urdf("/nonexistent/robot.urdf").unwrap_err();
    assert!(
        matches!(e, LoadError::Io { ref path, .. } if path.ends_with("robot.urdf")),
        "{e}"
    );
}

#[test]
fn malformed_xml() {
    for text in [
        "<robot name=\"x\"><link name=\"a\"></robot>",
        "not xml at all",
        "",
        "<robot",
    ] {
        let e = load(text).unwrap_err();
        assert!(
            matches!(
                e,
                LoadError::Xml { .. } | LoadError::ParserPanic { .. } | LoadError::NoLinks
            ),
            "{text}: {e}"
        );
    }
    assert!(matches!(
        load("<robot name=\"x\"></robot>").unwrap_err(),
        LoadError::NoLinks
    ));
}

#[test]
fn joint_naming_a_missing_link() {
    let e = load(&robot(&two_links(), &joint("j", "revolute", "a", "ghost"))).unwrap_err();
    assert!(
        matches!(e, LoadError::UnknownLink { ref joint, role: "child", ref link } if joint == "j" && link == "ghost"),
        "{e}"
    );
    let e = load(&robot(&two_links(), &joint("j", "revolute", "ghost", "b"))).unwrap_err();
    assert!(
        matches!(e, LoadError::UnknownLink { role: "parent", .. }),
        "{e}"
    );
}

#[test]
fn unknown_frame_and_joint() {
    let m = Model::from_urdf(LWR).unwrap();
    assert!(
        matches!(m.frame_id("no_such_frame"), Err(LoadError::UnknownFrame { ref name }) if name == "no_such_frame")
    );
    assert!(matches!(
        m.joint_index("no_such_joint"),
        Err(LoadError::UnknownJoint { .. })
    ));
    // A fixed joint is a frame, not a coordinate.
    assert!(m.frame_id("lwr_flange_joint").is_ok());
    assert!(matches!(
        m.joint_index("lwr_flange_joint"),
        Err(LoadError::UnknownJoint { .. })
    ));
    assert_eq!(m.joint_index("lwr_e1").unwrap(), 2);
}

#[test]
fn loops() {
    // A link with two parents.
    let links = two_links() + &link("c");
    let joints = joint("j1", "revolute", "a", "b")
        + &joint("j2", "revolute", "b", "c")
        + &joint("j3", "fixed", "a", "c");
    let e = load(&robot(&links, &joints)).unwrap_err();
    assert!(
        matches!(e, LoadError::Loop { ref link, .. } if link == "c"),
        "{e}"
    );
    // A cycle with no root at all.
    let joints = joint("j1", "revolute", "a", "b") + &joint("j2", "revolute", "b", "a");
    let e = load(&robot(&two_links(), &joints)).unwrap_err();
    assert!(matches!(e, LoadError::Loop { .. }), "{e}");
    // A cycle detached from the root.
    let links = two_links() + &link("c") + &link("d");
    let joints = joint("j1", "revolute", "a", "b")
        + &joint("j2", "revolute", "c", "d")
        + &joint("j3", "revolute", "d", "c");
    let e = load(&robot(&links, &joints)).unwrap_err();
    assert!(matches!(e, LoadError::Loop { .. }), "{e}");
    // A joint from a link to itself.
    let e = load(&robot(&two_links(), &joint("j", "revolute", "a", "a"))).unwrap_err();
    assert!(matches!(e, LoadError::Loop { .. }), "{e}");
}

#[test]
fn two_roots() {
    let links = two_links() + &link("c");
    let e = load(&robot(&links, &joint("j", "revolute", "a", "b"))).unwrap_err();
    assert!(
        matches!(e, LoadError::MultipleRoots { ref first, ref second } if first == "a" && second == "c"),
        "{e}"
    );
}

#[test]
fn unsupported_joint_types() {
    for kind in ["floating", "planar", "spherical"] {
        let e = load(&robot(&two_links(), &joint("j", kind, "a", "b"))).unwrap_err();
        assert!(
            matches!(e, LoadError::UnsupportedJoint { ref joint, kind: ref k } if joint == "j" && k == kind),
            "{e}"
        );
    }
    // An unknown type string is a parse error.
    assert!(load(&robot(&two_links(), &joint("j", "screw", "a", "b"))).is_err());
}

#[test]
fn continuous_and_prismatic_joints_load() {
    let m = load(&robot(&two_links(), &joint("j", "continuous", "a", "b"))).unwrap();
    assert!(m.joint_limits()[0].upper.is_infinite());
    let m = load(&robot(&two_links(), &joint("j", "prismatic", "a", "b"))).unwrap();
    assert_eq!(
        m.bodies()[0].joint.kind,
        otg_servo::model::JointKind::Prismatic
    );
}

fn with_inertial(mass: &str, inertia: &str) -> String {
    let b = format!(
        r#"<link name="b"><inertial><mass value="{mass}"/><inertia {inertia}/></inertial></link>"#
    );
    robot(&(link("a") + &b), &joint("j", "revolute", "a", "b"))
}

const GOOD_I: &str = r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01""#;

#[test]
fn non_positive_mass() {
    for mass in ["-1", "0"] {
        let e = load(&with_inertial(mass, GOOD_I)).unwrap_err();
        assert!(
            matches!(e, LoadError::InvalidMass { ref link, .. } if link == "b"),
            "mass {mass}: {e}"
        );
    }
    let e = load(&with_inertial("NaN", GOOD_I)).unwrap_err();
    assert!(matches!(e, LoadError::InvalidMass { .. }), "{e}");
    // Mass 0 with zero inertia is a massless link (like no <inertial>).
    let zero_i = r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#;
    let m = load(&with_inertial("0", zero_i)).unwrap();
    assert!(m.links()[1].inertial.is_none());
}

#[test]
fn non_positive_definite_inertia() {
    for inertia in [
        r#"ixx="0.01" ixy="0" ixz="0" iyy="-0.01" iyz="0" izz="0.01""#,
        r#"ixx="0.01" ixy="0.02" ixz="0" iyy="0.01" iyz="0" izz="0.01""#,
        r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#,
    ] {
        let e = load(&with_inertial("1", inertia)).unwrap_err();
        assert!(
            matches!(e, LoadError::InvalidInertia { ref link, .. } if link == "b"),
            "{inertia}: {e}"
        );
    }
    let e = load(&with_inertial(
        "1",
        r#"ixx="inf" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01""#,
    ))
    .unwrap_err();
    assert!(matches!(e, LoadError::NonFinite { .. }), "{e}");
}

#[test]
fn bad_axis_limits_origin_and_geometry() {
    let j = joint("j", "revolute", "a", "b")
        .replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
    assert!(matches!(
        load(&robot(&two_links(), &j)).unwrap_err(),
        LoadError::InvalidAxis { .. }
    ));
    let j = joint("j", "revolute", "a", "b")
        .replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert!(matches!(
        load(&robot(&two_links(), &j)).unwrap_err(),
        LoadError::InvalidLimits { .. }
    ));
    let j = joint("j", "revolute", "a", "b").replace(r#"velocity="1""#, r#"velocity="-1""#);
    assert!(matches!(
        load(&robot(&two_links(), &j)).unwrap_err(),
        LoadError::InvalidLimits { .. }
    ));
    let j = joint("j", "revolute", "a", "b")
        .replace(r#"<origin xyz="0 0 0.2"/>"#, r#"<origin xyz="0 nan 0.2"/>"#);
    let e = load(&robot(&two_links(), &j)).unwrap_err();
    assert!(
        matches!(e, LoadError::NonFinite { ref element, .. } if element.contains("`j`")),
        "{e}"
    );
    let b = r#"<link name="b"><collision><geometry><sphere radius="-0.1"/></geometry></collision></link>"#;
    let e = load(&robot(&(link("a") + b), &joint("j", "revolute", "a", "b"))).unwrap_err();
    assert!(
        matches!(e, LoadError::InvalidGeometry { ref link, .. } if link == "b"),
        "{e}"
    );
}

#[test]
fn duplicates() {
    let e = load(&robot(
        &(two_links() + &link("a")),
        &joint("j", "revolute", "a", "b"),
    ))
    .unwrap_err();
    assert!(
        matches!(e, LoadError::DuplicateLink { ref name } if name == "a"),
        "{e}"
    );
    let links = two_links() + &link("c");
    let joints = joint("j", "revolute", "a", "b") + &joint("j", "revolute", "b", "c");
    assert!(matches!(
        load(&robot(&links, &joints)).unwrap_err(),
        LoadError::DuplicateJoint { .. }
    ));
}

#[test]
fn armature_is_validated() {
    let mut m = Model::from_urdf(LWR).unwrap();
    assert!(matches!(
        m.set_armature(&[0.1; 3]),
        Err(LoadError::InvalidParameter { .. })
    ));
    assert!(matches!(
        m.set_armature(&[0.1, 0.1, -0.1, 0.1, 0.1, 0.1, 0.1]),
        Err(LoadError::InvalidParameter { .. })
    ));
    m.set_armature(&[0.1; 7]).unwrap();
    assert_eq!(m.armature(), &[0.1; 7]);
}

#[test]
fn a_massless_moving_body_is_a_dynamics_error_not_a_panic() {
    let text = robot(
        &(link("a") + r#"<link name="b"/>"#),
        &joint("j", "revolute", "a", "b"),
    );
    let m = load(&text).unwrap();
    let mut d = Data::new(&m);
    assert_eq!(
        aba(&m, &mut d, &[0.0], &[0.0], &[1.0]).unwrap_err(),
        DynamicsError::NotPositiveDefinite { joint: 0 }
    );
    crba(&m, &mut d, &[0.0]).unwrap();
    assert!(mass_matrix_factorize(&m, &mut d).is_err());
    // Armature makes it well-posed.
    let mut m = m;
    m.set_armature(&[0.5]).unwrap();
    let mut d = Data::new(&m);
    assert_eq!(aba(&m, &mut d, &[0.0], &[0.0], &[1.0]).unwrap()[0], 2.0);
}

fn fuzz_cases() -> u32 {
    model_support::cases("MODEL_FUZZ", 128) as u32
}

proptest! {
    #![proptest_config(ProptestConfig { cases: fuzz_cases(), ..ProptestConfig::default() })]

    /// Mutated LWR URDFs (deleted, replaced or inserted characters) load or fail with an error,
    /// never panic; a model that loads runs its algorithms without panicking.
    #[test]
    fn mutated_urdf_never_panics(edits in proptest::collection::vec((0usize..100_000, 0u8..3, proptest::sample::select(vec!['<', '>', '/', '"', '=', ' ', '-', '0', '1', 'e', 'a', 'x'])), 1..6)) {
        let mut text: Vec<char> = std::fs::read_to_string(LWR).unwrap().chars().collect();
        for (pos, op, ch) in edits {
            let p = pos % text.len();
            match op {
                0 => { text.remove(p); }
                1 => text[p] = ch,
                _ => text.insert(p, ch),
            }
        }
        let text: String = text.into_iter().collect();
        if let Ok(model) = Model::from_urdf_str(&text) {
            let mut d = Data::new(&model);
            let z = vec![0.0; model.nv()];
            let _ = aba(&model, &mut d, &z, &z, &z);
            let _ = crba(&model, &mut d, &z);
        }
    }
}

#[test]
fn collision_primitives_are_parsed_with_their_origins() {
    let b = r#"<link name="b">
        <collision name="c1"><origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/><geometry><capsule radius="0.05" length="0.2"/></geometry></collision>
        <collision><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
        <collision><geometry><mesh filename="package://x/y.stl" scale="2 2 2"/></geometry></collision>
    </link>"#;
    let m = load(&robot(&(link("a") + b), &joint("j", "revolute", "a", "b"))).unwrap();
    let c = &m.links()[1].collisions;
    assert_eq!(c.len(), 3);
    assert_eq!(c[0].name.as_deref(), Some("c1"));
    assert_eq!(
        c[0].geometry,
        otg_servo::model::Geometry::Capsule {
            radius: 0.05,
            length: 0.2
        }
    );
    assert!((c[0].origin.translation.z - 0.1).abs() < 1e-15);
    assert!(
        (c[0].origin.rotation[(1, 0)] - 1.0).abs() < 1e-12,
        "rpy applied"
    );
    assert!(matches!(c[1].geometry, otg_servo::model::Geometry::Box { size } if size.z == 0.3));
    assert!(
        matches!(c[2].geometry, otg_servo::model::Geometry::Mesh { ref filename, .. } if filename.ends_with("y.stl"))
    );
}
