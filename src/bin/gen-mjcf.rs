//! Writes `models/yumi/yumi.xml` (MuJoCo) from `models/yumi/yumi.urdf`, the source of truth.
//!
//! `cargo run --release --bin gen-mjcf [-- --urdf PATH --out PATH --armature A]`
use std::path::PathBuf;

use clap::Parser;
use psm::mujoco::mjcf::{mjcf_from_urdf_file, MjcfOptions};
use psm::robot::model::{YUMI_MJCF, YUMI_URDF};

/// Generate the MJCF from the URDF.
#[derive(Parser)]
struct Args {
    /// The URDF to read.
    #[arg(long, default_value = YUMI_URDF)]
    urdf: PathBuf,
    /// Where to write the MJCF.
    #[arg(long, default_value = YUMI_MJCF)]
    out: PathBuf,
    /// Rotor armature on every joint [kg m^2], >= 0 (the committed model has 0: none is published).
    #[arg(long, default_value_t = 0.0)]
    armature: f64,
}

fn main() -> std::process::ExitCode {
    let args = Args::parse();
    if !(args.armature.is_finite() && args.armature >= 0.0) {
        eprintln!("gen-mjcf: --armature {}: must be a rotor inertia >= 0 kg m^2", args.armature);
        return std::process::ExitCode::FAILURE;
    }
    let opts = MjcfOptions { armature: args.armature, ..MjcfOptions::default() };
    let xml = match mjcf_from_urdf_file(&args.urdf, &opts) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("gen-mjcf: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    // Written beside the target, then renamed: never a half-written model.
    if let Err(e) = psm::io::write_atomic(&args.out, xml.as_bytes()) {
        eprintln!("gen-mjcf: cannot write {}: {e}", args.out.display());
        return std::process::ExitCode::FAILURE;
    }
    println!("gen-mjcf: wrote {}", args.out.display());
    std::process::ExitCode::SUCCESS
}
