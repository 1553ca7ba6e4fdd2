//! `cargo xtask bench`, what an FMU costs a native host call by call: compiles the C fixture
//! `build-fmu/bench/euler_fmu.c` (a forward-Euler FMU, the floor of a host's overhead; it
//! gets a modelDescription.xml of its own here, so that fmpy loads it too) and the native
//! host `build-fmu/bench/native_host.c` (dlopen, as a simulator does), runs the host on every
//! model's released library and on the fixture, and prints two Markdown tables: stepping
//! (ns per fmi2DoStep, evaluations per step, the runtime's share beyond its right-hand-side
//! evaluations, with the inputs unchanged and in a closed loop that sets every input before
//! each step; issue 11 item 3: at most 25 % in the closed loop) and the lifecycle calls (FMU
//! state get + set, fmi2GetReal/fmi2SetReal per value against the fixture getting and setting
//! as many values per call, run next to each model in 3 rounds, fmi2Instantiate + fmi2FreeInstance,
//! resident memory of the first and of each further instance, `.so` size). Goals (issue 11 item 4, issue 10 item 4): state get + set at most
//! 100 ns, fmi2GetReal at most 2x the fixture per value, instantiate + free under 2 us, the
//! first instance under 64 KiB, each further one at most 4 KiB. A benchmark: it asserts
//! nothing.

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

/// One bare right-hand-side evaluation [ns] on the states of the native host's two runs:
/// with the inputs unchanged, and set before every step (`benches/do_step.rs`).
#[derive(Clone, Copy, Debug)]
pub struct Bare {
    pub unchanged: f64,
    pub closed_loop: f64,
}

/// The runtime's share of a step of `step_ns` beyond `evaluations` of `bare_ns` each, "-"
/// without a bare cost or a step.
fn runtime_share(step_ns: f64, evaluations: f64, bare_ns: Option<f64>) -> String {
    match bare_ns {
        Some(bare) if step_ns > 0.0 && evaluations >= 0.0 => {
            format!("{:.0} %", 100.0 * (step_ns - evaluations * bare) / step_ns)
        }
        _ => "-".to_string(),
    }
}

/// One FMU's figures, as the native host prints them (`key=value`).
struct Figures(HashMap<String, f64>);

impl Figures {
    fn get(&self, key: &str) -> f64 {
        self.0.get(key).copied().unwrap_or(f64::NAN)
    }

    /// Each figure's median over `runs`.
    fn median(runs: &[Figures]) -> Figures {
        let keys = runs.iter().flat_map(|run| run.0.keys()).cloned();
        Figures(
            keys.map(|key| {
                let value = median(runs.iter().map(|run| run.get(&key)).collect());
                (key, value)
            })
            .collect(),
        )
    }

    /// `value` with `decimals`, "-" for what the host did not measure (negative).
    fn show(&self, key: &str, decimals: usize) -> String {
        match self.get(key) {
            v if v.is_finite() && v >= 0.0 => format!("{v:.decimals$}"),
            _ => "-".to_string(),
        }
    }
}

/// Rounds of each model's runs, the fixture's next to each (the machine's speed changes
/// between processes): figures are medians of the rounds, ratios medians of the rounds'.
const ROUNDS: usize = 3;

/// The figures compared with the fixture's, as [`Row::ratios`] holds them.
const RATIOS: [&str; 2] = ["get_real_ns", "set_real_ns"];

/// The median of `values` (NaN for none).
fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

/// One line of the tables: an FMU's figures, the fixture's with as many values per call
/// (`None` for the fixture itself), how many values a call gets and sets, the library's
/// size and the bare evaluation of its equations.
struct Row {
    name: &'static str,
    figures: Figures,
    floor: Option<Figures>,
    /// Of fmi2GetReal and fmi2SetReal per value: the median of the rounds' ratios to the
    /// fixture.
    ratios: [f64; 2],
    counts: (usize, usize),
    size: Option<u64>,
    bare: Option<Bare>,
}

