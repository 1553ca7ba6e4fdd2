//! `documentation/index.html` of an FMU: the model's summary, a table of its variables with
//! their units, its equations (preformatted, as the model source writes them), the source of
//! its default parameters and how `fmi2DoStep` / `fmi3DoStep` integrates, all from the
//! declaration, and the platform the binary needs, from the binary itself. One
//! self-contained page: its style sheet is inline and it loads nothing, so it reads the same
//! offline, from the unzipped FMU or inside a tool.
//! Every variable's row, the runtime's parameters too, comes from [`Variable`]; the list of
//! the C functions the binary exports from fmu-core's table of them. The FMI 2.0 FMU's page
//! and the FMI 3.0 FMU's come from the same declaration and differ where the standards do
//! ([`Words`]): the FMI 3.0 page lists FMI 3.0's variables (the independent `time`, arrays
//! with their dimensions, types as FMI 3.0 names them), its instantiation token, its
//! functions and what its `fmi3DoStep` does.

use fmu_core::arrays;
use fmu_core::call_sequence::Standard;
use fmu_core::description::TIME_VALUE_REFERENCE;
use fmu_core::fmi2_api::{c_prototype, Signature};
use fmu_core::solver::settings::{FIXED_STEP, SOLVER};
use fmu_core::solver::{MAX_INTERNAL_STEPS, MIN_RELATIVE_TOLERANCE};
use fmu_core::variables::{Start, Type, Variable};
use fmu_core::ModelDeclaration;

use crate::elf;

/// What the documentation states about the binary it ships with.
pub struct Platform<'a> {
    /// The oldest glibc the build promises and the packager checked; `None` for a native build.
    pub glibc_floor: Option<&'a str>,
    pub report: &'a elf::Report,
}

