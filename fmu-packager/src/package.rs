//! Packaging (`cargo xtask package-fmus`, `cargo fmu package`): builds each model's cdylib in release mode (for glibc 2.17, or
//! natively: `toolchain.rs`), checks what the binary needs (`elf.rs`) and zips it with its
//! generated modelDescription.xml and documentation into `<out>/<ModelName>.fmu`. Entries are
//! sorted and carry a fixed timestamp, so two runs give byte-identical archives. The same
//! library, which exports both standards' functions, also goes into the FMI 3.0 FMU
//! `<out>/fmi3/<ModelName>.fmu` with the FMI 3.0 description. A library that does not export
//! the 44 FMI 2.0 functions and the 75 FMI 3.0 functions as a host needs them is refused.

use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;

use crate::docs::Platform;
use crate::entry::Entry;
use crate::project::Project;
use crate::toolchain::Build;
use crate::{docs, elf};

/// Builds the given models' release cdylibs; returns the folder holding them. Each library
/// gets its dependency table (`fmi3GetVariableDependencies`) computed here, from the same
/// ModelStructure as its FMI 3.0 description, in the environment variable its
/// `export_fmi3!` reads when it is compiled (named after the library's crate name).
pub fn build_release(
    models: &[&Entry],
    build: &Build,
    project: &Project,
) -> Result<PathBuf, String> {
    let mut command = build.release_command(project)?;
    for model in models {
        command.args(["--package", model.package]);
        let variable = format!(
            "{}{}",
            fmu_core::variable_dependencies::ENV_PREFIX,
            model.library
        );
        let table = fmu_core::variable_dependencies::format(&(model.variable_dependencies)());
        command.env(variable, table);
    }
    let packages: Vec<&str> = models.iter().map(|m| m.package).collect();
    let status = command
        .status()
        .map_err(|e| format!("could not run the release build: {e}"))?;
    if !status.success() {
        return Err(format!("release build of {packages:?} failed ({status})"));
    }
    Ok(build.release_dir(project))
}

/// The bytes of the .fmu archive of one model, from its built library.
pub fn fmu_bytes(model: &Entry, library: &[u8], platform: &Platform) -> Result<Vec<u8>, String> {
    let (xml, _guid) = (model.model_description)();
    let files: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".to_string(), xml.into_bytes()),
        (
            format!("binaries/linux64/{}.so", model.name()),
            library.to_vec(),
        ),
        (
            "documentation/index.html".to_string(),
            docs::index_html(&model.declaration, platform).into_bytes(),
        ),
    ];
    zip_archive(files)
}

/// The bytes of the FMI 3.0 .fmu archive of one model: the same library, under FMI 3.0's
/// platform folder `binaries/x86_64-linux/`.
pub fn fmu3_bytes(model: &Entry, library: &[u8], platform: &Platform) -> Result<Vec<u8>, String> {
    let (_, token) = (model.model_description)();
    let files: Vec<(String, Vec<u8>)> = vec![
        (
            "modelDescription.xml".to_string(),
            (model.model_description_fmi3)().into_bytes(),
        ),
        (
            format!("binaries/x86_64-linux/{}.so", model.name()),
            library.to_vec(),
        ),
        (
            "documentation/index.html".to_string(),
            docs::index_html_fmi3(&model.declaration, platform, &token).into_bytes(),
        ),
    ];
    zip_archive(files)
}

/// A zip archive of the files, sorted by name, with a fixed timestamp: the same files always
/// give the same bytes. Shared libraries are executable.
pub fn zip_archive(mut files: Vec<(String, Vec<u8>)>) -> Result<Vec<u8>, String> {
    files.sort_by(|a, b| a.0.cmp(&b.0));
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    for (name, bytes) in &files {
        let permissions = if name.ends_with(".so") { 0o755 } else { 0o644 };
        let options = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(permissions);
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("zip {name}: {e}"))?;
        zip.write_all(bytes)
            .map_err(|e| format!("zip {name}: {e}"))?;
    }
    let cursor = zip.finish().map_err(|e| format!("zip: {e}"))?;
    Ok(cursor.into_inner())
}

/// The 44 functions every FMU binary exports, from fmu-core's table.
pub fn fmi2_function_names() -> Vec<&'static str> {
    fmu_core::fmi2_api::SIGNATURES
        .iter()
        .map(|s| s.name)
        .collect()
}

/// The 75 FMI 3.0 functions every FMU binary exports too, from fmu-core's FMI 3.0 table.
pub fn fmi3_function_names() -> Vec<&'static str> {
    fmu_core::fmi3_api::SIGNATURES
        .iter()
        .map(|s| s.name)
        .collect()
}

