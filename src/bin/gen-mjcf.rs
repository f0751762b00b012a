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
    /// Viscous damping added to the URDF's on every joint [N m s/rad], >= 0: a plant the
    /// controller's model does not know (the committed model has 0).
    #[arg(long, default_value_t = 0.0)]
    extra_damping: f64,
    /// Coulomb friction on every joint (MuJoCo's frictionloss) [N m], >= 0 (the committed model has 0).
    #[arg(long, default_value_t = 0.0)]
    frictionloss: f64,
}

fn main() -> std::process::ExitCode {
    let args = Args::parse();
    for (flag, value, what) in [
        ("--armature", args.armature, "a rotor inertia >= 0 kg m^2"),
        ("--extra-damping", args.extra_damping, "a viscous damping >= 0 N m s/rad"),
        ("--frictionloss", args.frictionloss, "a friction torque >= 0 N m"),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            eprintln!("gen-mjcf: {flag} {value}: must be {what}");
            return std::process::ExitCode::FAILURE;
        }
    }
    let opts = MjcfOptions {
        armature: args.armature,
        extra_damping: args.extra_damping,
        frictionloss: args.frictionloss,
        ..MjcfOptions::default()
    };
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
