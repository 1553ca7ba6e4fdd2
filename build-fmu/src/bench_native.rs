//! `cargo xtask bench`, what an FMU costs a native host call by call: compiles the C fixture
//! `build-fmu/bench/euler_fmu.c` (a forward-Euler FMU, the floor of a host's overhead; it
//! gets a modelDescription.xml of its own here, so that fmpy loads it too) and the native
//! host `build-fmu/bench/native_host.c` (dlopen, as a simulator does), runs the host on every
//! model's released library and on the fixture, and prints two Markdown tables: stepping
//! (ns per fmi2DoStep and evaluations per step, with the inputs unchanged and in a closed
//! loop that sets every input before each step; the runtime's share of a step is measured
//! in one process by `benches/do_step.rs`) and the lifecycle calls (FMU state get + set,
//! fmi2GetReal/fmi2SetReal per value against the fixture getting and setting as many values
//! per call, loaded into the same host process and timed next to the FMU in rounds: a ratio
//! is the median of the rounds' ratios; fmi2Instantiate + fmi2FreeInstance, resident memory
//! of the first and of each further instance, `.so` size). Goals (issue 11 item 4, issue 10
//! item 4): state get + set at most 100 ns, fmi2GetReal at most 2x the fixture per value,
//! instantiate + free under 2 us, the first instance under 64 KiB, each further one at most
//! 4 KiB. A benchmark: it asserts nothing.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_core::variables::{Causality, Variable};

use crate::workspace::{target_dir, workspace_root};

/// The fixture's model identifier and GUID (as in `euler_fmu.c`).
pub const EULER_IDENTIFIER: &str = "BenchEuler";
pub const EULER_GUID: &str = "{6b1c3b0e-0b6f-4d3c-9d8e-bench0euler}";

/// How many inputs the fixture has (`INPUTS` in `euler_fmu.c`): as many as the plant with
/// the most, so that a host sets on it as many values per call as on the FMU it is compared
/// with.
pub const EULER_INPUTS: usize = 24;

/// The fixture's value references: x and v (outputs), then the inputs u1 .. uN.
const EULER_FIRST_INPUT: usize = 2;

/// The fixture's modelDescription.xml (a bench fixture, written here rather than by
/// fmu-describe: it is not one of this runtime's models).
fn euler_model_description() -> String {
    let inputs: String = (1..=EULER_INPUTS)
        .map(|k| {
            format!(
                "    <ScalarVariable name=\"u{k}\" valueReference=\"{}\" causality=\"input\" variability=\"continuous\"><Real start=\"0\"/></ScalarVariable>\n",
                EULER_FIRST_INPUT + k - 1
            )
        })
        .collect();
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{EULER_IDENTIFIER}" guid="{EULER_GUID}"
  description="Benchmark fixture: one forward-Euler step of x' = v, v' = -4 x - 0.5 v + u1 + ... + u{EULER_INPUTS} per fmi2DoStep"
  variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{EULER_IDENTIFIER}" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="1" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
{inputs}  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="2"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"#
    )
}

/// The fixture's value references for a host that gets `outputs` and sets `inputs` values
/// per call, as it does on a plant: outputs x, v, then the inputs' values, round again when
/// more are asked for (a value reference may repeat in one call); inputs u1 .. u`inputs`.
fn euler_value_references(outputs: usize, inputs: usize) -> (String, String) {
    let readable = EULER_FIRST_INPUT + EULER_INPUTS;
    (
        value_references((0..outputs).map(|k| (k % readable) as u32)),
        value_references((0..inputs.min(EULER_INPUTS)).map(|k| (EULER_FIRST_INPUT + k) as u32)),
    )
}

