//! Every shipped scene can be solved: the walker (as a disc of its footprint radius plus a 5 cm
//! margin) has a collision-free path from its start to the goal, and the robot can reach the walker.

use pamkit::describe::{ObjectDesc, SceneDesc};
use pamkit::plan::nominal::{path_length, Workspace};

#[test]
fn shipped_scenes_have_paths_for_the_walker_and_the_robot() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let walker = ObjectDesc::from_path(root.join("objects/walker.yaml")).unwrap();
    let radius = walker.footprint.radius_about_origin() + 0.05;
    for name in ["simple", "bedside", "cluttered"] {
        let scene = SceneDesc::from_path(root.join(format!("scenes/{name}.yaml"))).unwrap();
        let (s, g) = (scene.file.object.start, scene.file.goal.pose);
        let path = Workspace::new(&scene, radius)
            .shortest_path([s[0], s[1]], [g[0], g[1]])
            .unwrap_or_else(|| panic!("{name}: no path for the walker"));
        let straight = (g[0] - s[0]).hypot(g[1] - s[1]);
        assert!(path_length(&path) >= straight - 1e-9);
        let r = scene.file.robot.start;
        let robot_path = Workspace::new(&scene, 0.17).shortest_path([r[0], r[1]], [s[0], s[1]]);
        assert!(robot_path.is_some(), "{name}: the robot cannot reach the walker");
    }
}

#[test]
fn cluttered_doorway_is_the_only_way() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = SceneDesc::from_path(root.join("scenes/cluttered.yaml")).unwrap();
    let walker = ObjectDesc::from_path(root.join("objects/walker.yaml")).unwrap();
    let ws = Workspace::new(&scene, walker.footprint.radius_about_origin() + 0.05);
    let (s, g) = (scene.file.object.start, scene.file.goal.pose);
    let path = ws.shortest_path([s[0], s[1]], [g[0], g[1]]).unwrap();
    // the path crosses the partition line y = 3 between x = 2.0 and 3.0 (the 1.0 m doorway)
    let crossing = path
        .windows(2)
        .find(|w| (w[0][1] - 3.0) * (w[1][1] - 3.0) <= 0.0)
        .unwrap();
    let t = (3.0 - crossing[0][1]) / (crossing[1][1] - crossing[0][1]);
    let x = crossing[0][0] + t * (crossing[1][0] - crossing[0][0]);
    assert!((2.0..=3.0).contains(&x), "crosses at x = {x}");
}
