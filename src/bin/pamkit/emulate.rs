//! `pamkit emulate create2|gripper`: run a device emulator on a pseudo-terminal and print the path
//! to connect to.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Subcommand;
use pamkit::describe::SceneDesc;
use pamkit::robot::{Create2Emulator, EmulatorConfig, Fault, GripperEmulator, GripperEmulatorConfig};

/// Which device to emulate.
#[derive(Subcommand)]
pub enum EmulateCommand {
    /// An iRobot Create 2 speaking the Open Interface.
    Create2 {
        /// Scene whose walls and obstacles the bumpers hit; the robot starts at its robot start.
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Faults to inject, one after another, every `--fault-every` seconds: bit-flips, drop-bytes,
        /// ascii-noise, link-loss, passive, one-high, bump, cliff, wheel-drop.
        #[arg(long = "fault", value_name = "KIND")]
        faults: Vec<String>,
        /// Seconds between injected faults.
        #[arg(long, default_value_t = 5.0)]
        fault_every: f64,
        /// Report the OI mode one too high, like some firmware.
        #[arg(long)]
        one_high: bool,
        /// Stop after this many seconds (default: run until killed).
        #[arg(long)]
        duration: Option<f64>,
    },
    /// The gripper and load-cell board (docs/GRIPPER_PROTOCOL.md).
    Gripper {
        /// Load on the cell (sensor units).
        #[arg(long, default_value_t = 0.0)]
        load: f64,
        /// No leg between the fingers: CLOSE ends EMPTY.
        #[arg(long)]
        no_leg: bool,
        /// Force readings per second (50..=500).
        #[arg(long, default_value_t = 100)]
        rate: u32,
        /// Stop after this many seconds (default: run until killed).
        #[arg(long)]
        duration: Option<f64>,
    },
}

fn deadline(duration: Option<f64>) -> anyhow::Result<Option<Instant>> {
    match duration {
        Some(d) if d.is_finite() && d >= 0.0 => Ok(Some(Instant::now() + Duration::from_secs_f64(d))),
        Some(d) => anyhow::bail!("--duration must be a number of seconds, got {d}"),
        None => Ok(None),
    }
}

/// Run an emulator until `--duration` passes or the process is killed.
pub fn run(cmd: EmulateCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        EmulateCommand::Create2 {
            scene,
            faults,
            fault_every,
            one_high,
            duration,
        } => {
            let faults: Vec<Fault> = faults
                .iter()
                .map(|n| {
                    Fault::from_name(n)
                        .with_context(|| format!("unknown fault `{n}`; known: {}", Fault::NAMES.join(", ")))
                })
                .collect::<anyhow::Result<_>>()?;
            anyhow::ensure!(
                fault_every.is_finite() && fault_every > 0.0,
                "--fault-every must be positive seconds"
            );
            let mut cfg = match scene {
                Some(p) => EmulatorConfig::with_scene(SceneDesc::from_path(&p)?),
                None => EmulatorConfig::default(),
            };
            cfg.mode_one_high = one_high;
            let end = deadline(duration)?;
            let emu = Create2Emulator::spawn(cfg)?;
            println!("create2 emulator: connect to {}", emu.path());
            std::io::stdout().flush()?;
            let every = Duration::from_secs_f64(fault_every);
            let mut next = Instant::now() + every;
            let mut k = 0usize;
            while end.is_none_or(|e| Instant::now() < e) {
                std::thread::sleep(Duration::from_millis(20));
                if !faults.is_empty() && Instant::now() >= next {
                    let f = faults[k % faults.len()].clone();
                    println!("injecting {f:?}");
                    std::io::stdout().flush()?;
                    emu.inject(f);
                    k += 1;
                    next += every;
                }
            }
            let s = emu.state();
            println!(
                "done: mode {:?}, {} frames sent, {} commands received",
                s.mode,
                s.frames_sent,
                s.received.len()
            );
            Ok(ExitCode::SUCCESS)
        }
        EmulateCommand::Gripper {
            load,
            no_leg,
            rate,
            duration,
        } => {
            anyhow::ensure!((50..=500).contains(&rate), "--rate must be 50..=500 Hz, got {rate}");
            anyhow::ensure!(load.is_finite(), "--load must be a finite number");
            let end = deadline(duration)?;
            let emu = GripperEmulator::spawn(GripperEmulatorConfig {
                rate_hz: rate,
                leg_present: !no_leg,
                ..GripperEmulatorConfig::default()
            })?;
            emu.set_load(load);
            println!("gripper emulator: connect to {}", emu.path());
            std::io::stdout().flush()?;
            while end.is_none_or(|e| Instant::now() < e) {
                std::thread::sleep(Duration::from_millis(20));
            }
            let s = emu.state();
            println!("done: state {}, {} lines sent", s.state.word(), s.sent);
            Ok(ExitCode::SUCCESS)
        }
    }
}
