//! A mixed-integer quadratic / second-order-cone program solver: exact branch and bound over clarabel
//! relaxations, with free-MPS input and output.
//!
//! The pieces are separate, as in Clarabel.rs: a [`MiqpProblem`] made by a [`ProblemBuilder`],
//! [`Settings`] made by a [`SettingsBuilder`], and a [`MiqpSolver`] that returns a [`MiqpResult`] whose
//! [`Status`] tells the outcome (optimal, infeasible, a limit with or without incumbent, numerical
//! failure). `Err` ([`MiqpError`]) is only for bad input.
//!
//! ```
//! use pamkit::miqp::{solve, ProblemBuilder, Settings, Status};
//!
//! // min (x - 2.6)^2 + 0.5 b  s.t.  x <= 3 b,  x >= 0, b binary.
//! let mut pb = ProblemBuilder::new(0);
//! let x = pb.add_var("x", 0.0, 10.0);
//! let b = pb.add_binary("b");
//! pb.quadratic(x, x, 2.0).linear(x, -5.2).constant(2.6 * 2.6).linear(b, 0.5);
//! pb.le(&[(x, 1.0), (b, -3.0)], 0.0);
//! let problem = pb.build()?;
//! let result = solve(&problem, Settings::default())?;
//! assert_eq!(result.status, Status::Optimal);
//! // b = 1 lets x = 2.6 (cost 0.5); b = 0 forces x = 0 (cost 6.76)
//! assert!((result.objective.unwrap() - 0.5).abs() < 1e-6);
//! assert_eq!(result.x.unwrap()[b], 1.0);
//! # Ok::<(), pamkit::miqp::MiqpError>(())
//! ```

mod bnb;
mod branching;
mod candidate;
mod convex;
mod cover;
mod csc;
mod dual_bound;
mod error;
pub mod generate;
mod heuristic;
pub mod mps;
mod node_prop;
mod problem;
mod relax;
mod settings;
mod speculate;
mod status;
mod tighten;
mod tree;
mod warm_start;

pub use bnb::{solve, MiqpSolver};
pub use error::{MiqpError, Result};
pub use problem::{ConeHead, LinearRow, MiqpProblem, ProblemBuilder, SocBlock};
pub use settings::{Branching, NodeSelection, Settings, SettingsBuilder};
pub use status::{Limit, MiqpResult, Status, WarmStartOutcome};
pub use warm_start::WarmStart;
