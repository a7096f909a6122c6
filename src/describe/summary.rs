//! Short human-readable summaries of descriptions, as `pamkit check` prints them.

use std::fmt::Write;

use super::object::ObjectDesc;
use super::robot::RobotDesc;
use super::scene::SceneDesc;
use super::Description;

/// A summary of any description; `robot` decides which legs are graspable.
pub fn summarize(d: &Description, robot: Option<&RobotDesc>) -> String {
    match d {
        Description::Object(o) => summarize_object(o, robot, "object"),
        Description::Urdf(o) => summarize_object(o, robot, "URDF object"),
        Description::Robot(r) => summarize_robot(r),
        Description::Scene(s) => summarize_scene(s),
        Description::Params(p) => {
            let values: Vec<String> = p.params.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            let noise = if p.noise.is_empty() {
                String::new()
            } else {
                format!("; measurement noise {:?}", p.noise)
            };
            format!("parameter file: {}{noise}\n", values.join(", "))
        }
    }
}

/// A summary of an object: family, legs (graspable or not), footprint and parameters.
pub fn summarize_object(o: &ObjectDesc, robot: Option<&RobotDesc>, what: &str) -> String {
    let mut s = String::new();
    let m = o.model();
    let category = o.file.category.as_deref().unwrap_or("-");
    let (lo, hi) = o.footprint.bounds();
    let kin = match (m.family, m.kinematics) {
        (super::ModelFamily::QuasiStatic, _) => "no inertia",
        (_, super::Kinematics::Rigid) => "rigid kinematics",
        (_, super::Kinematics::Lumped) => "lumped kinematics",
    };
    let _ = writeln!(
        s,
        "{what} `{}` (category {category}), model {} ({kin}), footprint {:.3} x {:.3} m, {} legs",
        o.name(),
        m.family.name(),
        hi[0] - lo[0],
        hi[1] - lo[1],
        o.legs.len()
    );
    let mut graspable = Vec::new();
    for leg in &o.legs {
        let grasp = match robot {
            Some(r) if r.can_grasp(leg) => {
                graspable.push(leg.name.as_str());
                format!("graspable by {}", r.file.name)
            }
            Some(r) => format!(
                "NOT graspable by {} (diameter outside {:?})",
                r.file.name, r.file.gripper.leg_diameter
            ),
            None => "graspability: give a robot file".to_string(),
        };
        let wheel = leg
            .wheel
            .as_ref()
            .map(|w| format!(", wheel {:.3} m at {} deg", w.diameter, w.axis_deg))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "  leg {:<12} at [{:+.3}, {:+.3}] d {:.3} m, {:?}{wheel}; {grasp}",
            leg.name, leg.at[0], leg.at[1], leg.diameter, leg.contact
        );
    }
    if let Some(r) = robot {
        let _ = writeln!(s, "  graspable legs: {} of {}", graspable.len(), o.legs.len());
        if graspable.is_empty() {
            let _ = writeln!(
                s,
                "  warning: {} can grasp none of the legs: nothing can be planned",
                r.file.name
            );
        }
    }
    let free: Vec<_> = o.params.iter().filter(|p| !p.prior.is_fixed()).collect();
    let fixed: Vec<_> = o.params.iter().filter(|p| p.prior.is_fixed()).collect();
    let _ = writeln!(s, "  parameters: {} free, {} fixed", free.len(), fixed.len());
    for p in o.params.iter() {
        let origin = if p.from_file { "" } else { " (default)" };
        let _ = writeln!(s, "    {:<12} {} [{}]{origin}", p.info.name, p.prior, p.info.unit);
    }
    s
}

/// A summary of a robot.
pub fn summarize_robot(r: &RobotDesc) -> String {
    let f = &r.file;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "robot `{}`: {:?} base ({}), radius {} m, gripper for legs {}-{} m at {} m, load cell {} N, limits {} N and {} m/s",
        f.name,
        f.base.driver,
        f.base.port.as_deref().unwrap_or("no port"),
        f.base.radius,
        f.gripper.leg_diameter[0],
        f.gripper.leg_diameter[1],
        f.gripper.offset,
        f.force_sensor.capacity,
        f.limits.max_force,
        f.limits.max_speed
    );
    let _ = writeln!(
        s,
        "  safety: stop after {} ms without a pose or {} ms without a command",
        f.safety.feed_timeout_ms, f.safety.command_timeout_ms
    );
    s
}

/// A summary of a scene: room, obstacles and free space.
pub fn summarize_scene(sc: &SceneDesc) -> String {
    let f = &sc.file;
    let mut s = String::new();
    let (w, h) = (f.room.max[0] - f.room.min[0], f.room.max[1] - f.room.min[1]);
    let _ = writeln!(
        s,
        "scene `{}`: room {w} x {h} m, {} obstacles, {:.1} % free space",
        f.name,
        f.obstacles.len(),
        100.0 * sc.free_fraction()
    );
    for (o, p) in f.obstacles.iter().zip(&sc.obstacles) {
        let (lo, hi) = p.bounds();
        let _ = writeln!(
            s,
            "  obstacle {:<16} {:.2} m^2, spans [{:.2}, {:.2}]..[{:.2}, {:.2}]{}",
            o.name,
            p.area(),
            lo[0],
            lo[1],
            hi[0],
            hi[1],
            if p.is_convex() {
                ""
            } else {
                " (non-convex: split for planning)"
            }
        );
    }
    let g = f.goal.pose;
    let _ = writeln!(
        s,
        "  object from [{}, {}, {}] to [{}, {}, {}] within {} m and {} rad; robot starts at [{}, {}, {}]",
        f.object.start[0],
        f.object.start[1],
        f.object.start[2],
        g[0],
        g[1],
        g[2],
        f.goal.tolerance.position,
        f.goal.tolerance.heading,
        f.robot.start[0],
        f.robot.start[1],
        f.robot.start[2]
    );
    if !sc.is_free([g[0], g[1]]) {
        let _ = writeln!(s, "  warning: the goal lies inside an obstacle: no plan can reach it");
    }
    s
}