impl Row {
    /// `key` as a ratio to the fixture's with as many values, with the fixture's figure.
    fn against_floor(&self, key: &str) -> String {
        let Some(floor) = &self.floor else {
            return "1.0x".to_string();
        };
        let ratio = RATIOS
            .iter()
            .position(|k| *k == key)
            .map_or(f64::NAN, |i| self.ratios[i]);
        match floor.get(key) {
            theirs if ratio > 0.0 && theirs > 0.0 => format!("{ratio:.1}x ({theirs:.1})"),
            _ => "-".to_string(),
        }
    }
}

fn value_references(vrs: impl Iterator<Item = u32>) -> String {
    let list: Vec<String> = vrs.map(|vr| vr.to_string()).collect();
    if list.is_empty() {
        "-".to_string()
    } else {
        list.join(",")
    }
}

fn run_host(
    host: &Path,
    library: &Path,
    guid: &str,
    outputs: &str,
    inputs: &str,
) -> Result<Figures, String> {
    let output = Command::new(host)
        .args([
            library.as_os_str(),
            guid.as_ref(),
            outputs.as_ref(),
            inputs.as_ref(),
        ])
        .output()
        .map_err(|e| format!("{}: {e}", host.display()))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let line = stdout.lines().find_map(|line| line.strip_prefix("NATIVE "));
    match line {
        Some(fields) if output.status.success() => Ok(Figures(
            fields
                .split_whitespace()
                .filter_map(|kv| kv.split_once('='))
                .filter_map(|(k, v)| Some((k.to_string(), v.parse().ok()?)))
                .collect(),
        )),
        _ => Err(format!(
            "native_host on {}: {}{}",
            library.display(),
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
/// `fmu_dir`) and on the fixture in `euler` (from [`build_euler_fmu`]); `bare` is each
/// model's bare right-hand-side evaluation on the states of the same runs
/// (`benches/do_step.rs`, `BARE` lines).
pub fn run(
    python: &Path,
    fmu_dir: &Path,
    euler: &Path,
    bare: &HashMap<String, Bare>,
) -> Result<Tables, String> {
    let headers = crate::header_check::official_headers(python)?;
    let host = target_dir().join("bench/native_host");
    compile(&headers, "build-fmu/bench/native_host.c", &["-ldl"], &host)?;
    let fixture_library = euler.join(format!("binaries/linux64/{EULER_IDENTIFIER}.so"));
    let fixture = run_host(&host, &fixture_library, EULER_GUID, "0,1", "2")?;
    let mut rows = Vec::new();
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
        // The fixture getting and setting as many values per call, run next to the plant.
        let (fixture_outputs, fixture_inputs) = euler_value_references(outputs.len(), inputs.len());
        let (mut floors, mut runs) = (Vec::new(), Vec::new());
        for _ in 0..ROUNDS {
            floors.push(run_host(
                &host,
                &fixture_library,
                EULER_GUID,
                &fixture_outputs,
                &fixture_inputs,
            )?);
            runs.push(run_host(
                &host,
                &library,
                &guid,
                &value_references(outputs.iter().copied()),
                &value_references(inputs.iter().copied()),
            )?);
        }
        let ratios = RATIOS.map(|key| {
            median(
                runs.iter()
                    .zip(&floors)
                    .map(|(run, floor)| run.get(key) / floor.get(key))
                    .collect(),
            )
        });
        let (figures, floor) = (Figures::median(&runs), Figures::median(&floors));
        let size = std::fs::metadata(&library)
            .map_err(|e| format!("{}: {e}", library.display()))?
            .len();
        rows.push(Row {
            name: model.name(),
            figures,
            floor: Some(floor),
            ratios,
            counts: (outputs.len(), inputs.len()),
            size: Some(size),
            bare: bare.get(model.name()).copied(),
        });
    }
    let fixture_row = Row {
        name: "C fixture (forward Euler)",
        figures: fixture,
        floor: None,
        ratios: [1.0; 2],
        counts: (2, 1),
        size: std::fs::metadata(&fixture_library).map(|m| m.len()).ok(),
        bare: None,
    };
    let mut stepping = String::from(
        "| FMU | inputs unchanged: fmi2DoStep(1 ms) [ns] | RHS evaluations per step | bare RHS evaluation [ns] | runtime's share | closed loop: fmi2SetReal(every input) + fmi2DoStep [ns] | of it fmi2SetReal [ns] | RHS evaluations per step | bare RHS evaluation [ns] | runtime's share of fmi2DoStep |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let mut lifecycle = String::from(
        "| FMU | fmi2GetFMUstate + fmi2SetFMUstate [ns] | values got / set per call | fmi2GetReal per value [ns] | vs the C fixture (its ns) | fmi2SetReal per value [ns] | vs the C fixture (its ns) | fmi2Instantiate + fmi2FreeInstance [ns] (wall) | first instance [KiB] (heap) | each further instance [B] (heap) | .so [KiB] |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let show_bare = |bare: Option<f64>| bare.map_or("-".to_string(), |b| format!("{b:.1}"));
    for row in std::iter::once(&fixture_row).chain(&rows) {
        let (name, f, input_count, bare) = (row.name, &row.figures, row.counts.1, row.bare);
        // fmi2SetReal's own time per call (from the lifecycle loop's time per value), to take
        // out of the closed loop's pair of calls.
        let set_ns = f.get("set_real_ns") * input_count as f64;
        let closed_loop_ns = f.get("do_step_set_ns") - set_ns;
        stepping += &format!(
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            f.show("do_step_ns", 0),
            f.show("evaluations_per_step", 2),
            show_bare(bare.map(|b| b.unchanged)),
            runtime_share(
                f.get("do_step_ns"),
                f.get("evaluations_per_step"),
                bare.map(|b| b.unchanged)
            ),
            f.show("do_step_set_ns", 0),
            if input_count > 0 && set_ns >= 0.0 {
                format!("{set_ns:.0}")
            } else {
                "-".to_string()
            },
            f.show("evaluations_per_step_set", 2),
            show_bare(bare.map(|b| b.closed_loop)),
            runtime_share(
                closed_loop_ns,
                f.get("evaluations_per_step_set"),
                bare.map(|b| b.closed_loop)
            ),
        );
        lifecycle += &format!(
            "| {name} | {} | {} / {} | {} | {} | {} | {} | {} ({}) | {} ({}) | {} ({}) | {} |\n",
            f.show("state_ns", 0),
            row.counts.0,
            row.counts.1,
            f.show("get_real_ns", 1),
            row.against_floor("get_real_ns"),
            f.show("set_real_ns", 1),
            row.against_floor("set_real_ns"),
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
    use super::{median, runtime_share, Figures};

    #[test]
    fn a_rows_figures_are_each_figures_median_over_the_rounds() {
        let run = |get: f64, set: f64| {
            Figures(
                [("get_real_ns", get), ("set_real_ns", set)]
                    .map(|(k, v)| (k.to_string(), v))
                    .into(),
            )
        };
        let runs = [run(3.0, 9.0), run(1.0, 7.0), run(2.0, 8.0)];
        let both = Figures::median(&runs);
        assert_eq!(
            (both.get("get_real_ns"), both.get("set_real_ns")),
            (2.0, 8.0)
        );
        assert!(median(Vec::new()).is_nan());
    }

    #[test]
    fn the_runtime_share_is_the_step_beyond_its_evaluations() {
        // 100 ns with 3 evaluations of 20 ns: 40 ns of the runtime's own.
        assert_eq!(runtime_share(100.0, 3.0, Some(20.0)), "40 %");
        assert_eq!(runtime_share(100.0, 0.0, Some(20.0)), "100 %");
        // Nothing to compare with: no bare cost (a model without states), no step measured.
        assert_eq!(runtime_share(100.0, 3.0, None), "-");
        assert_eq!(runtime_share(-1.0, 3.0, Some(20.0)), "-");
        assert_eq!(runtime_share(f64::NAN, 3.0, Some(20.0)), "-");
    }
}
