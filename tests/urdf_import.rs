//! The URDF importer on the six real files of `tests/data/urdf/` (each as its README row says), on
//! one small file per quirk in `tests/data/urdf/quirks/`, and through object files with `urdf:`.

use std::path::{Path, PathBuf};

use pamkit::describe::urdf::{import_file, import_str, ImportOptions, UrdfError, UrdfObject};
use pamkit::describe::{Contact, Leg, ObjectDesc};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf").join(rel)
}

fn import(rel: &str) -> Result<UrdfObject, UrdfError> {
    import_file(&data(rel), &ImportOptions::default())
}

fn ok(rel: &str) -> UrdfObject {
    import(rel).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn err(rel: &str) -> (UrdfError, String) {
    match import(rel) {
        Ok(o) => panic!("{rel} imported, expected an error: {o:?}"),
        Err(e) => {
            let m = e.to_string();
            assert!(
                m.contains(&data(rel).display().to_string()),
                "the message names the file: {m}"
            );
            (e, m)
        }
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// The leg nearest `at`, checked to be within `tol`.
fn leg_at(o: &UrdfObject, at: [f64; 2], tol: f64) -> &Leg {
    let l = o
        .legs
        .iter()
        .min_by(|a, b| dist(a.at, at).total_cmp(&dist(b.at, at)))
        .expect("some leg");
    assert!(dist(l.at, at) <= tol, "no leg near {at:?}: {:?}", o.legs);
    l
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn extent(o: &UrdfObject) -> [f64; 2] {
    let (lo, hi) = o.footprint.bounds();
    [hi[0] - lo[0], hi[1] - lo[1]]
}

// ---- the six shared files ----

#[test]
fn bullet3_table_square_has_four_box_legs() {
    let o = ok("bullet3_table_square/table_square.urdf");
    assert_eq!(o.name, "urdf_table");
    assert_eq!(o.legs.len(), 4, "{:?}", o.legs);
    for at in [[0.25, 0.25], [0.25, -0.25], [-0.25, 0.25], [-0.25, -0.25]] {
        let l = leg_at(&o, at, 1e-9);
        assert!(close(l.diameter, 0.05, 1e-9), "{l:?}");
        assert_eq!(l.contact, Contact::Foot);
        assert!(l.wheel.is_none());
    }
    let [x, y] = extent(&o);
    assert!(close(x, 0.55, 0.002) && close(y, 0.55, 0.002), "footprint {x} x {y}");
    assert!(o.footprint.is_convex() && o.footprint.signed_area() > 0.0);
    assert_eq!(o.mass, None, "mass 0 means unknown");
    assert_eq!(o.inertia, None);
    assert!(close(o.height.unwrap(), 0.64, 1e-9), "{:?}", o.height);
    assert!(dist(o.reference, [0.0, 0.0]) < 1e-12, "{:?}", o.reference);
}

#[test]
fn bullet3_table_legs_are_meshes() {
    let (e, m) = err("bullet3_table/table.urdf");
    match &e {
        UrdfError::NoContact { object, mesh_links, .. } => {
            assert_eq!(object, "table.urdf");
            assert_eq!(mesh_links, &["baseLink".to_string()]);
        }
        other => panic!("{other:?}"),
    }
    assert!(m.contains("`baseLink`") && m.contains("legs must be primitives"), "{m}");
    assert!(m.contains("YAML overlay"), "{m}");
    assert!(!m.contains("too large"), "the table top is not on the floor: {m}");
}

#[test]
fn cob_ikea_xacro_asks_for_expansion() {
    let (e, m) = err("cob_table_ikea_bjursta/table_ikea_bjursta.urdf.xacro");
    assert!(matches!(e, UrdfError::Xacro { line: Some(2), .. }), "{e:?}");
    assert!(m.contains("xacro source: expand it with xacro first"), "{m}");
    assert!(!m.contains("Wrong vector element count"), "not a parser message: {m}");
}

#[test]
fn cob_bedside_is_mesh_only_with_mass() {
    let (e, m) = err("cob_table_bedside/table_bedside.urdf");
    let UrdfError::NoContact {
        object,
        mesh_links,
        partial,
        ..
    } = &e
    else {
        panic!("{e:?}")
    };
    assert_eq!(object, "my_object");
    assert_eq!(mesh_links, &["base_link".to_string()]);
    assert_eq!(partial.mass, Some(6.5));
    assert_eq!(partial.inertia, None, "all-zero inertia is unknown");
    assert!(
        m.contains("object `my_object`") && m.contains("legs must be primitives"),
        "{m}"
    );
}

#[test]
fn hospital_bed_names_joint_and_velocity() {
    let (e, m) = err("assistivegym_hospital_bed/hospital_bed.urdf");
    match &e {
        UrdfError::Parse {
            element,
            attribute,
            line,
            ..
        } => {
            assert_eq!(element.as_deref(), Some("joint `j_weld2` > <limit>"));
            assert_eq!(attribute.as_deref(), Some("velocity"));
            assert_eq!(*line, Some(89));
        }
        other => panic!("{other:?}"),
    }
    assert!(
        m.contains("j_weld2") && m.contains("velocity") && m.contains("line 89"),
        "{m}"
    );
}

#[test]
fn nightstand_names_rgba() {
    let (e, m) = err("assistivegym_nightstand/nightstand.urdf");
    match &e {
        UrdfError::Parse { attribute, line, .. } => {
            assert_eq!(attribute.as_deref(), Some("rgba"));
            assert_eq!(*line, Some(5));
        }
        other => panic!("{other:?}"),
    }
    assert!(
        m.contains("rgba") && m.contains("material `gray`") && m.contains("commas"),
        "{m}"
    );
}

// ---- quirks ----

#[test]
fn legs_stopping_above_the_floor_still_count() {
    let o = ok("quirks/legs_above_floor.urdf");
    assert_eq!(o.legs.len(), 4, "the shelf 6 cm up is no leg: {:?}", o.legs);
    for at in [[0.35, 0.25], [-0.35, 0.25], [-0.35, -0.25], [0.35, -0.25]] {
        let l = leg_at(&o, at, 1e-6);
        assert!(close(l.diameter, 0.04, 1e-3), "{l:?}");
    }
    let names: Vec<_> = o.legs.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["leg_a", "leg_b", "leg_c", "leg_d"]);
    assert!(close(o.height.unwrap(), 0.74, 1e-9));
    // a tighter tolerance drops the legs that stop 1 and 2 cm short
    let strict = import_file(
        &data("quirks/legs_above_floor.urdf"),
        &ImportOptions { floor_tolerance: 0.005 },
    )
    .unwrap();
    assert_eq!(strict.legs.len(), 2, "{:?}", strict.legs);
}

#[test]
fn mattress_on_the_floor_is_not_a_leg() {
    let o = ok("quirks/mattress.urdf");
    assert_eq!(o.legs.len(), 4, "{:?}", o.legs);
    assert!(o.legs.iter().all(|l| l.name.starts_with("foot_")));
    for at in [[0.9, 0.4], [0.9, -0.4], [-0.9, 0.4], [-0.9, -0.4]] {
        assert!(close(leg_at(&o, at, 1e-9).diameter, 0.06, 1e-9));
    }
    assert_eq!(o.mass, Some(20.0));
    assert!(close(o.inertia.unwrap(), 7.0, 1e-9));
    let (e, m) = err("quirks/mattress_only.urdf");
    assert!(
        matches!(&e, UrdfError::NoContact { large, mesh_links, .. } if large.len() == 1 && mesh_links.is_empty()),
        "{e:?}"
    );
    assert!(m.contains("`mattress`") && m.contains("0.25 m"), "{m}");
}

#[test]
fn casters_and_wheels_on_fixed_joints() {
    let o = ok("quirks/fixed_casters.urdf");
    assert_eq!(o.legs.len(), 4, "{:?}", o.legs);
    // the centre of the legs is the plate's centre: no shift
    assert!(dist(o.reference, [0.0, 0.0]) < 1e-12);
    for y in [0.15, -0.15] {
        let ball = leg_at(&o, [0.25, y], 1e-9);
        assert_eq!(ball.contact, Contact::Caster);
        assert!(close(ball.wheel.as_ref().unwrap().diameter, 0.05, 1e-12));
        let wheel = leg_at(&o, [-0.25, y], 1e-9);
        assert_eq!(wheel.contact, Contact::Wheel, "{wheel:?}");
        let w = wheel.wheel.as_ref().unwrap();
        assert!(close(w.diameter, 0.08, 1e-12) && close(w.axis_deg, 0.0, 1e-9), "{w:?}");
        assert!(close(wheel.diameter, 0.03, 1e-3), "tyre width: {wheel:?}");
    }
    assert_eq!(o.mass, Some(8.0));
    assert!(close(o.inertia.unwrap(), 0.35, 1e-12));
}

#[test]
fn tilted_and_unnormalised_wheel_axes() {
    let o = ok("quirks/tilted_axes.urdf");
    assert_eq!(o.legs.len(), 3, "{:?}", o.legs);
    let r = o.reference;
    assert!(close(r[0], 0.4 / 3.0, 1e-12) && close(r[1], 0.0, 1e-12), "{r:?}");
    let at = |x: f64, y: f64| [x - r[0], y - r[1]];
    let left = leg_at(&o, at(0.0, 0.2), 1e-9);
    assert_eq!((left.name.as_str(), left.contact), ("left_wheel", Contact::Wheel));
    let lw = left.wheel.as_ref().unwrap();
    assert!(
        close(lw.axis_deg, 0.0, 1e-9) && close(lw.diameter, 0.1, 1e-12),
        "{lw:?}"
    );
    let right = leg_at(&o, at(0.0, -0.2), 1e-9);
    let expected = -(0.3f64).atan().to_degrees();
    assert!(
        close(right.wheel.as_ref().unwrap().axis_deg, expected, 1e-9),
        "{right:?}"
    );
    let caster = leg_at(&o, at(0.4, 0.0), 1e-9);
    assert_eq!((caster.name.as_str(), caster.contact), ("swivel", Contact::Caster));
    assert!(
        close(caster.diameter, 0.03, 1e-9),
        "the swivel stem's width: {caster:?}"
    );
    let cw = caster.wheel.as_ref().unwrap();
    assert!(
        close(cw.diameter, 0.06, 1e-12) && close(cw.axis_deg, 90.0, 1e-9),
        "{cw:?}"
    );
}

#[test]
fn zero_axis_on_fixed_joints_is_fine() {
    let o = ok("quirks/zero_axis_fixed.urdf");
    assert_eq!(o.legs.len(), 3);
    assert!(dist(o.reference, [0.0, 0.0]) < 1e-12);
    assert!(close(leg_at(&o, [0.15, 0.0], 1e-9).diameter, 0.03, 1e-3));
    // on a continuous joint a zero axis is an error naming the joint
    let (e, m) = err("quirks/zero_axis_continuous.urdf");
    assert!(matches!(e, UrdfError::Invalid { .. }), "{e:?}");
    assert!(m.contains("joint `wheel_joint` > <axis>"), "{m}");
}

#[test]
fn several_root_links_are_named() {
    let (e, m) = err("quirks/several_roots.urdf");
    assert!(
        matches!(&e, UrdfError::SeveralRoots { roots, .. } if roots == &["table_top", "pedestal"]),
        "{e:?}"
    );
    assert!(m.contains("`table_top`, `pedestal`"), "{m}");
}

#[test]
fn zero_links_is_an_error() {
    let (e, m) = err("quirks/zero_links.urdf");
    assert!(
        matches!(&e, UrdfError::NoLinks { robot, .. } if robot == "nothing"),
        "{e:?}"
    );
    assert!(m.contains("no <link>"), "{m}");
}

#[test]
fn joint_to_a_missing_link_is_named() {
    let (e, m) = err("quirks/missing_link.urdf");
    assert!(
        matches!(&e, UrdfError::MissingLink { joint, link, role, line: Some(5), .. }
            if joint == "leg_joint" && link == "leg_one" && role == "child"),
        "{e:?}"
    );
    assert!(m.contains("leg_joint") && m.contains("leg_one"), "{m}");
}

#[test]
fn missing_inertial_means_unknown_mass() {
    let o = ok("quirks/no_inertial.urdf");
    assert_eq!(o.legs.len(), 4);
    assert_eq!((o.mass, o.inertia), (None, None));
    let [x, y] = extent(&o);
    assert!(close(x, 0.39, 0.002) && close(y, 0.39, 0.002), "{x} x {y}");
}

#[test]
fn zero_inertia_keeps_the_mass() {
    let o = ok("quirks/zero_inertia.urdf");
    assert_eq!(o.mass, Some(4.5));
    assert_eq!(o.inertia, None);
}

#[test]
fn walker_urdf_imports_with_wheels_and_shift() {
    let o = ok("quirks/walker.urdf");
    assert_eq!(o.name, "walker");
    assert_eq!(o.legs.len(), 4, "{:?}", o.legs);
    assert!(close(o.reference[0], 0.178, 1e-12) && close(o.reference[1], 0.0, 1e-12));
    for y in [0.273, -0.273] {
        let front = leg_at(&o, [0.178, y], 1e-9);
        assert_eq!(front.contact, Contact::Wheel);
        let w = front.wheel.as_ref().unwrap();
        assert!(close(w.diameter, 0.075, 1e-12) && close(w.axis_deg, 0.0, 1e-9), "{w:?}");
        assert!(close(front.diameter, 0.025, 1e-3), "{front:?}");
        let rear = leg_at(&o, [-0.178, y], 1e-6);
        assert_eq!(rear.contact, Contact::Foot);
        assert!(close(rear.diameter, 0.025, 1e-3), "{rear:?}");
    }
    let names: Vec<_> = o.legs.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["front_left", "front_right", "rear_left", "frame"]);
    let [x, y] = extent(&o);
    assert!(close(x, 0.381, 0.002) && close(y, 0.571, 0.002), "{x} x {y}");
    assert!(close(o.mass.unwrap(), 5.4, 1e-12));
    let expected = 0.5 + 2.0 * (0.0001 + 0.2 * (0.178f64.powi(2) + 0.273f64.powi(2)));
    assert!(
        close(o.inertia.unwrap(), expected, 1e-12),
        "{:?} vs {expected}",
        o.inertia
    );
    assert!(close(o.height.unwrap(), 0.84, 1e-9), "{:?}", o.height);
}

// ---- object files over a URDF ----

#[test]
fn object_yaml_takes_geometry_from_urdf_and_priors_from_yaml() {
    let o = ObjectDesc::from_path(data("quirks/walker.yaml")).unwrap();
    assert_eq!(o.name(), "walker_from_urdf");
    assert_eq!(o.legs.len(), 4);
    assert!(o
        .legs
        .iter()
        .any(|l| l.name == "front_left" && l.contact == Contact::Wheel));
    let mass = o.params.iter().find(|p| p.info.name == "mass").unwrap();
    assert!(mass.from_file);
    assert_eq!(mass.prior.bounds(), (0.5, 20.0));
    let inertia = o.params.iter().find(|p| p.info.name == "inertia").unwrap();
    assert!(!inertia.from_file);
    assert!(close(
        inertia.prior.center(),
        o.urdf.as_ref().unwrap().inertia.unwrap(),
        1e-9
    ));
}

#[test]
fn object_yaml_legs_override_the_urdf() {
    let o = ObjectDesc::from_path(data("quirks/walker_legs.yaml")).unwrap();
    assert_eq!(o.legs.len(), 3);
    assert_eq!(o.legs[0].name, "a");
    assert!(close(o.footprint.area(), 0.24, 1e-12));
    assert_eq!(
        o.urdf.as_ref().unwrap().legs.len(),
        4,
        "the URDF's own legs stay on record"
    );
}

#[test]
fn object_yaml_completes_a_mesh_only_urdf() {
    let o = ObjectDesc::from_path(data("quirks/bedside_overlay.yaml")).unwrap();
    assert_eq!(o.legs.len(), 4);
    assert_eq!(o.urdf.as_ref().unwrap().mass, Some(6.5));
    assert!(close(o.prior("mass").unwrap().center(), 6.5, 1e-9));
    // without legs in the YAML the mesh-only error comes through, naming the URDF
    let text = "name: b\nurdf: ../cob_table_bedside/table_bedside.urdf\n";
    let e = ObjectDesc::from_yaml_str(text, data("quirks/inline.yaml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("table_bedside.urdf") && e.contains("legs must be primitives"),
        "{e}"
    );
    assert!(
        e.contains("inline.yaml: line 2, key `urdf`"),
        "the object file is named too: {e}"
    );
}

#[test]
fn a_urdf_loads_on_its_own_through_describe_load() {
    match pamkit::describe::load(data("quirks/walker.urdf")).unwrap() {
        pamkit::describe::Description::Urdf(o) => {
            assert_eq!(o.legs.len(), 4);
            // the URDF's inertial values are the prior means
            assert!(close(o.prior("mass").unwrap().center(), 5.4, 1e-9));
            let inertia = o.urdf.as_ref().unwrap().inertia.unwrap();
            assert!(close(o.prior("inertia").unwrap().center(), inertia, 1e-9));
        }
        other => panic!("{other:?}"),
    }
}

// ---- bad input never panics ----

#[test]
fn malformed_inputs_give_errors_not_panics() {
    let cases: &[(&str, &str)] = &[
        ("", "no elements"),
        ("<robot name=\"x\"><link name=\"a\"></robot>", "opened on line 1"),
        ("<robot name=\"x\"><link name=\"a\"/>", "never closed"),
        ("<scene/>", "expected `<robot>`"),
        ("<robot name=\"x\"><link/></robot>", "the `name` attribute is missing"),
        (
            "<robot name=\"x\"><link name=\"a\"><visual><geometry><box size=\"1 2\"/></geometry></visual></link></robot>",
            "`size=\"1 2\"` must be 3 numbers",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"><visual><geometry><cylinder radius=\"abc\" length=\"1\"/></geometry></visual></link></robot>",
            "`radius=\"abc\"` must be a number",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"><visual><geometry><cone radius=\"1\"/></geometry></visual></link></robot>",
            "geometry `<cone>`",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"wobbly\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>",
            "joint type `wobbly`",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint></robot>",
            "joint `j`: a `<child>` element is required",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint><joint name=\"k\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>",
            "form a loop",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint><joint name=\"k\" type=\"fixed\"><parent link=\"b\"/><child link=\"b\"/></joint></robot>",
            "several joints",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"/><link name=\"a\"/></robot>",
            "defined twice",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"><visual><origin xyz=\"0 0 nan\"/><geometry><box size=\"1 1 1\"/></geometry></visual></link></robot>",
            "not finite",
        ),
        (
            "<robot name=\"x\"><link name=\"a\"><visual><geometry><box size=\"0 1 1\"/></geometry></visual></link></robot>",
            "positive finite",
        ),
        ("<robot name=\"x\"><link name=\"a\"/></robot>", "no floor contact"),
        ("<robot name=\"x\"><xacro:property name=\"p\" value=\"1\"/></robot>", "xacro source"),
    ];
    for (text, want) in cases {
        let e = import_str(text, "inline.urdf", &ImportOptions::default())
            .map(|o| format!("imported: {o:?}"))
            .unwrap_or_else(|e| e.to_string());
        assert!(
            e.contains(want) && e.contains("inline.urdf"),
            "{text}\n -> {e}\n wanted {want}"
        );
    }
}

#[test]
fn joints_in_a_loop_are_reported() {
    let text = "<robot name=\"x\"><link name=\"r\"/><link name=\"a\"/><link name=\"b\"/>\
        <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\
        <joint name=\"k\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>";
    let e = import_str(text, "loop.urdf", &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(&e, UrdfError::Loop { links, .. } if links == &["a", "b"]),
        "{e:?}"
    );
}

#[test]
fn shipped_walker_urdf_matches_walker_yaml() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let u = import_file(&root.join("objects/walker.urdf"), &ImportOptions::default()).unwrap();
    let y = ObjectDesc::from_path(root.join("objects/walker.yaml")).unwrap();
    assert_eq!(u.legs.len(), y.legs.len(), "{:?}", u.legs);
    for leg in &y.legs {
        let l = leg_at(&u, leg.at, 1e-6);
        assert_eq!(
            l.contact == Contact::Wheel,
            leg.contact == Contact::Wheel,
            "{l:?} vs {leg:?}"
        );
        assert!(
            close(l.diameter, leg.diameter, 1e-3),
            "leg tube width: {l:?} vs {leg:?}"
        );
        if let (Some(a), Some(b)) = (&l.wheel, &leg.wheel) {
            assert!(close(a.diameter, b.diameter, 1e-9) && close(a.axis_deg, b.axis_deg, 1e-9));
        }
    }
    // the URDF's rails top out at 0.835 m, the YAML rounds to 0.84
    assert!(close(u.height.unwrap(), y.file.height.unwrap(), 0.01), "{:?}", u.height);
}

/// Every URDF text of the test data (shared files and quirks).
fn all_texts() -> Vec<String> {
    let mut out = Vec::new();
    for dir in std::fs::read_dir(data("")).unwrap() {
        let dir = dir.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&dir).unwrap() {
            let f = f.unwrap().path();
            let name = f.to_string_lossy().to_string();
            if name.ends_with(".urdf") || name.ends_with(".xacro") {
                out.push(std::fs::read_to_string(&f).unwrap());
            }
        }
    }
    out
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(400))]

    /// Cut, spliced and corrupted files give an import or an error naming the file, never a panic.
    #[test]
    fn corrupted_files_never_panic(
        pick in 0usize..64,
        cut in 0.0f64..1.0,
        at in 0.0f64..1.0,
        insert in proptest::sample::select(vec!["", "<", ">", "\"", "/>", "</link>", "<link name=\"z\"/>",
            " nan", "-1e308", "<joint name=\"q\" type=\"continuous\"><parent link=\"z\"/><child link=\"z\"/></joint>"]),
    ) {
        let texts = all_texts();
        let text = &texts[pick % texts.len()];
        let boundary = |f: f64| {
            let mut k = (f * text.len() as f64) as usize;
            while !text.is_char_boundary(k) {
                k -= 1;
            }
            k
        };
        let (a, b) = (boundary(at.min(cut)), boundary(cut.max(at)));
        let mutated = format!("{}{insert}{}", &text[..a], &text[b..]);
        // either direction: the import succeeds or names the file
        if let Err(e) = import_str(&mutated, "fuzz.urdf", &ImportOptions::default()) {
            proptest::prop_assert!(e.to_string().contains("fuzz.urdf"), "{e}");
        }
    }
}