fn compile(headers: &Path, source: &str, extra: &[&str], out: &Path) -> Result<(), String> {
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let status = Command::new(&compiler)
        .args(["-O2", "-std=c11", "-Wall", "-Wextra", "-Werror"])
        .arg(format!("-I{}", headers.display()))
        .arg(workspace_root().join(source))
        .args(extra)
        .arg("-o")
        .arg(out)
        .status()
        .map_err(|e| format!("{compiler}: {e}"))?;
    if !status.success() {
        return Err(format!("{compiler} {source} failed ({status})"));
    }
    Ok(())
}

/// Builds the fixture into `target/bench/euler/` (the layout of an unzipped FMU:
/// `modelDescription.xml`, `binaries/linux64/BenchEuler.so`); returns that folder.
pub fn build_euler_fmu(python: &Path) -> Result<PathBuf, String> {
    let headers = crate::header_check::official_headers(python)?;
    let dir = target_dir().join("bench/euler");
    let binaries = dir.join("binaries/linux64");
    std::fs::create_dir_all(&binaries).map_err(|e| format!("{}: {e}", binaries.display()))?;
    let library = binaries.join(format!("{EULER_IDENTIFIER}.so"));
    compile(
        &headers,
        "build-fmu/bench/euler_fmu.c",
        &["-shared", "-fPIC"],
        &library,
    )?;
    let description = dir.join("modelDescription.xml");
    std::fs::write(&description, euler_model_description())
        .map_err(|e| format!("{}: {e}", description.display()))?;
    Ok(dir)
}

/// One FMU's figures, as the native host prints them (`key=value`, the lifecycle calls'
/// `key=round1,round2,...`).
struct Figures(HashMap<String, Vec<f64>>);

impl Figures {
    fn parse(fields: &str) -> Figures {
        let values = |list: &str| list.split(',').filter_map(|v| v.parse().ok()).collect();
        Figures(
            fields
                .split_whitespace()
                .filter_map(|kv| kv.split_once('='))
                .map(|(k, v)| (k.to_string(), values(v)))
                .collect(),
        )
    }

    /// The figure, the median of its rounds (NaN when not measured).
    fn get(&self, key: &str) -> f64 {
        median(self.0.get(key).cloned().unwrap_or_default())
    }

    /// The ratio of `key` to the fixture's (`floor_` + `key`), the median of the rounds'
    /// ratios: each round timed both next to each other in one process.
    fn against_floor(&self, key: &str) -> f64 {
        let (Some(mine), Some(floor)) = (self.0.get(key), self.0.get(&format!("floor_{key}")))
        else {
            return f64::NAN;
        };
        median(mine.iter().zip(floor).map(|(a, b)| a / b).collect())
    }

    /// `value` with `decimals`, "-" for what the host did not measure (negative).
    fn show(&self, key: &str, decimals: usize) -> String {
        match self.get(key) {
            v if v.is_finite() && v >= 0.0 => format!("{v:.decimals$}"),
            _ => "-".to_string(),
        }
    }

    /// `key` as a ratio to the fixture's with as many values, with the fixture's figure;
    /// "1.0x" for the fixture itself (`compared` false).
    fn show_against_floor(&self, key: &str, compared: bool) -> String {
        if !compared {
            return "1.0x".to_string();
        }
        match (self.against_floor(key), self.get(&format!("floor_{key}"))) {
            (ratio, theirs) if ratio > 0.0 && theirs > 0.0 => format!("{ratio:.1}x ({theirs:.1})"),
            _ => "-".to_string(),
        }
    }
}

/// The median of `values` (NaN for none).
fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

/// One line of the tables: an FMU's figures (with the fixture's next to them, unless it is
/// the fixture), how many values a call gets and sets, the library's size.
struct Row {
    name: &'static str,
    figures: Figures,
    compared: bool,
    counts: (usize, usize),
    size: Option<u64>,
}

fn value_references(vrs: impl Iterator<Item = u32>) -> String {
    let list: Vec<String> = vrs.map(|vr| vr.to_string()).collect();
    if list.is_empty() {
        "-".to_string()
    } else {
        list.join(",")
    }
}

