//! Project automation: `cargo xtask <command>`.
//!
//! After rust-analyzer's xtask: a workspace member with few dependencies that shells
//! out to `$CARGO`. Heavy work (sweeps, benchmarks) runs in optimised binaries of the
//! workspace, not in xtask itself.
//!
//! | command | what it does |
//! |---|---|
//! | `ci` | `tidy`, `cargo fmt --check`, `cargo test --workspace` (doctests included), then `cargo doc` with warnings as errors (what `.ci/run` runs) |
//! | `tidy` | checks the crate dependency rules over `cargo metadata` |
//! | `stability [--quick]` | the integrator × dt × stiffness × particles sweep → `docs/stability/` |
//! | `bench [ARGS]` | criterion benches (`cargo bench --workspace`) |
//! | `resolution [--runs N]` | cage density × tessellation level against accuracy and speed on real motion → `docs/resolution/` |
//! | `peer [ARGS]` | nuno beside a full simulation of the garment by a peer solver (rapier-cloth-core XPBD) at several resolutions → `docs/peer/` |
//! | `golden [--bless]` | runs the golden tests; `--bless` rewrites the goldens, deliberately |
//! | `gpu [ARGS]` | GPU against CPU: `nuno gpu-check` (the surface stage's PN evaluation, eq. 2 and shading normals on the GPU beside the CPU pipeline, frame by frame) |
//! | `assets` | rebuilds the committed default body from PyPI `anny==0.6.2` (needs pip and network) |

mod assets;
mod tidy;

use std::process::Command;

use anyhow::{Context, bail};

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn run(mut cmd: Command) -> anyhow::Result<()> {
    eprintln!("xtask: {cmd:?}");
    let status = cmd.status().with_context(|| format!("running {cmd:?}"))?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}");
    }
    Ok(())
}

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rest = args.get(1..).unwrap_or(&[]).to_vec();
    std::env::set_current_dir(root()).context("entering the workspace root")?;
    match args.first().map(String::as_str) {
        Some("ci") => {
            tidy::check()?;
            let mut fmt = cargo();
            fmt.args(["fmt", "--all", "--check"]);
            run(fmt)?;
            // The workspace's lints (`[workspace.lints]`: no `unwrap` outside tests'
            // `expect`, …) on every target, warnings as errors.
            let mut clippy = cargo();
            clippy.args(["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"]);
            run(clippy)?;
            let mut test = cargo();
            test.args(["test", "--workspace", "--no-fail-fast"]);
            run(test)?;
            // The API docs, whose front pages are the crates' usage examples: a broken
            // intra-doc link fails CI rather than a reader.
            let mut doc = cargo();
            doc.args(["doc", "--workspace", "--no-deps"]).env("RUSTDOCFLAGS", "-D warnings");
            run(doc)
        }
        Some("tidy") => tidy::check(),
        Some("assets") => assets::run(),
        Some(eval @ ("stability" | "spread" | "survey" | "resolution" | "peer")) => {
            // The evaluation harness's commands, each writing into its docs folder.
            let out = match eval {
                "spread" | "survey" => "docs/pipeline",
                other => &format!("docs/{other}"),
            };
            let mut c = cargo();
            c.args(["run", "--release", "-p", "nuno-eval", "--", eval, "--out", out]);
            c.args(&rest);
            run(c)
        }
        Some("bench") => {
            let mut c = cargo();
            c.args(["bench", "--workspace"]);
            c.args(&rest);
            run(c)
        }
        Some("gpu") => {
            let mut c = cargo();
            c.args(["run", "--release", "-p", "nuno-cli", "--", "gpu-check"]);
            // `cargo xtask gpu -- --frames 10` and `cargo xtask gpu --frames 10` alike.
            c.args(rest.iter().skip_while(|a| *a == "--"));
            run(c)
        }
        Some("golden") => {
            let mut c = cargo();
            c.args(["test", "--workspace", "golden"]);
            if rest.iter().any(|a| a == "--bless") {
                c.env("NUNO_BLESS", "1");
            }
            run(c)
        }
        other => {
            eprintln!(
                "usage: cargo xtask <ci | tidy | stability [--quick] | spread [--runs N] | survey [--seconds S] | resolution [--runs N] | peer [ARGS] | bench [ARGS] | golden [--bless] | gpu [ARGS] | assets>{}",
                other.map(|o| format!(" (unknown: {o})")).unwrap_or_default()
            );
            std::process::exit(2)
        }
    }
}