fn platform_section(platform: &Platform) -> String {
    let newest = platform.report.newest_glibc.as_deref().unwrap_or("none");
    let floor = match platform.glibc_floor {
        Some(floor) => format!(
            "glibc {floor} or newer (CentOS/RHEL 7 and every later distribution); the packager checked \
             that the library references no glibc symbol version above GLIBC_{floor} (the newest is {newest}), \
             and the project's tests load and step it inside a Debian 11 root"
        ),
        None => format!(
            "glibc {} or newer: a native build, linked against the build machine's glibc",
            newest.trim_start_matches("GLIBC_")
        ),
    };
    format!(
        "<h2>Platform</h2>\n<p>The binary is for x86_64 Linux with {floor}. \
         The library needs these shared libraries and no others: {}.</p>\n",
        escape(&platform.report.needed.join(", "))
    )
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn number(value: f64) -> String {
    format!("{value}")
}

/// The unit as the table shows it: its name, and the display unit a host may offer.
fn unit_text(unit: &fmu_core::declaration::Unit) -> String {
    match unit.display_units.first() {
        Some(display) => format!("{} (shown in {})", unit.name, display.name),
        None if unit.name == "1" => "1 (dimensionless)".to_string(),
        None => unit.name.to_string(),
    }
}

/// Inline, so that the page needs nothing beside itself.
const STYLE: &str =
    "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;max-width:72em;\
margin:2em auto;padding:0 1em;line-height:1.5;color:#1d2329}\
h1{border-bottom:2px solid #2f6f9f;padding-bottom:.2em}h2{margin-top:1.8em;color:#2f6f9f}\
table{border-collapse:collapse;width:100%;font-size:.95em}\
th,td{border:1px solid #c8d1d9;padding:.35em .6em;text-align:left;vertical-align:top}\
th{background:#e8eff5}tbody tr:nth-child(even){background:#f6f8fa}\
td.number{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\
code,pre{font-family:ui-monospace,'SFMono-Regular',Menlo,Consolas,monospace}\
pre{background:#f6f8fa;border:1px solid #c8d1d9;padding:1em;overflow-x:auto;line-height:1.4}\
.summary{font-size:1.05em}.note{color:#57606a}";

/// What the page says differently for each standard.
struct Words {
    standard: Standard,
    do_step: &'static str,
    set_enumeration: &'static str,
    experiment: &'static str,
    note: &'static str,
    discard: &'static str,
    interfaces: &'static str,
    header: &'static str,
    signatures: &'static [Signature],
}

const FMI2: Words = Words {
    standard: Standard::Fmi2,
    do_step: "fmi2DoStep",
    set_enumeration: "fmi2SetInteger",
    experiment: "fmi2SetupExperiment",
    note: "An FMI 2.0 FMU for Model Exchange and Co-Simulation in one binary.",
    discard: "returns fmi2Discard: the instance keeps its last accepted state and time, which \
              fmi2GetRealStatus(fmi2LastSuccessfulTime) reports, and is in state stepFailed.",
    interfaces:
        "<p>The same binary is a Model Exchange FMU (the host integrates; no events). Both \
                 interfaces give exact directional derivatives (dual numbers through the same \
                 equations), FMU states that can be saved, restored and serialized, and, in \
                 Co-Simulation, input derivatives of orders 1 and 2 and output derivatives of \
                 orders 1 and 2.</p>\n",
    header: "fmi2Functions.h",
    signatures: fmu_core::fmi2_api::SIGNATURES,
};

const FMI3: Words = Words {
    standard: Standard::Fmi3,
    do_step: "fmi3DoStep",
    set_enumeration: "fmi3SetInt64",
    experiment: "fmi3EnterInitializationMode",
    note: "An FMI 3.0 FMU for Model Exchange and Co-Simulation in one binary.",
    discard: "returns fmi3Discard and leaves the instance as it was before the call (FMI 3.0 \
              &sect;2.2.3): in Step Mode at the step's start, with the values it had there, and \
              <code>lastSuccessfulTime</code> = <code>currentCommunicationPoint</code>. The host \
              may read values, step again (with a shorter step or other inputs), restore a saved \
              FMU state, terminate or reset.",
    interfaces: "<p>The same binary is a Model Exchange FMU (the host integrates; no events: \
                 <code>fmi3UpdateDiscreteStates</code> asks for no further iteration and no time \
                 event). In Co-Simulation there is no Event Mode (<code>hasEventMode=\"false\"</code>) \
                 and no intermediate update; <code>fmi3DoStep</code> sets \
                 <code>eventHandlingNeeded</code>, <code>terminateSimulation</code> and \
                 <code>earlyReturn</code> to false and <code>lastSuccessfulTime</code> to the time \
                 it reached. Both interfaces give exact directional and adjoint derivatives \
                 (<code>fmi3GetDirectionalDerivative</code>, <code>fmi3GetAdjointDerivative</code>: \
                 dual numbers through the same equations), the dependencies of every unknown \
                 element by element (<code>fmi3GetVariableDependencies</code>), FMU states that can \
                 be saved, restored and serialized, and, in Co-Simulation, output derivatives of \
                 orders 1 and 2 (<code>fmi3GetOutputDerivatives</code>). Scheduled Execution, \
                 clocks and Configuration Mode are not provided.</p>\n",
    header: "fmi3Functions.h",
    signatures: fmu_core::fmi3_api::SIGNATURES,
};

/// The documentation page of the FMI 2.0 FMU.
pub fn index_html(decl: &ModelDeclaration, platform: &Platform) -> String {
    page(decl, platform, &FMI2, "")
}

/// The documentation page of the FMI 3.0 FMU, whose description has `token` as its
/// `instantiationToken`.
pub fn index_html_fmi3(decl: &ModelDeclaration, platform: &Platform, token: &str) -> String {
    page(decl, platform, &FMI3, token)
}

/// One row of the variable table; `fmi3_type` is the FMI 3.0 page's last column.
struct Row {
    name: String,
    vr: u32,
    causality: String,
    unit: String,
    start: String,
    description: String,
    fmi3_type: Option<String>,
}

impl Row {
    fn html(&self) -> String {
        let fmi3_type = self.fmi3_type.as_deref().map_or(String::new(), |t| {
            format!("<td><code>{}</code></td>", escape(t))
        });
        format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td class=\"number\">{}</td><td>{}</td><td class=\"number\">{}</td>{fmi3_type}</tr>\n",
            escape(&self.name),
            self.causality,
            escape(&self.unit),
            escape(&self.start),
            escape(&self.description),
            self.vr,
        )
    }
}

