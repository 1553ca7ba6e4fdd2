//! `cargo xtask bench`: what the FMUs cost. Prints Markdown tables and asserts nothing
//! (`--only PART,...` runs some of the parts):
//!
//! 1. `accuracy`: per model and tolerance, right-hand-side evaluations, wall time and achieved
//!    error for 10 s simulated, through the packaged FMU in fmpy, next to scipy's DOP853 and
//!    RK45 on the same equations (`tests/support/bench_solvers.py`);
//! 2. `do-step`: nanoseconds per `fmi2DoStep` at h = 1 ms for each solver, through each
//!    model's C entry points linked from its rlib into the bench binary `benches/do_step.rs`
//!    (so that Python's call overhead is not measured); what the FMU's own floating-point
//!    environment adds to a call when the host has enabled floating-point traps; and the
//!    runtime's share of `fmi2DoStep` beyond the bare evaluations of the equations, the step
//!    and the evaluations timed next to each other in that process
//!    (`fmu_host::runtime_share`);
//! 3. `native`: the native dlopen host on every library and on the C fixture (a forward-Euler
//!    FMU, the floor): stepping with evaluations per step, and the lifecycle calls against
//!    the fixture in the same process (`bench_native.rs`);
//! 4. `host-loop`: fmpy's `FMU2Slave` loop of 100 000 x doStep(1 ms) with each plant against
//!    the C fixture, as ratios from alternating runs (`tests/support/bench_host_loop.py`);
//! 5. `sweeps`: sweep throughput of `python/fmu_sweep`, serially and on two dask workers
//!    (`sweeps.rs`).
//!
//! With `--update-readme` the tables go into the README's generated sections (wall times:
//! not compared by the test run).

use std::process::Command;

use crate::cli::BenchPart;
use crate::models;
use crate::test_runner::{cargo, python_environment, run_command};
use crate::workspace::{target_dir, workspace_root};

pub fn run(update_readme: bool, only: &[BenchPart]) -> Result<(), String> {
    let wanted = |part: BenchPart| only.is_empty() || only.contains(&part);
    let root = workspace_root();
    let fmu_dir = target_dir().join("fmu");
    let build = fmu_packager::toolchain::Build::select(false);
    crate::package(&models::shipped(), &fmu_dir, &build)?;
    let python = python_environment(&root)?;
    if wanted(BenchPart::Accuracy) {
        println!("\nAccuracy per cost, 10 s simulated (`tests/support/bench_solvers.py`):\n");
        run_command(
            Command::new(&python)
                .current_dir(root.join("tests/support"))
                .env("FMU_DIR", &fmu_dir)
                .arg("bench_solvers.py")
                .args(update_readme.then_some("--update-readme")),
            "python tests/support/bench_solvers.py",
        )?;
    }
    if wanted(BenchPart::DoStep) {
        let share = do_step_benches()?;
        let label = measured_label(&python)?;
        println!(
            "\nThe runtime's share of fmi2DoStep beyond the bare evaluations of the equations, timed \
             next to them in one process (`benches/do_step.rs`, `fmu_host::runtime_share`; thread CPU \
             time, medians of the rounds):\n"
        );
        println!("{share}\n{label}");
        if update_readme {
            write_section(
                &python,
                "bench-runtime-share",
                &format!("{share}\n{label}\n"),
            )?;
        }
    }
    let euler = crate::bench_native::build_euler_fmu(&python)?;
    if wanted(BenchPart::Native) {
        let tables = crate::bench_native::run(&python, &fmu_dir, &euler)?;
        let label = measured_label(&python)?;
        println!(
            "\nStepping natively (`build-fmu/bench/native_host.c`, dlopen; thread CPU time, medians; \
             fmi2SetReal's part is its time per value in the lifecycle table times the inputs):\n"
        );
        println!("{}", tables.stepping);
        println!(
            "The lifecycle calls natively (same host; CPU time unless marked wall; against the C fixture \
             in the same process, medians of the rounds' ratios):\n"
        );
        println!("{}\n{label}", tables.lifecycle);
        if update_readme {
            write_section(
                &python,
                "bench-native-stepping",
                &format!("{}\n{label}\n", tables.stepping),
            )?;
            write_section(
                &python,
                "bench-native-lifecycle",
                &format!("{}\n{label}\n", tables.lifecycle),
            )?;
        }
    }
    if wanted(BenchPart::HostLoop) {
        println!(
            "\nfmpy's FMU2Slave loop against the C fixture (`tests/support/bench_host_loop.py`):\n"
        );
        run_command(
            Command::new(&python)
                .current_dir(root.join("tests/support"))
                .env("FMU_DIR", &fmu_dir)
                .env("EULER_DIR", &euler)
                .arg("bench_host_loop.py")
                .args(update_readme.then_some("--update-readme")),
            "python tests/support/bench_host_loop.py",
        )?;
    }
    if wanted(BenchPart::Sweeps) {
        let ssp_dir = target_dir().join("ssp");
        let systems: Vec<&'static crate::systems::System> =
            crate::systems::SYSTEMS.iter().collect();
        crate::write_systems(&systems, &fmu_dir, &ssp_dir)?;
        crate::sweeps::bench(&root, &python, &fmu_dir, &ssp_dir, update_readme)?;
    }
    Ok(())
}

