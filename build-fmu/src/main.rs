//! `cargo xtask`: the project's build automation.
//!
//! - `package-fmus [--model NAME] [--out DIR] [--native]`: build every model for glibc 2.17
//!   (cargo-zigbuild and Zig, installed into `target/tools/` the first time) and write its
//!   `.fmu`; `--native` builds with plain cargo for this machine's glibc; `--test-models`
//!   builds the test-only models of `tests/models/` instead.
//! - `update-model-descriptions`: rewrite the checked-in `modelDescription/*.xml` after an
//!   intended interface change (a test fails while they differ from what a build generates).
//! - `package-systems [--system NAME] [--out DIR]`: the FMUs of each closed loop, then its
//!   SSP archive and OSP folder (`target/ssp/`).
//! - `fuzz [--seconds N] [TARGET...]`: the libFuzzer targets of `tests/fuzz/`, a bounded run each.
//! - `test`: every test of the project: the crates' unit tests, then the packaged FMUs and
//!   systems through third-party hosts in a Python virtual environment it creates itself,
//!   then a bounded fuzzing run.
//! - `bench`: accuracy per cost of the solvers inside `fmi2DoStep` against scipy, the time
//!   of one `fmi2DoStep`, and what an instance costs a native host (`.so` size,
//!   fmi2Instantiate + fmi2FreeInstance, first-instance RSS); prints tables, asserts nothing.
//! - `plot [SYSTEM ...]`: runs each closed loop in libcosim and writes `docs/img/<System>.png`.

mod bench;
mod bench_instantiate;
mod docs;
mod elf;
mod fuzz;
mod models;
mod old_distro;
mod package;
mod ssp;
mod systems;
mod test_runner;
mod toolchain;

use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage: cargo xtask <command>\n\
  package-fmus [--model NAME] [--out DIR]   build the models for glibc 2.17 and write target/fmu/<Model>.fmu\n\
  package-fmus --native                     the same with plain cargo, for this machine's glibc\n\
  package-fmus --test-models [--out DIR]    the test-only models, into target/fmu-test/\n\
  package-systems [--system NAME] [--out DIR]  the closed loops' FMUs, then target/ssp/<System>.ssp and\n\
                                            target/ssp/<System>/OspSystemStructure.xml\n\
  update-model-descriptions                 rewrite modelDescription/*.xml from the declarations\n\
  fuzz [--seconds N] [TARGET...]            run the fuzz targets of fuzz/ for N s each (default 10)\n\
  test                                      run every test (unit tests, then the FMUs and systems through fmpy, libcosim, Ecos)\n\
  bench                                     solver accuracy per cost against scipy, ns per fmi2DoStep, instantiate/free and .so size\n\
  plot [SYSTEM ...]                         run the closed loops in libcosim, write docs/img/<System>.png";

struct PackageArgs {
    models: Vec<&'static models::Entry>,
    out: PathBuf,
    native: bool,
}

fn parse_package_args(args: &[String]) -> Result<PackageArgs, String> {
    let mut selected = Vec::new();
    let mut out = package::target_dir().join("fmu");
    let mut native = false;
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--native" => native = true,
            "--model" => {
                let name = it.next().ok_or("--model needs a model name")?;
                let entry = models::find(name).ok_or_else(|| {
                    let known: Vec<&str> = models::MODELS.iter().map(|m| m.name()).collect();
                    format!(
                        "no model named '{name}'; the models are {}",
                        known.join(", ")
                    )
                })?;
                selected.push(entry);
            }
            "--out" => out = PathBuf::from(it.next().ok_or("--out needs a directory")?),
            "--test-models" => {
                selected.extend(models::TEST_MODELS.iter());
                if out == package::target_dir().join("fmu") {
                    out = package::target_dir().join("fmu-test");
                }
            }
            other => return Err(format!("unknown argument '{other}'\n{USAGE}")),
        }
    }
    if selected.is_empty() {
        selected = models::MODELS.iter().collect();
    }
    Ok(PackageArgs {
        models: selected,
        out,
        native,
    })
}

fn update_model_descriptions() -> Result<(), String> {
    let dir = package::workspace_root().join("modelDescription");
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    for model in models::MODELS {
        let path = dir.join(format!("{}.xml", model.name()));
        std::fs::write(&path, (model.model_description)().0)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn parse_system_args(args: &[String]) -> Result<(Vec<&'static systems::System>, PathBuf), String> {
    let mut selected = Vec::new();
    let mut out = package::target_dir().join("ssp");
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--system" => {
                let name = it.next().ok_or("--system needs a system name")?;
                selected.push(find_system(name)?);
            }
            "--out" => out = PathBuf::from(it.next().ok_or("--out needs a directory")?),
            other => return Err(format!("unknown argument '{other}'\n{USAGE}")),
        }
    }
    if selected.is_empty() {
        selected = systems::SYSTEMS.iter().collect();
    }
    Ok((selected, out))
}

fn find_system(name: &str) -> Result<&'static systems::System, String> {
    systems::find(name).ok_or_else(|| {
        let known: Vec<&str> = systems::SYSTEMS.iter().map(|s| s.name).collect();
        format!(
            "no system named '{name}'; the systems are {}",
            known.join(", ")
        )
    })
}

/// Packages the FMUs the systems use into `target/fmu`, then writes the system files.
pub fn package_systems(
    selected: &[&'static systems::System],
    out: &std::path::Path,
) -> Result<(), String> {
    let mut needed: Vec<&'static models::Entry> = Vec::new();
    for system in selected {
        for r in system.resolve()? {
            if !needed.iter().any(|m| m.name() == r.model.name()) {
                needed.push(r.model);
            }
        }
    }
    let fmu_dir = package::target_dir().join("fmu");
    package::package(&needed, &fmu_dir, &toolchain::Build::select(false)?)?;
    write_systems(selected, &fmu_dir, out)
}

pub fn write_systems(
    selected: &[&'static systems::System],
    fmu_dir: &std::path::Path,
    out: &std::path::Path,
) -> Result<(), String> {
    for system in selected {
        ssp::write(system, fmu_dir, out)?;
    }
    Ok(())
}

fn run(args: &[String]) -> Result<(), String> {
    match args.first().map(String::as_str) {
        Some("package-fmus") => {
            let a = parse_package_args(&args[1..])?;
            let build = toolchain::Build::select(a.native)?;
            package::package(&a.models, &a.out, &build).map(|_| ())
        }
        Some("package-systems") => {
            let (selected, out) = parse_system_args(&args[1..])?;
            package_systems(&selected, &out)
        }
        Some("update-model-descriptions") => update_model_descriptions(),
        Some("fuzz") => fuzz::run(&args[1..]).map(|_| ()),
        Some("test") => test_runner::run(&args[1..]),
        Some("bench") => bench::run(),
        Some("plot") => {
            let selected = args[1..]
                .iter()
                .map(|name| find_system(name))
                .collect::<Result<Vec<_>, _>>()?;
            test_runner::plot(&selected)
        }
        Some(other) => Err(format!("unknown command '{other}'\n{USAGE}")),
        None => Err(USAGE.to_string()),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests;