/// The archive of each model, `<out>/<Model>.fmu`. The earlier archive of every selected model
/// is removed first and each new one is written under a temporary name and renamed when it
/// is complete, so after a failure no `.fmu` from an earlier build is left to be simulated by
/// mistake; the error says which models have none.
pub fn package(
    models: &[&Entry],
    out: &Path,
    build: &Build,
    project: &Project,
) -> Result<Vec<PathBuf>, String> {
    let names: Vec<&str> = models.iter().map(|m| m.name()).collect();
    remove_earlier(&names, out)?;
    package_into(models, out, build, project).map_err(|error| missing_after(&error, &names, out))
}

/// Removes the earlier archives (FMI 2.0 and 3.0, complete or partial) of the named models.
pub fn remove_earlier(names: &[&str], out: &Path) -> Result<(), String> {
    for name in names {
        for folder in [out.to_path_buf(), out.join("fmi3")] {
            remove_file_if_present(&fmu_path(&folder, name))?;
            remove_file_if_present(&partial_path(&folder, name))?;
        }
    }
    Ok(())
}

/// The error of a failed packaging, with the models that have no archive in `out` now.
pub fn missing_after(error: &str, names: &[&str], out: &Path) -> String {
    let missing: Vec<&str> = names
        .iter()
        .filter(|name| !fmu_path(out, name).exists())
        .copied()
        .collect();
    format!(
        "{error}\nno .fmu of {} is in {} now (an earlier build's was removed, so that it is not simulated by mistake)",
        missing.join(", "),
        out.display()
    )
}

fn fmu_path(out: &Path, name: &str) -> PathBuf {
    out.join(format!("{name}.fmu"))
}

/// Where an archive is written before it is complete.
fn partial_path(out: &Path, name: &str) -> PathBuf {
    out.join(format!(".{name}.fmu.partial"))
}

fn remove_file_if_present(path: &Path) -> Result<(), String> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("cannot remove the earlier {}: {e}", path.display())),
    }
}

/// Writes `bytes` under a temporary name beside `path`, then renames it to `path`.
fn write_whole(path: &Path, partial: &Path, bytes: &[u8]) -> Result<(), String> {
    std::fs::write(partial, bytes)
        .and_then(|()| std::fs::rename(partial, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(partial);
            format!("cannot write {}: {e}", path.display())
        })
}

fn package_into(
    models: &[&Entry],
    out: &Path,
    build: &Build,
    project: &Project,
) -> Result<Vec<PathBuf>, String> {
    for model in models {
        model
            .declaration
            .check()
            .map_err(|e| format!("{}: {e}", model.name()))?;
    }
    let release = build_release(models, build, project)?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut written = Vec::new();
    for model in models {
        let library_path = release.join(model.library_file());
        let library = build.library(&library_path)?;
        let report = checked_report(&library, build)
            .map_err(|e| format!("{}: {e}", library_path.display()))?;
        let mut needed = fmi2_function_names();
        needed.extend(fmi3_function_names());
        elf::check_exports(&library, &needed).map_err(|e| {
            format!(
                "{} is not an FMU binary of {}: {e}",
                library_path.display(),
                model.name()
            )
        })?;
        let platform = Platform {
            glibc_floor: build.glibc_floor(),
            report: &report,
        };
        let path = fmu_path(out, model.name());
        write_whole(
            &path,
            &partial_path(out, model.name()),
            &fmu_bytes(model, &library, &platform)?,
        )?;
        println!(
            "wrote {} ({} KiB binary; {}; {})",
            path.display(),
            library.len() / 1024,
            report.summary(),
            match build.glibc_floor() {
                Some(floor) => format!("within the glibc {floor} floor"),
                None => "native build, no glibc floor checked".to_string(),
            }
        );
        written.push(path);
        let fmi3 = out.join("fmi3");
        std::fs::create_dir_all(&fmi3)
            .map_err(|e| format!("cannot create {}: {e}", fmi3.display()))?;
        let path = fmu_path(&fmi3, model.name());
        write_whole(
            &path,
            &partial_path(&fmi3, model.name()),
            &fmu3_bytes(model, &library, &platform)?,
        )?;
        println!("wrote {} (FMI 3.0)", path.display());
    }
    Ok(written)
}

/// The binary's needs, refused when the build promises a glibc floor they exceed.
fn checked_report(library: &[u8], build: &Build) -> Result<elf::Report, String> {
    let report = elf::report(library)?;
    if let Some(floor) = build.glibc_floor() {
        report.check_floor(floor)?;
    }
    Ok(report)
}