#[test]
fn mesh_wheels_sit_at_their_joint_origins() {
    let o = ok("quirks/mesh_wheels.urdf");
    assert_eq!(o.legs.len(), 4, "{:?}", o.legs);
    for at in [[0.3, 0.2], [0.3, -0.2], [-0.3, 0.2], [-0.3, -0.2]] {
        let l = leg_at(&o, at, 1e-9);
        assert_eq!(l.contact, Contact::Wheel);
        let w = l.wheel.as_ref().unwrap();
        assert!(close(w.diameter, 0.1, 1e-12) && close(w.axis_deg, 0.0, 1e-12), "{l:?}");
    }
    assert_eq!(o.height, None, "meshes only: no height");
    assert!(close(o.inertia.unwrap(), 0.9, 1e-12));
    // with two of the wheels gone, the other legs would be in the frame mesh: an error naming it
    let text = std::fs::read_to_string(data("quirks/mesh_wheels.urdf")).unwrap();
    let two: String = text
        .lines()
        .filter(|l| !l.contains("_rl") && !l.contains("_rr"))
        .collect();
    let e = import_str(&two, "two.urdf", &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(&e, UrdfError::NoContact { mesh_links, .. } if mesh_links == &["frame"]),
        "{e:?}"
    );
}

#[test]
fn xacro_extension_alone_is_enough() {
    let text = std::fs::read_to_string(data("quirks/walker.urdf")).unwrap();
    let e = import_str(&text, "walker.urdf.xacro", &ImportOptions::default()).unwrap_err();
    assert!(matches!(&e, UrdfError::Xacro { line: None, .. }), "{e:?}");
    assert!(e.to_string().contains("`.xacro` extension"), "{e}");
}