/// Runs every model's `benches/do_step.rs` and prints its tables; returns the table of the
/// runtime's share of each model with states (`SHARE` lines), Markdown.
fn do_step_benches() -> Result<String, String> {
    let mut rows = Vec::new();
    let mut environment_rows = Vec::new();
    let mut share = String::from(
        "| FMU | inputs | fmi2DoStep(1 ms) [ns] | RHS evaluations per step | bare derivatives [ns] | bare outputs [ns] | runtime's share (outputs counted as its work) | runtime's share (outputs counted as the model's) |\n\
         |---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for model in models::shipped() {
        let output = cargo()
            .args([
                "bench",
                "--quiet",
                "--package",
                model.package,
                "--bench",
                "do_step",
            ])
            .output()
            .map_err(|e| format!("cargo bench: could not start: {e}"))?;
        if !output.status.success() {
            return Err(format!(
                "cargo bench --package {} failed ({}):\n{}",
                model.package,
                output.status,
                String::from_utf8_lossy(&output.stderr)
            ));
        }
        let stdout = String::from_utf8_lossy(&output.stdout);
        rows.extend(
            stdout
                .lines()
                .filter_map(|line| line.strip_prefix("DO_STEP "))
                .map(|fields| fields.split_whitespace().collect::<Vec<_>>().join(" | ")),
        );
        environment_rows.extend(stdout.lines().filter_map(environment_row));
        share.extend(stdout.lines().filter_map(share_row));
    }
    println!("\nOne fmi2DoStep at h = 1 ms, 10 s from the start values, median of 5 runs (`benches/do_step.rs`):\n");
    println!("| model | solver | tolerance | ns per fmi2DoStep | RHS evaluations per step |");
    println!("|---|---|---|---:|---:|");
    for row in rows {
        println!("| {row} |");
    }
    println!(
        "\nThe FMU's own floating-point environment (`fmu_core::fenv`): what it adds to a call when the \
         host has enabled floating-point traps, against one fmi2DoStep at h = 1 ms with the default solver \
         (`benches/do_step.rs`):\n"
    );
    println!("| model | ns per fmi2DoStep | ns per MXCSR read, replace and restore | its share of a step |");
    println!("|---|---:|---:|---:|");
    for row in environment_rows {
        println!("| {row} |");
    }
    Ok(share)
}

/// The label of wall-time figures (machine, day, load), from `readme_figures.py`.
fn measured_label(python: &std::path::Path) -> Result<String, String> {
    let output = Command::new(python)
        .current_dir(workspace_root().join("tests/support"))
        .args([
            "-c",
            "import os, readme_figures; print(readme_figures.measured_label(), \
             'Load average at the end of the run: ' + ', '.join(f'{x:.1f}' for x in os.getloadavg()) + '.')",
        ])
        .output()
        .map_err(|e| format!("{}: {e}", python.display()))?;
    Ok(String::from_utf8_lossy(&output.stdout).trim().to_string())
}

/// Writes one generated section of the README (`readme_figures.py write`).
fn write_section(python: &std::path::Path, name: &str, body: &str) -> Result<(), String> {
    let dir = target_dir().join("bench");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let file = dir.join(format!("{name}.md"));
    std::fs::write(&file, body).map_err(|e| format!("{}: {e}", file.display()))?;
    run_command(
        Command::new(python)
            .current_dir(workspace_root().join("tests/support"))
            .arg("readme_figures.py")
            .arg("write")
            .arg(name)
            .arg(&file),
        "python tests/support/readme_figures.py write",
    )?;
    println!("wrote the section figures:{name} of README.md");
    Ok(())
}

/// A `SHARE model run step evaluations derivatives outputs share share_beyond_outputs` line
/// (`fmu_host::runtime_share`) as a table row, shares in percent.
fn share_row(line: &str) -> Option<String> {
    let fields: Vec<&str> = line.strip_prefix("SHARE ")?.split_whitespace().collect();
    let [model, run, figures @ ..] = &fields[..] else {
        return None;
    };
    let numbers: Vec<f64> = figures
        .iter()
        .map(|f| f.parse().ok())
        .collect::<Option<_>>()?;
    let [step, evaluations, derivatives, outputs, share, beyond_outputs] = numbers[..] else {
        return None;
    };
    let inputs = match *run {
        "closed-loop" => "set before every step",
        _ => "unchanged",
    };
    Some(format!(
        "| {model} | {inputs} | {step:.0} | {evaluations:.2} | {derivatives:.1} | {outputs:.1} | {:.0} % | {:.0} % |\n",
        100.0 * share,
        100.0 * beyond_outputs
    ))
}

/// A `FENV model step switch` line as a table row with the ratio.
fn environment_row(line: &str) -> Option<String> {
    let fields: Vec<&str> = line.strip_prefix("FENV ")?.split_whitespace().collect();
    let [model, step, switch] = fields[..] else {
        return None;
    };
    let (step, switch): (f64, f64) = (step.parse().ok()?, switch.parse().ok()?);
    Some(format!(
        "{model} | {step:.0} | {switch:.1} | {:.2} %",
        100.0 * switch / step
    ))
}

#[cfg(test)]
mod tests {
    use super::share_row;

    #[test]
    fn a_share_line_becomes_a_row_in_percent() {
        let line = "SHARE Quadrotor closed-loop 397.2 3.000 54.04 12.50 0.5700 0.5385";
        assert_eq!(
            share_row(line).as_deref(),
            Some(
                "| Quadrotor | set before every step | 397 | 3.00 | 54.0 | 12.5 | 57 % | 54 % |\n"
            )
        );
        assert_eq!(
            share_row("SHARE Quadrotor unchanged 99 0.01 57 12 x 0.9"),
            None
        );
        assert_eq!(share_row("FENV Quadrotor 99 6.1"), None);
    }
}