/// A variable's row; on the FMI 3.0 page an array's first element stands for the array
/// (`None` for the other elements, which FMI 3.0 does not list).
fn variable_row(decl: &ModelDeclaration, v: &Variable, words: &Words) -> Option<Row> {
    let fmi3 = words.standard == Standard::Fmi3;
    let array = match arrays::element_of(decl, v.value_reference) {
        Some((_, k)) if fmi3 && k > 0 => return None,
        Some((array, _)) if fmi3 => Some(array),
        _ => None,
    };
    let start_of = |v: &Variable| match v.start {
        Some(Start::Real(value)) => number(value),
        Some(Start::Enumeration(value)) => value.to_string(),
        None => String::new(),
    };
    // An array's elements have starts all or none (the outputs').
    let start = match array {
        Some(a) => Variable::all(decl)
            .filter(|e| a.contains(e.value_reference))
            .map(|e| start_of(&e))
            .collect::<Vec<_>>()
            .join(" ")
            .trim()
            .to_string(),
        None => start_of(v),
    };
    let description = match (array, v.kind) {
        (Some(a), _) => a.array.description.to_string(),
        (None, Type::Enumeration(declared)) => format!(
            "{} ({})",
            v.description,
            declared
                .items
                .iter()
                .map(|item| format!("{} = {}", item.value, item.name))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        (None, Type::Real { .. }) => v.description.to_string(),
    };
    let fmi3_type = fmi3.then(|| match (array, v.kind) {
        (Some(a), _) => format!("Float64{:?}", a.array.dimensions),
        (None, Type::Enumeration(declared)) => format!("Enumeration {} (Int64)", declared.name),
        (None, Type::Real { .. }) => "Float64".to_string(),
    });
    Some(Row {
        name: array.map_or(v.name.to_string(), |a| a.array.name.to_string()),
        vr: v.value_reference,
        causality: v.documented_role(),
        unit: v.unit().map_or(String::new(), |u| unit_text(&u)),
        start,
        description: words.standard.words(&description),
        fmi3_type,
    })
}

/// FMI 3.0's independent variable, which FMI 2.0 does not list.
fn time_row() -> Row {
    Row {
        name: "time".to_string(),
        vr: TIME_VALUE_REFERENCE,
        causality: "independent".to_string(),
        unit: "s".to_string(),
        start: String::new(),
        description: "Simulation time".to_string(),
        fmi3_type: Some("Float64".to_string()),
    }
}

/// The FMI 3.0 page's paragraph on its array variables (none without arrays).
fn arrays_html(decl: &ModelDeclaration) -> String {
    let items: Vec<String> = arrays::placed(decl)
        .map(|a| {
            let shape: Vec<String> = a.array.dimensions.iter().map(|d| d.to_string()).collect();
            format!(
                "<code>{}</code> (value reference {}, {} elements: {})",
                escape(a.array.name),
                a.value_reference,
                a.len,
                shape.join(" &times; ")
            )
        })
        .collect();
    if items.is_empty() {
        return String::new();
    }
    format!(
        "<p>Array variables (a <code>&lt;Dimension&gt;</code> per index in modelDescription.xml): {}. \
         An array's value reference stands for all its elements in row-major order; \
         <code>nValues</code> of <code>fmi3GetFloat64</code> and <code>fmi3SetFloat64</code> counts \
         elements. The FMI 2.0 FMU of \
         the same model has each element as a scalar of its own.</p>\n",
        items.join("; ")
    )
}

fn page(decl: &ModelDeclaration, platform: &Platform, words: &Words, token: &str) -> String {
    let fmi3 = words.standard == Standard::Fmi3;
    let mut rows = String::new();
    if fmi3 {
        rows.push_str(&time_row().html());
    }
    for v in Variable::all(decl) {
        if let Some(row) = variable_row(decl, &v, words) {
            rows.push_str(&row.html());
        }
    }
    let methods: String = SOLVER
        .declared_type
        .items
        .iter()
        .map(|item| {
            format!(
                "<li><code>{}</code> ({}): {}</li>\n",
                item.name,
                item.value,
                escape(&words.standard.words(item.description))
            )
        })
        .collect();
    let (type_heading, token_note, arrays) = if fmi3 {
        (
            "<th>FMI 3.0 type</th>",
            format!(
                " Its <code>instantiationToken</code> is <code>{}</code> (the same as the FMI 2.0 \
                 FMU's GUID: the same library serves both standards).",
                escape(token)
            ),
            arrays_html(decl),
        )
    } else {
        ("", String::new(), String::new())
    };
    let e = decl.default_experiment;
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{name}: {standard} FMU</title>\n<style>{style}</style>\n</head>\n<body>\n\
         <h1>{name}</h1>\n<p class=\"summary\">{summary}</p>\n\
         <p class=\"note\">{note} This page describes \
         the variables, the equations behind them and how the FMU integrates them.{token_note}</p>\n\
         <h2 id=\"variables-heading\">Variables</h2>\n\
         <p>SI units throughout; where a unit reads \"shown in\", a host that offers display units may show the variable in that unit. Value references are \
         stable across versions.</p>\n{arrays}\
         <table id=\"variables\">\n<thead><tr><th>name</th><th>causality</th><th>unit</th><th>start / default</th>\
         <th>description</th><th>value reference</th>{type_heading}</tr></thead>\n<tbody>\n{rows}</tbody>\n</table>\n\
         <h2>Equations</h2>\n<pre id=\"equations\">{equations}</pre>\n\
         <h2>Default parameters</h2>\n<p>{source}</p>\n\
         <h2 id=\"solver\">Solver</h2>\n\
         <p>Default experiment: {start} s to {stop} s, communication step {step} s, tolerance {tolerance}.</p>\n\
         <p>Inside <code>{do_step}</code> the states are integrated by the method the parameter <code>{solver_name}</code> \
         (value reference {solver_vr}, {set_enumeration}) selects, before initialization ends:</p>\n<ul>\n{methods}</ul>\n\
         <p>The adaptive methods keep each step's local error of state i below rtol (nominal_i + |x_i|) in the RMS norm, \
         where rtol is the tolerance given to {experiment} or, when the host defines none, the DefaultExperiment \
         tolerance {tolerance} (never below {min_rtol:e}). Their step size carries over from one communication step to the \
         next, and the last internal step lands exactly on each communication point. <code>rk4</code> takes equal internal \
         steps of at most <code>{fixed_name}</code> (value reference {fixed_vr}, default {fixed_step} s).</p>\n\
         <p>A step that cannot be completed (a non-finite state or derivative, a step size too small to advance time, \
         or more than {max_steps} internal steps in one call) {discard}</p>\n\
         <h2>Interfaces</h2>\n{interfaces}\
         {platform}{functions}</body>\n</html>\n",
        style = STYLE,
        standard = words.standard.name(),
        note = words.note,
        name = escape(decl.name),
        summary = escape(&words.standard.words(decl.documentation.summary)),
        equations = escape(decl.documentation.equations),
        source = escape(decl.documentation.parameter_source),
        start = e.start_time,
        stop = e.stop_time,
        step = e.step_size,
        tolerance = e.tolerance,
        do_step = words.do_step,
        set_enumeration = words.set_enumeration,
        experiment = words.experiment,
        discard = words.discard,
        interfaces = words.interfaces,
        solver_name = SOLVER.name,
        fixed_name = FIXED_STEP.name,
        solver_vr = SOLVER.value_reference,
        fixed_vr = FIXED_STEP.value_reference,
        fixed_step = FIXED_STEP.start,
        min_rtol = MIN_RELATIVE_TOLERANCE,
        max_steps = MAX_INTERNAL_STEPS,
        platform = platform_section(platform),
        functions = c_functions_html(words),
    )
}

