//! `pamkit check FILE...`: validate any mix of object, robot, scene and URDF files.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use pamkit::describe::{self, Description, RobotDesc};

/// Validate object, robot, scene and URDF files (the kind is recognised from the content).
#[derive(Args)]
pub struct CheckArgs {
    /// Files to check.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Robot file deciding which legs are graspable (default: the first robot file among FILES).
    #[arg(long)]
    robot: Option<PathBuf>,
}

/// Check every file; print a summary of each good one and the errors of every bad one.
pub fn run(args: CheckArgs) -> anyhow::Result<ExitCode> {
    let mut results: Vec<(PathBuf, describe::Result<Description>)> =
        args.files.iter().map(|f| (f.clone(), describe::load(f))).collect();
    let mut bad = 0usize;
    let robot: Option<RobotDesc> = match &args.robot {
        Some(p) => match RobotDesc::from_path(p) {
            Ok(r) => Some(r),
            Err(e) => {
                eprintln!("error: {e}");
                bad += 1;
                None
            }
        },
        None => results.iter().find_map(|(_, r)| match r {
            Ok(Description::Robot(r)) => Some((**r).clone()),
            _ => None,
        }),
    };
    for (file, result) in results.drain(..) {
        match result {
            Ok(d) => {
                crate::out::print(&format!(
                    "ok {}: {}",
                    file.display(),
                    describe::summarize(&d, robot.as_ref())
                ));
            }
            Err(e) => {
                bad += 1;
                for line in e.to_string().lines() {
                    eprintln!("error: {line}");
                }
            }
        }
    }
    let total = args.files.len();
    if bad == 0 {
        crate::out::println(&format!("{total} file(s) ok"));
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!("{bad} of {total} file(s) have errors");
        Ok(ExitCode::from(1))
    }
}
