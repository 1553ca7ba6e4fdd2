//! `cargo xtask fuzz [--asan] [--seconds N] [TARGET...]`: the libFuzzer targets of
//! `tests/fuzz/`, built with the coverage instrumentation that cargo-fuzz would ask for (the
//! `sancov-module` LLVM pass and its flags), run for a bounded time each from the corpus kept
//! in `tests/fuzz/corpus/<target>/`. Without `--asan` they are built on the stable toolchain
//! (no sanitizer); with it on the nightly toolchain with AddressSanitizer
//! (`-Zsanitizer=address`, as `cargo fuzz build` does), which turns a use after free, a
//! double free or an out-of-bounds read into a crash. New inputs go to
//! `target/fuzz[-asan]/corpus/`, a crashing input to `target/fuzz[-asan]/artifacts/`; the
//! kept corpus is only read.

use std::path::Path;
use std::process::Command;

use crate::workspace::{target_dir, workspace_root};

/// Every fuzz target (a `[[bin]]` of `tests/fuzz/Cargo.toml`).
pub const TARGETS: &[&str] = &["resource_location", "string_setters", "fmu_state"];

/// The instrumentation of `cargo fuzz build --sanitizer none`, all stable `-C` options.
const INSTRUMENTATION: &[&str] = &[
    "-Cpasses=sancov-module",
    "-Cllvm-args=-sanitizer-coverage-level=4",
    "-Cllvm-args=-sanitizer-coverage-inline-8bit-counters",
    "-Cllvm-args=-sanitizer-coverage-pc-table",
    "-Cllvm-args=-sanitizer-coverage-trace-compares",
    "--cfg",
    "fuzzing",
    "-Cdebug-assertions",
    "-Coverflow-checks",
];

pub const DEFAULT_SECONDS: u32 = 10;

/// The toolchain that builds AddressSanitizer binaries.
const NIGHTLY: &str = "nightly";

/// What one bounded run tried.
pub struct Report {
    pub target: &'static str,
    pub runs: u64,
    pub seconds: u64,
    /// Built with AddressSanitizer.
    pub asan: bool,
}

/// How the targets are built: the stable toolchain, or nightly with AddressSanitizer.
#[derive(Clone, Copy, PartialEq)]
pub enum Build {
    Stable,
    AddressSanitizer,
}

impl Build {
    fn directory(self) -> std::path::PathBuf {
        match self {
            Build::Stable => target_dir().join("fuzz"),
            Build::AddressSanitizer => target_dir().join("fuzz-asan"),
        }
    }
}

/// Whether rustup has the nightly toolchain (the one that can build with AddressSanitizer).
pub fn nightly_available() -> bool {
    Command::new("rustup")
        .args(["run", NIGHTLY, "rustc", "--version"])
        .env_remove("RUSTUP_TOOLCHAIN")
        .output()
        .is_ok_and(|out| out.status.success())
}

fn host_triple() -> Result<String, String> {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    let out = Command::new(rustc)
        .arg("-vV")
        .output()
        .map_err(|e| format!("rustc -vV: {e}"))?;
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|line| line.strip_prefix("host: ").map(str::to_string))
        .ok_or_else(|| "rustc -vV names no host".to_string())
}

/// "Done 39424 runs in 6 second(s)", libFuzzer's last line.
fn parse_done(log: &str) -> Option<(u64, u64)> {
    let line = log.lines().rev().find(|l| l.starts_with("Done "))?;
    let mut words = line.split_whitespace();
    let runs = words.nth(1)?.parse().ok()?;
    let seconds = words.nth(2)?.parse().ok()?;
    Some((runs, seconds))
}

