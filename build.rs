//! Sets `EVSWEEP_VERSION` for `--version`: the package version, and in a git
//! checkout the commit it was built from (`0.1.0 (1a2b3c4d5e 2026-12-17)`).
//! Without git or outside a checkout (a crate tarball) it is the package
//! version alone. No dependencies: the script compiles in a second.

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    let s = String::from_utf8(out.stdout).ok()?;
    let s = s.trim();
    (out.status.success() && !s.is_empty()).then(|| s.to_string())
}

fn main() {
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    // Only this repository's own commit: not that of a repository the
    // sources happen to sit in (vendored, or unpacked inside another checkout).
    let manifest_dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    let own = git(&["rev-parse", "--show-toplevel"]).is_some_and(|top| {
        Path::new(&top).canonicalize().ok() == Path::new(&manifest_dir).canonicalize().ok()
    });
    let commit = own
        .then(|| git(&["log", "-1", "--format=%h %cs", "--abbrev=10"]))
        .flatten();
    let full = match &commit {
        Some(c) => format!("{version} ({c})"),
        None => version,
    };
    println!("cargo:rustc-env=EVSWEEP_VERSION={full}");
    // Rerun when HEAD moves: HEAD itself, the branch it points at and the
    // packed refs. Only files that exist (a missing one would rerun the
    // script on every build), and only this checkout's branch (worktrees
    // share refs/heads, and other branches' commits must not rebuild this).
    println!("cargo:rerun-if-changed=build.rs");
    if commit.is_none() {
        return;
    }
    let git_path = |name: &str| {
        git(&["rev-parse", "--path-format=absolute", "--git-path", name]).map(PathBuf::from)
    };
    for name in ["HEAD", "packed-refs"] {
        if let Some(p) = git_path(name).filter(|p| p.is_file()) {
            println!("cargo:rerun-if-changed={}", p.display());
        }
    }
    if let Some(p) = git(&["symbolic-ref", "-q", "HEAD"]).and_then(|b| git_path(&b)) {
        if p.is_file() {
            println!("cargo:rerun-if-changed={}", p.display());
        } else if let Some(dir) = p.parent().filter(|d| d.is_dir()) {
            // A branch only in packed-refs: its loose file appears in this
            // folder with the next commit.
            println!("cargo:rerun-if-changed={}", dir.display());
        }
    }
}