#[test]
fn inertia_tensor_rotates_with_its_origin() {
    // three feet centred on (0.1, 0); a 2 kg body at (0.4, 0) whose tensor diag(1, 2, 3) is rolled a
    // quarter turn, so its world zz term is the local iyy = 2
    let text = r#"<robot name="r"><link name="b">
        <inertial><origin xyz="0.4 0 0.3" rpy="1.5707963267948966 0 0"/><mass value="2"/>
          <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial>
        <visual><origin xyz="0.3 0 0.2"/><geometry><box size="0.04 0.04 0.4"/></geometry></visual>
        <visual><origin xyz="0 0.2 0.2"/><geometry><box size="0.04 0.04 0.4"/></geometry></visual>
        <visual><origin xyz="0 -0.2 0.2"/><geometry><box size="0.04 0.04 0.4"/></geometry></visual>
      </link></robot>"#;
    let o = import_str(text, "r.urdf", &ImportOptions::default()).unwrap();
    assert!(close(o.reference[0], 0.1, 1e-12) && close(o.reference[1], 0.0, 1e-12));
    assert!(
        close(o.inertia.unwrap(), 2.0 + 2.0 * 0.3f64.powi(2), 1e-9),
        "{:?}",
        o.inertia
    );
    assert_eq!(o.mass, Some(2.0));
}