/// Runs the native host with `arguments` (`LIB GUID OUTPUTS INPUTS`, then the fixture's).
fn run_host(host: &Path, arguments: &[&std::ffi::OsStr]) -> Result<Figures, String> {
    let output = Command::new(host)
        .args(arguments)
        .output()
        .map_err(|e| format!("{}: {e}", host.display()))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let line = stdout.lines().find_map(|line| line.strip_prefix("NATIVE "));
    match line {
        Some(fields) if output.status.success() => Ok(Figures::parse(fields)),
        _ => Err(format!(
            "native_host {arguments:?}: {}{}",
            stdout,
            String::from_utf8_lossy(&output.stderr)
        )),
    }
}

/// The two tables, Markdown, with the headings the README's sections carry.
pub struct Tables {
    pub stepping: String,
    pub lifecycle: String,
}

/// The library a host loads: `binaries/linux64/<Model>.so` of the packaged `.fmu` in
/// `fmu_dir`, extracted into `target/bench/libraries/`.
fn shipped_library(fmu_dir: &Path, name: &str) -> Result<PathBuf, String> {
    let fmu = fmu_dir.join(format!("{name}.fmu"));
    let file = std::fs::File::open(&fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut archive = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let inner = format!("binaries/linux64/{name}.so");
    let mut entry = archive
        .by_name(&inner)
        .map_err(|e| format!("{}: {inner}: {e}", fmu.display()))?;
    let dir = target_dir().join("bench/libraries");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let library = dir.join(format!("{name}.so"));
    let mut out =
        std::fs::File::create(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    std::io::copy(&mut entry, &mut out).map_err(|e| format!("{}: {e}", library.display()))?;
    Ok(library)
}

/// Runs the native host on every packaged model's library (from the `.fmu` files in
/// `fmu_dir`), each with the fixture in `euler` (from [`build_euler_fmu`]) getting and setting
/// as many values per call in the same process, and on the fixture alone.
pub fn run(python: &Path, fmu_dir: &Path, euler: &Path) -> Result<Tables, String> {
    let headers = crate::header_check::official_headers(python)?;
    let host = target_dir().join("bench/native_host");
    compile(&headers, "build-fmu/bench/native_host.c", &["-ldl"], &host)?;
    let fixture_library = euler.join(format!("binaries/linux64/{EULER_IDENTIFIER}.so"));
    let fixture = [
        fixture_library.as_os_str(),
        EULER_GUID.as_ref(),
        "0,1".as_ref(),
        "2".as_ref(),
    ];
    let mut rows = vec![Row {
        name: "C fixture (forward Euler)",
        figures: run_host(&host, &fixture)?,
        compared: false,
        counts: (2, 1),
        size: std::fs::metadata(&fixture_library).map(|m| m.len()).ok(),
    }];
    for model in crate::models::shipped() {
        let library = shipped_library(fmu_dir, model.name())?;
        let (_, guid) = (model.model_description)();
        let variables: Vec<Variable> = Variable::all(&model.declaration).collect();
        let outputs: Vec<u32> = variables
            .iter()
            .filter(|v| v.is_real() && v.causality == Causality::Output)
            .map(|v| v.value_reference)
            .collect();
        let inputs: Vec<u32> = variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .map(|v| v.value_reference)
            .collect();
        let (output_vrs, input_vrs) = (
            value_references(outputs.iter().copied()),
            value_references(inputs.iter().copied()),
        );
        // The fixture getting and setting as many values per call, in the same process.
        let (fixture_outputs, fixture_inputs) = euler_value_references(outputs.len(), inputs.len());
        let arguments = [
            library.as_os_str(),
            guid.as_ref(),
            output_vrs.as_ref(),
            input_vrs.as_ref(),
            fixture[0],
            fixture[1],
            fixture_outputs.as_ref(),
            fixture_inputs.as_ref(),
        ];
        let size = std::fs::metadata(&library)
            .map_err(|e| format!("{}: {e}", library.display()))?
            .len();
        rows.push(Row {
            name: model.name(),
            figures: run_host(&host, &arguments)?,
            compared: true,
            counts: (outputs.len(), inputs.len()),
            size: Some(size),
        });
    }
    let mut stepping = String::from(
        "| FMU | inputs unchanged: fmi2DoStep(1 ms) [ns] | RHS evaluations per step | closed loop: fmi2SetReal(every input) + fmi2DoStep [ns] | of it fmi2SetReal [ns] | RHS evaluations per step |\n\
         |---|---:|---:|---:|---:|---:|\n",
    );
    let mut lifecycle = String::from(
        "| FMU | fmi2GetFMUstate + fmi2SetFMUstate [ns] | values got / set per call | fmi2GetReal per value [ns] | vs the C fixture (its ns) | fmi2SetReal per value [ns] | vs the C fixture (its ns) | fmi2Instantiate + fmi2FreeInstance [ns] (wall) | first instance [KiB] (heap) | each further instance [B] (heap) | .so [KiB] |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for row in &rows {
        let (name, f, input_count) = (row.name, &row.figures, row.counts.1);
        // fmi2SetReal's own time per call (from the lifecycle loop's time per value).
        let set_ns = f.get("set_real_ns") * input_count as f64;
        stepping += &format!(
            "| {name} | {} | {} | {} | {} | {} |\n",
            f.show("do_step_ns", 0),
            f.show("evaluations_per_step", 2),
            f.show("do_step_set_ns", 0),
            if input_count > 0 && set_ns >= 0.0 {
                format!("{set_ns:.0}")
            } else {
                "-".to_string()
            },
            f.show("evaluations_per_step_set", 2),
        );
        lifecycle += &format!(
            "| {name} | {} | {} / {} | {} | {} | {} | {} | {} ({}) | {} ({}) | {} ({}) | {} |\n",
            f.show("state_ns", 0),
            row.counts.0,
            row.counts.1,
            f.show("get_real_ns", 1),
            f.show_against_floor("get_real_ns", row.compared),
            f.show("set_real_ns", 1),
            f.show_against_floor("set_real_ns", row.compared),
            f.show("instantiate_ns", 0),
            f.show("instantiate_wall_ns", 0),
            f.show("first_rss_kib", 0),
            f.show("first_anonymous_kib", 0),
            f.show("instance_bytes", 0),
            f.show("instance_anonymous_bytes", 0),
            row.size.map_or("-".to_string(), |s| (s / 1024).to_string()),
        );
    }
    Ok(Tables {
        stepping,
        lifecycle,
    })
}

#[cfg(test)]
mod tests {
    use super::{median, Figures};

    #[test]
    fn a_ratio_to_the_fixture_is_the_median_of_the_rounds_ratios() {
        // The second round ran 3x slower, the FMU and the fixture alike: its ratio is 2 too.
        let f = Figures::parse(
            "do_step_ns=12.5 get_real_ns=2,6,3 floor_get_real_ns=1,3,3 set_real_ns=4,1,2",
        );
        assert_eq!(f.get("do_step_ns"), 12.5);
        assert_eq!(f.get("get_real_ns"), 3.0);
        // Of the medians it would be 3 / 3.
        assert_eq!(f.against_floor("get_real_ns"), 2.0);
        assert_eq!(f.show_against_floor("get_real_ns", true), "2.0x (3.0)");
        assert_eq!(f.show_against_floor("get_real_ns", false), "1.0x");
        // Not measured: no fixture's figure, no figure at all.
        assert!(f.against_floor("set_real_ns").is_nan());
        assert_eq!(f.show_against_floor("set_real_ns", true), "-");
        assert_eq!(f.show("state_ns", 0), "-");
        assert!(median(Vec::new()).is_nan());
    }
}
