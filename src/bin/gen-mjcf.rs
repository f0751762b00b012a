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
}

fn main() -> std::process::ExitCode {
    let args = Args::parse();
    let xml = match mjcf_from_urdf_file(&args.urdf, &MjcfOptions::default()) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("gen-mjcf: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    // Write beside the target, then rename: never a half-written model.
    let tmp = args.out.with_extension("xml.tmp");
    if let Err(e) = std::fs::write(&tmp, xml).and_then(|_| std::fs::rename(&tmp, &args.out)) {
        eprintln!("gen-mjcf: cannot write {}: {e}", args.out.display());
        return std::process::ExitCode::FAILURE;
    }
    println!("gen-mjcf: wrote {}", args.out.display());
    std::process::ExitCode::SUCCESS
}
