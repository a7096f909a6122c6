//! The MIQP-MPC engine with a model of your own: no object file, no learning.
//!
//! The user's model here is a puck on the floor (mass `m`, isotropic viscous friction `c`, force at
//! its centre, so it does not turn): `m v' = u - c v`. Its exact zero-order-hold discretisation over
//! the MPC step gives the affine dynamics `s+ = A s + B u + d` that [`pamkit::plan::OptTraj`] takes.
//! OptTraj adds the obstacle binaries (one per face of the grown obstacle and step), the speed and
//! force limits, and the trajectory cost, and [`pamkit::miqp::MiqpSolver`] solves it by branch and
//! bound over clarabel.
//!
//! A receding-horizon loop then moves a "true" puck that is 30 % heavier than the model, around a
//! box standing on the straight line to the goal: each step solves the MIQP from the measured state,
//! applies the first force for one step, and repeats. A step with no proven-feasible plan stays put.
//!
//! Run: `cargo run --release --example planner_only`

use std::error::Error;
use std::time::Duration;

use nalgebra::{SMatrix, SVector};
use pamkit::geometry::Polygon;
use pamkit::miqp::{MiqpSolver, SettingsBuilder, Status, WarmStart};
use pamkit::plan::geometry::{grow_convex, HalfPlanes};
use pamkit::plan::{ForceLimit, LegTerm, ObstaclePart, OptTraj, OptTrajSpec, Weights};

/// The user's model: a puck with mass (kg) and viscous friction (N s/m).
#[derive(Clone, Copy)]
struct Puck {
    mass: f64,
    friction: f64,
}

impl Puck {
    /// Exact discretisation over `dt` of `p' = v, m v' = u - c v` per axis; heading constant.
    /// State `[x, y, theta, xdot, ydot, thetadot]` (OptTraj's layout), input the planar force.
    fn discretise(&self, dt: f64) -> (SMatrix<f64, 6, 6>, SMatrix<f64, 6, 2>, SVector<f64, 6>) {
        let k = self.friction / self.mass;
        let e = (-k * dt).exp();
        let p_v = (1.0 - e) / k; // position per initial velocity
        let p_u = (dt - p_v) / self.friction; // position per force
        let v_u = (1.0 - e) / self.friction; // velocity per force
        let mut a = SMatrix::<f64, 6, 6>::zeros();
        let mut b = SMatrix::<f64, 6, 2>::zeros();
        for i in 0..2 {
            a[(i, i)] = 1.0;
            a[(i, i + 3)] = p_v;
            a[(i + 3, i + 3)] = e;
            b[(i, i)] = p_u;
            b[(i + 3, i)] = v_u;
        }
        a[(2, 2)] = 1.0; // the heading stays, the turn rate is zero
        (a, b, SVector::zeros())
    }

    /// The true motion over `dt` under a constant force (the same exact solution).
    fn advance(&self, s: [f64; 6], u: [f64; 2], dt: f64) -> [f64; 6] {
        let (a, b, d) = self.discretise(dt);
        let next = a * SVector::from(s) + b * SVector::from(u) + d;
        std::array::from_fn(|i| next[i])
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let model = Puck {
        mass: 5.0,
        friction: 8.0,
    };
    let truth = Puck {
        mass: 6.5,
        friction: 8.0,
    };
    let (dt, horizon, radius) = (0.5, 10, 0.2);
    let (v_max, u_max) = (0.3, 15.0);
    let goal: [f64; 2] = [3.5, 1.5];
    let room = ([0.0, 0.0], [4.0, 3.0]);

    // The box on the way, grown by the puck's radius: the puck's centre must stay out of it.
    let table = Polygon::oriented_box([2.0, 1.5], [0.6, 0.9], 0.0);
    let grown = HalfPlanes::from_convex(&grow_convex(&table, radius));
    let obstacles = vec![ObstaclePart {
        id: 0,
        hp: grown.clone(),
    }];

    let (a, b, d) = model.discretise(dt);
    let settings = SettingsBuilder::new().time_limit(Duration::from_millis(500)).build()?;
    let mut s: [f64; 6] = [0.5, 1.5, 0.0, 0.0, 0.0, 0.0];
    let mut previous: Option<(Vec<[f64; 6]>, Vec<usize>)> = None;
    let mut solve_ms = Vec::new();
    let mut min_clearance = f64::INFINITY;
    println!("(x, y: the true puck after the step; clearance: to the grown box, negative inside)");
    println!(" step      x      y   force x   force y  status     nodes   ms  clearance");
    for step in 0..60 {
        if (s[0] - goal[0]).hypot(s[1] - goal[1]) < 0.1 {
            break;
        }
        let spec = OptTrajSpec {
            dt,
            start: s,
            target: [goal[0], goal[1], 0.0, 0.0, 0.0, 0.0],
            a: vec![a; horizon],
            d: vec![d; horizon],
            legs: vec![LegTerm {
                leg: 0,
                b: vec![b; horizon],
                action_cost: 0.0,
            }],
            one_hot: false,
            switch_cost: 0.0,
            obstacles: obstacles.clone(),
            room_min: [room.0[0] + radius, room.0[1] + radius],
            room_max: [room.1[0] - radius, room.1[1] - radius],
            v_max,
            omega_max: 1.0,
            u_max,
            force_limit: ForceLimit::Round,
            cones: Vec::new(),
            weights: Weights::default(),
        };
        let opt = OptTraj::build(&spec)?;
        let mut solver = MiqpSolver::new(&opt.problem, settings.clone())?;
        // Warm start: the previous plan shifted by one step gives the obstacle faces of a first incumbent.
        if let Some((states, legs)) = &previous {
            let mut shifted: Vec<[f64; 6]> = vec![s];
            shifted.extend(states.iter().skip(2).copied());
            shifted.resize(horizon + 1, *states.last().expect("a plan has states"));
            solver = solver.with_warm_start(WarmStart::Binaries(opt.guess_binaries(&shifted, legs)));
        }
        let result = solver.solve()?;
        solve_ms.push(result.time_s * 1e3);
        let usable = matches!(result.status, Status::Optimal | Status::LimitWithIncumbent { .. });
        let force = match (&result.x, usable) {
            (Some(x), true) => {
                let plan = opt.solution(x);
                let u = plan.forces[0];
                previous = Some((plan.states, plan.legs));
                u
            }
            _ => {
                previous = None;
                [0.0, 0.0] // no proven-feasible plan: stay put
            }
        };
        s = truth.advance(s, force, dt);
        let clearance = grown.signed_distance([s[0], s[1]]);
        min_clearance = min_clearance.min(clearance);
        println!(
            "{step:>5} {:>6.3} {:>6.3} {:>9.2} {:>9.2}  {:<9} {:>5} {:>5.1} {clearance:>9.3}",
            s[0],
            s[1],
            force[0],
            force[1],
            result.status.name(),
            result.nodes,
            result.time_s * 1e3
        );
    }
    let dist = (s[0] - goal[0]).hypot(s[1] - goal[1]);
    solve_ms.sort_by(f64::total_cmp);
    println!(
        "\n{} after {} steps ({:.3} m from the goal), minimum clearance {:.3} m ({}); \
         MIQP time per step: median {:.1} ms, max {:.1} ms",
        if dist < 0.1 {
            "reached the goal"
        } else {
            "did not reach the goal"
        },
        solve_ms.len(),
        dist,
        min_clearance,
        if min_clearance >= 0.0 {
            "no collision"
        } else {
            "COLLISION"
        },
        solve_ms[solve_ms.len() / 2],
        solve_ms[solve_ms.len() - 1]
    );
    Ok(())
}
