//! Links binaries, tests and doctests to MuJoCo 3.17.0 with an rpath, so they run without
//! `LD_LIBRARY_PATH`, and stops the build with one line naming the command to run when the
//! library is missing. See `build-support/README.md` for the stand-in that mujoco-rs sees.
use std::path::{Path, PathBuf};

const SONAME: &str = "libmujoco.so.3.17.0";

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let stand_in = root.join("build-support/mujoco-link");
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    let configured = std::env::var("MUJOCO_DYNAMIC_LINK_DIR").map(PathBuf::from).ok();
    // The stand-in (or nothing) means: our own install in .mujoco/lib.
    let dir = match configured {
        Some(d) if !same_dir(&d, &stand_in) => d,
        _ => root.join(".mujoco/lib"),
    };
    let lib = dir.join(SONAME);
    println!("cargo::rerun-if-changed={}", lib.display());
    if !lib.is_file() && !dir.join("libmujoco.so").is_file() {
        println!(
            "cargo::error=MuJoCo 3.17.0 is not installed ({} is missing): run `bash scripts/setup-mujoco.sh`, then build again",
            lib.display()
        );
        return;
    }
    println!("cargo::rustc-link-search=native={}", dir.display());
    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", dir.display());
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