/// Builds the targets (`kind.directory()/<host>/release/<target>`); `run` does too, so this
/// only lets a caller build them earlier, beside other work.
pub fn build(kind: Build) -> Result<(), String> {
    if kind == Build::AddressSanitizer && !nightly_available() {
        return Err(format!(
            "--asan needs the {NIGHTLY} toolchain (rustup toolchain install {NIGHTLY})"
        ));
    }
    let triple = host_triple()?;
    let mut command = match kind {
        Build::Stable => {
            Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string()))
        }
        Build::AddressSanitizer => {
            let mut rustup = Command::new("rustup");
            // The toolchain cargo runs xtask with would otherwise win over `run nightly`.
            rustup
                .args(["run", NIGHTLY, "cargo"])
                .env_remove("RUSTUP_TOOLCHAIN")
                .env_remove("RUSTC")
                .env_remove("CARGO");
            rustup
        }
    };
    let mut flags = INSTRUMENTATION.join(" ");
    if kind == Build::AddressSanitizer {
        flags.push_str(" -Zsanitizer=address");
    }
    crate::test_runner::run_command(
        command
            .current_dir(workspace_root().join("tests/fuzz"))
            .env("RUSTFLAGS", flags)
            .env("CARGO_TARGET_DIR", kind.directory())
            .args([
                "build",
                "--quiet",
                "--release",
                "--locked",
                "--bins",
                "--target",
                &triple,
            ]),
        "cargo build of the fuzz targets",
    )
}

fn run_target(
    binary: &Path,
    target: &'static str,
    seconds: u32,
    kind: Build,
) -> Result<Report, String> {
    let scratch = kind.directory().join("corpus").join(target);
    let artifacts = kind.directory().join("artifacts").join(target);
    for dir in [&scratch, &artifacts] {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let kept = workspace_root().join("tests/fuzz/corpus").join(target);
    let out = Command::new(binary)
        .arg(&scratch)
        .arg(&kept)
        .arg(format!("-max_total_time={seconds}"))
        .arg(format!("-artifact_prefix={}/", artifacts.display()))
        .arg("-print_final_stats=1")
        .output()
        .map_err(|e| format!("{}: {e}", binary.display()))?;
    let log = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        let tail: Vec<&str> = log.lines().rev().take(30).collect();
        return Err(format!(
            "fuzz target {target} failed ({}); the input is in {}:\n{}",
            out.status,
            artifacts.display(),
            tail.into_iter().rev().collect::<Vec<_>>().join("\n")
        ));
    }
    let (runs, seconds) = parse_done(&log)
        .ok_or_else(|| format!("fuzz target {target}: no 'Done' line in its log"))?;
    Ok(Report {
        target,
        runs,
        seconds,
        asan: kind == Build::AddressSanitizer,
    })
}

/// Builds the targets, then runs each of `selected` for `seconds` from its kept corpus.
pub fn run(seconds: u32, selected: &[&'static str], kind: Build) -> Result<Vec<Report>, String> {
    build(kind)?;
    let triple = host_triple()?;
    let binaries = kind.directory().join(&triple).join("release");
    let mut reports = Vec::new();
    for &target in selected {
        let report = run_target(&binaries.join(target), target, seconds, kind)?;
        println!(
            "fuzz {}{}: {} inputs in {} s, no crash",
            report.target,
            if report.asan {
                " (AddressSanitizer)"
            } else {
                ""
            },
            report.runs,
            report.seconds
        );
        reports.push(report);
    }
    Ok(reports)
}

/// The line of the README's Robustness section for these runs.
pub fn figures_line(reports: &[Report]) -> String {
    let runs: Vec<String> = reports
        .iter()
        .map(|r| format!("{} {} inputs in {} s", r.target, r.runs, r.seconds))
        .collect();
    let how = match reports.first() {
        Some(r) if r.asan => {
            "libFuzzer with AddressSanitizer on the nightly toolchain, `cargo xtask fuzz --asan`"
        }
        _ => "libFuzzer on the stable toolchain, `cargo xtask fuzz`",
    };
    format!("Fuzzing ({how}): {}; no crash.\n", runs.join(", "))
}

#[cfg(test)]
mod tests {
    use super::parse_done;

    #[test]
    fn libfuzzer_done_line_gives_runs_and_seconds() {
        let log = "#2 INITED\n...\nDone 39424 runs in 6 second(s)\nstat::number_of_executed_units: 39424\n";
        assert_eq!(parse_done(log), Some((39424, 6)));
        assert_eq!(parse_done("crashed"), None);
    }
}
