//! Stamps the git revision of the source tree into the binary at build time
//! (`SPHMC_GIT_REVISION`, read by the tables' metadata), so that an installed binary reports
//! the revision it was built from, not the state of some tree at run time. A revision given
//! in the environment wins (packagers building from a tarball); outside a git checkout it is
//! "unknown".

use std::process::Command;

fn main() {
    println!("cargo:rerun-if-env-changed=SPHMC_GIT_REVISION");
    let revision = std::env::var("SPHMC_GIT_REVISION")
        .ok()
        .filter(|r| !r.is_empty())
        .or_else(describe)
        .unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=SPHMC_GIT_REVISION={revision}");
}

/// `git describe --always --dirty --abbrev=12` of the tree holding this crate, and the files
/// whose change must re-run this script (HEAD, the ref it points at, the index).
fn describe() -> Option<String> {
    let dir = std::env::var("CARGO_MANIFEST_DIR").ok()?;
    let git = |args: &[&str]| {
        Command::new("git")
            .arg("-C")
            .arg(&dir)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .and_then(|o| String::from_utf8(o.stdout).ok())
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
    };
    let git_dir = git(&["rev-parse", "--absolute-git-dir"])?;
    println!("cargo:rerun-if-changed={git_dir}/HEAD");
    println!("cargo:rerun-if-changed={git_dir}/index");
    if let Some(head_ref) = git(&["symbolic-ref", "-q", "HEAD"]) {
        println!("cargo:rerun-if-changed={git_dir}/{head_ref}");
    }
    git(&["describe", "--always", "--dirty", "--abbrev=12"])
}
