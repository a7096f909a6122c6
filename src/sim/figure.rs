//! One run as a figure in the style of the paper's Fig. 8: the room and its obstacles, the object's
//! footprint along the path coloured by the leg held, the object's and the robot's paths, start and goal.

use super::records::SimRun;
use crate::describe::{ObjectDesc, SceneDesc};
use crate::plan::legs::footprint_world;
use crate::plot::{Figure, Panel, PALETTE};

/// The SVG of `run`; `title` heads the panel.
pub fn run_svg(scene: &SceneDesc, object: &ObjectDesc, run: &SimRun, title: &str) -> String {
    let room = &scene.file.room;
    let mut p = Panel::new(title, "x (m)", "y (m)")
        .equal_aspect()
        .xlim(room.min[0] - 0.1, room.max[0] + 0.1)
        .ylim(room.min[1] - 0.1, room.max[1] + 0.1);
    let r = scene.room_polygon();
    let mut outline = r.vertices.clone();
    outline.push(outline[0]);
    p.line(&outline, "#000000", 2.0);
    for (o, f) in scene.obstacles.iter().zip(&scene.file.obstacles) {
        p.polygon(&o.vertices, "#999999", "#555555", 0.8);
        let c = o.vertices.iter().fold([0.0; 2], |a, v| {
            [
                a[0] + v[0] / o.vertices.len() as f64,
                a[1] + v[1] / o.vertices.len() as f64,
            ]
        });
        p.text(c, &f.name, 10.0);
    }
    // the footprint at the start of every other MPC step, coloured by the leg held then
    for rec in run.steps.iter().step_by(2) {
        let fp = footprint_world(&object.footprint, &rec.state);
        let color = rec.leg.map_or("#bbbbbb", |l| PALETTE[l % PALETTE.len()]);
        p.polygon(&fp.vertices, color, color, 0.15);
    }
    if let Some(last) = run.trace.last() {
        let fp = footprint_world(&object.footprint, &last.state);
        p.polygon(&fp.vertices, "none", "#000000", 1.0);
    }
    let robot: Vec<[f64; 2]> = run.trace.iter().map(|t| [t.robot[0], t.robot[1]]).collect();
    p.dashed(&robot, "#D55E00", 1.0);
    p.line(&run.path(), "#0072B2", 2.0);
    let g = scene.file.goal.pose;
    let s = scene.file.object.start;
    p.marker([s[0], s[1]], "#009E73", 5.0);
    p.marker([g[0], g[1]], "#000000", 6.0);
    p.legend("object path", "#0072B2").legend("robot path", "#D55E00");
    for (i, leg) in object.legs.iter().enumerate() {
        if run.steps.iter().any(|r| r.leg == Some(i)) {
            p.legend(&format!("holds {}", leg.name), PALETTE[i % PALETTE.len()]);
        }
    }
    let mut fig = Figure::new(1, 640.0, 720.0);
    fig.push(p);
    fig.to_svg()
}