/// The C functions the binary exports for the page's standard, by group, as their
/// prototypes (from fmu-core's table, the one `export_fmi2!` / `export_fmi3!` writes them
/// from).
fn c_functions_html(words: &Words) -> String {
    let mut out = format!(
        "<h2>C functions</h2>\n<p>The binary exports the {} functions of {} \
         (<code>{}</code>), with these prototypes:</p>\n",
        words.signatures.len(),
        words.standard.name(),
        words.header
    );
    let mut group = None;
    for signature in words.signatures {
        let title = signature.group.title();
        if group != Some(title) {
            if group.is_some() {
                out.push_str("</pre>\n");
            }
            out.push_str(&format!("<h3>{title}</h3>\n<pre>"));
            group = Some(title);
        }
        out.push_str(&escape(&c_prototype(signature)));
        out.push('\n');
    }
    out.push_str("</pre>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::{platform_section, Platform};
    use crate::elf::stand_in as report;

    #[test]
    fn the_platform_section_states_the_floor_the_packager_checked_or_the_native_glibc() {
        let floor = report(&["libm.so.6", "libc.so.6"], "GLIBC_2.14");
        let text = platform_section(&Platform {
            glibc_floor: Some("2.17"),
            report: &floor,
        });
        assert!(
            text.contains("x86_64 Linux with glibc 2.17 or newer"),
            "{text}"
        );
        assert!(text.contains("the newest is GLIBC_2.14"), "{text}");
        assert!(
            text.contains("and no others: libm.so.6, libc.so.6."),
            "{text}"
        );
        let native = report(&["libgcc_s.so.1", "libc.so.6"], "GLIBC_2.34");
        let text = platform_section(&Platform {
            glibc_floor: None,
            report: &native,
        });
        assert!(
            text.contains("x86_64 Linux with glibc 2.34 or newer: a native build"),
            "{text}"
        );
        assert!(text.contains("libgcc_s.so.1, libc.so.6"), "{text}");
    }
}
