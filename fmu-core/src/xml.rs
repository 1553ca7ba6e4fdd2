//! The `modelDescription.xml` writer. Everything in it comes from a [`ModelDeclaration`] and
//! the dependency structure of the model's own equations; the GUID is a hash of the rest of
//! the document, so a binary and an XML of different interfaces can never pair.

use std::io;

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;
use sha2::{Digest, Sha256};

use crate::declaration::{BaseUnit, Initial, ModelDeclaration, Slot, Unit};
use crate::derivatives::MAX_DERIVATIVE_ORDER;
use crate::logging::CATEGORIES;
use crate::model::Model;
use crate::solver::settings::{self, Method, SolverSettings};
use crate::structure::{dependencies, Dependencies, Dependency, Kind};

/// What the FMU implements, as the `<ModelExchange>` and `<CoSimulation>` elements declare it.
#[derive(Clone, Copy, Debug)]
pub struct Capabilities {
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    /// Co-Simulation: inputs are extrapolated inside a step with the derivatives set by
    /// `fmi2SetRealInputDerivatives` (orders 1 to [`MAX_DERIVATIVE_ORDER`]).
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: usize,
    /// Model Exchange: `fmi2CompletedIntegratorStep` never asks for an event, so a host may
    /// skip it.
    pub completed_integrator_step_not_needed: bool,
}

/// The capabilities of this runtime: every optional part of FMI 2.0 but asynchronous steps.
pub const CAPABILITIES: Capabilities = Capabilities {
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    provides_directional_derivative: true,
    can_interpolate_inputs: true,
    max_output_derivative_order: MAX_DERIVATIVE_ORDER,
    completed_integrator_step_not_needed: true,
};

const GUID_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

/// The attributes of one element, in the order they are written.
pub type Attributes = Vec<(&'static str, String)>;

/// A real number as XML text: the shortest text that reads back to the same `f64`.
pub fn number(value: f64) -> String {
    // Rust prints the shortest text that reads back to the same f64.
    format!("{value}")
}

fn flag(value: bool) -> String {
    value.to_string()
}

/// The writer every XML document of the project is written with (the system files too).
pub type Xml = Writer<Vec<u8>>;

/// `<name attributes/>`.
pub fn empty(xml: &mut Xml, name: &str, attributes: &Attributes) -> io::Result<()> {
    let attrs = attributes.iter().map(|(k, v)| (*k, v.as_str()));
    xml.create_element(name)
        .with_attributes(attrs)
        .write_empty()?;
    Ok(())
}

/// `<name attributes>inner</name>`.
pub fn element(
    xml: &mut Xml,
    name: &str,
    attributes: &Attributes,
    inner: impl FnOnce(&mut Xml) -> io::Result<()>,
) -> io::Result<()> {
    let attrs = attributes.iter().map(|(k, v)| (*k, v.as_str()));
    xml.create_element(name)
        .with_attributes(attrs)
        .write_inner_content(inner)?;
    Ok(())
}

/// The GUID of a model: a SHA-256 of its model description, formatted as a UUID.
pub fn guid_of_document(document_without_guid: &str) -> String {
    let hash = Sha256::digest(document_without_guid.as_bytes());
    let hex: String = hash.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// The model's `modelDescription.xml` and its GUID.
pub fn model_description<M: Model>() -> (String, String) {
    let decl = &M::DECLARATION;
    let deps = dependencies::<M>();
    let document = write(decl, &deps, GUID_PLACEHOLDER).unwrap_or_default();
    let guid = guid_of_document(&document);
    (document.replacen(GUID_PLACEHOLDER, &guid, 1), guid)
}

/// The GUID the model's XML carries.
pub fn guid<M: Model>() -> String {
    model_description::<M>().1
}

/// The non-zero exponents of a unit, and its factor and offset when they are not 1 and 0, as
/// the attributes of a `<BaseUnit>` (FMI's and SSP's alike).
pub fn base_unit_attributes(b: &BaseUnit) -> Attributes {
    let mut attrs: Attributes = b
        .exponents()
        .iter()
        .filter(|(_, e)| *e != 0)
        .map(|(n, e)| (*n, e.to_string()))
        .collect();
    if b.factor != 1.0 {
        attrs.push(("factor", number(b.factor)));
    }
    if b.offset != 0.0 {
        attrs.push(("offset", number(b.offset)));
    }
    attrs
}

fn unit_element(xml: &mut Xml, unit: &Unit) -> io::Result<()> {
    element(xml, "Unit", &vec![("name", unit.name.to_string())], |xml| {
        empty(xml, "BaseUnit", &base_unit_attributes(&unit.base))?;
        for d in unit.display_units {
            let mut attrs: Attributes =
                vec![("name", d.name.to_string()), ("factor", number(d.factor))];
            if d.offset != 0.0 {
                attrs.push(("offset", number(d.offset)));
            }
            empty(xml, "DisplayUnit", &attrs)?;
        }
        Ok(())
    })
}

fn real_attributes(unit: &Unit) -> Attributes {
    let mut attrs: Attributes = vec![("unit", unit.name.to_string())];
    if let Some(display) = unit.display_units.first() {
        attrs.push(("displayUnit", display.name.to_string()));
    }
    attrs
}

fn variable(xml: &mut Xml, head: Attributes, real: Attributes) -> io::Result<()> {
    element(xml, "ScalarVariable", &head, |xml| {
        empty(xml, "Real", &real)
    })
}

fn head(
    name: String,
    vr: u32,
    description: &str,
    causality: &str,
    variability: &str,
    initial: Option<&str>,
) -> Attributes {
    let mut attrs: Attributes = vec![("name", name), ("valueReference", vr.to_string())];
    if !description.is_empty() {
        attrs.push(("description", description.to_string()));
    }
    attrs.push(("causality", causality.to_string()));
    attrs.push(("variability", variability.to_string()));
    if let Some(initial) = initial {
        attrs.push(("initial", initial.to_string()));
    }
    attrs
}

fn unknown(
    xml: &mut Xml,
    decl: &ModelDeclaration,
    index: usize,
    deps: &[Dependency],
) -> io::Result<()> {
    let indices: Vec<String> = deps
        .iter()
        .map(|d| decl.index_of(d.known).to_string())
        .collect();
    let kinds: Vec<&str> = deps.iter().map(|d| d.kind.name()).collect();
    empty(
        xml,
        "Unknown",
        &vec![
            ("index", index.to_string()),
            ("dependencies", indices.join(" ")),
            ("dependenciesKind", kinds.join(" ")),
        ],
    )
}

/// `<TypeDefinitions>`: the Enumeration of the runtime's `solver` parameter.
fn solver_type_definition(xml: &mut Xml) -> io::Result<()> {
    element(xml, "TypeDefinitions", &vec![], |xml| {
        let simple_type = vec![
            ("name", settings::SOLVER_TYPE_NAME.to_string()),
            ("description", settings::SOLVER_TYPE_DESCRIPTION.to_string()),
        ];
        element(xml, "SimpleType", &simple_type, |xml| {
            element(xml, "Enumeration", &vec![], |xml| {
                for method in Method::ALL {
                    let item = vec![
                        ("name", method.name().to_string()),
                        ("value", method.value().to_string()),
                        ("description", method.description().to_string()),
                    ];
                    empty(xml, "Item", &item)?;
                }
                Ok(())
            })
        })
    })
}

/// The runtime's parameters `solver` and `fixed_step`, after the model's own variables.
fn solver_variables(xml: &mut Xml) -> io::Result<()> {
    let defaults = SolverSettings::default();
    let h = head(
        settings::SOLVER_NAME.to_string(),
        settings::SOLVER_VALUE_REFERENCE,
        settings::SOLVER_DESCRIPTION,
        "parameter",
        "fixed",
        Some("exact"),
    );
    element(xml, "ScalarVariable", &h, |xml| {
        let enumeration = vec![
            ("declaredType", settings::SOLVER_TYPE_NAME.to_string()),
            ("start", defaults.method.value().to_string()),
        ];
        empty(xml, "Enumeration", &enumeration)
    })?;
    let h = head(
        settings::FIXED_STEP_NAME.to_string(),
        settings::FIXED_STEP_VALUE_REFERENCE,
        settings::FIXED_STEP_DESCRIPTION,
        "parameter",
        "fixed",
        Some("exact"),
    );
    let mut real = real_attributes(&settings::FIXED_STEP_UNIT);
    real.push(("start", number(defaults.fixed_step)));
    variable(xml, h, real)
}

/// Writes the document with `guid` in its `guid` attribute.
pub fn write(decl: &ModelDeclaration, deps: &Dependencies, guid: &str) -> io::Result<String> {
    let mut xml = Writer::new_with_indent(Vec::new(), b' ', 2);
    let xml = &mut xml;
    xml.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let root: Attributes = vec![
        ("fmiVersion", "2.0".to_string()),
        ("modelName", decl.name.to_string()),
        ("guid", guid.to_string()),
        ("description", decl.description.to_string()),
        (
            "generationTool",
            concat!("fmu-core ", env!("CARGO_PKG_VERSION")).to_string(),
        ),
        ("variableNamingConvention", "structured".to_string()),
        ("numberOfEventIndicators", "0".to_string()),
    ];
    element(xml, "fmiModelDescription", &root, |xml| {
        let c = CAPABILITIES;
        // <ModelExchange> and <CoSimulation>: one binary, so the same identifier and the
        // same common capabilities, with each interface's own flags in between.
        let interface = |own: Attributes| -> Attributes {
            let mut attributes: Attributes = vec![
                ("modelIdentifier", decl.name.to_string()),
                ("needsExecutionTool", flag(false)),
            ];
            attributes.extend(own);
            attributes.extend([
                ("canBeInstantiatedOnlyOncePerProcess", flag(false)),
                ("canNotUseMemoryManagementFunctions", flag(true)),
                ("canGetAndSetFMUstate", flag(c.can_get_and_set_fmu_state)),
                ("canSerializeFMUstate", flag(c.can_serialize_fmu_state)),
                (
                    "providesDirectionalDerivative",
                    flag(c.provides_directional_derivative),
                ),
            ]);
            attributes
        };
        empty(
            xml,
            "ModelExchange",
            &interface(vec![(
                "completedIntegratorStepNotNeeded",
                flag(c.completed_integrator_step_not_needed),
            )]),
        )?;
        empty(
            xml,
            "CoSimulation",
            &interface(vec![
                ("canHandleVariableCommunicationStepSize", flag(true)),
                ("canInterpolateInputs", flag(c.can_interpolate_inputs)),
                (
                    "maxOutputDerivativeOrder",
                    c.max_output_derivative_order.to_string(),
                ),
                ("canRunAsynchronuously", flag(false)),
            ]),
        )?;
        element(xml, "UnitDefinitions", &vec![], |xml| {
            let mut units = decl.units();
            if !units
                .iter()
                .any(|u| u.name == settings::FIXED_STEP_UNIT.name)
            {
                units.push(settings::FIXED_STEP_UNIT);
            }
            for unit in units {
                unit_element(xml, &unit)?;
            }
            Ok(())
        })?;
        solver_type_definition(xml)?;
        element(xml, "LogCategories", &vec![], |xml| {
            for (name, description) in CATEGORIES {
                empty(
                    xml,
                    "Category",
                    &vec![
                        ("name", name.to_string()),
                        ("description", description.to_string()),
                    ],
                )?;
            }
            Ok(())
        })?;
        let e = decl.default_experiment;
        empty(
            xml,
            "DefaultExperiment",
            &vec![
                ("startTime", number(e.start_time)),
                ("stopTime", number(e.stop_time)),
                ("tolerance", number(e.tolerance)),
                ("stepSize", number(e.step_size)),
            ],
        )?;
        element(xml, "ModelVariables", &vec![], |xml| {
            for p in decl.parameters {
                let mut real = real_attributes(&p.unit);
                real.push(("start", number(p.start)));
                let h = head(
                    p.name.to_string(),
                    p.value_reference,
                    p.description,
                    "parameter",
                    "fixed",
                    Some("exact"),
                );
                variable(xml, h, real)?;
            }
            for u in decl.inputs {
                let mut real = real_attributes(&u.unit);
                real.push(("start", number(u.start)));
                variable(
                    xml,
                    head(
                        u.name.to_string(),
                        u.value_reference,
                        u.description,
                        "input",
                        "continuous",
                        None,
                    ),
                    real,
                )?;
            }
            for s in decl.states {
                let mut real = real_attributes(&s.unit);
                // An exact state is the output a host sets the initial condition through; a
                // calculated one is internal.
                let (causality, initial) = match s.initial {
                    Initial::Exact(start) => {
                        real.push(("start", number(start)));
                        ("output", "exact")
                    }
                    Initial::Calculated => ("local", "calculated"),
                };
                real.push(("nominal", number(s.nominal)));
                let h = head(
                    s.name.to_string(),
                    s.value_reference,
                    s.description,
                    causality,
                    "continuous",
                    Some(initial),
                );
                variable(xml, h, real)?;
            }
            for (i, s) in decl.states.iter().enumerate() {
                let mut real = real_attributes(&s.derivative_unit);
                real.push(("derivative", decl.index_of(Slot::State(i)).to_string()));
                let description = format!("Time derivative of {}", s.name);
                let name = format!("der({})", s.name);
                let h = head(
                    name,
                    s.derivative_value_reference,
                    &description,
                    "local",
                    "continuous",
                    Some("calculated"),
                );
                variable(xml, h, real)?;
            }
            for o in decl.outputs {
                let mut real = real_attributes(&o.unit);
                let initial = match o.initial {
                    Initial::Exact(start) => {
                        real.push(("start", number(start)));
                        "exact"
                    }
                    Initial::Calculated => "calculated",
                };
                let h = head(
                    o.name.to_string(),
                    o.value_reference,
                    o.description,
                    "output",
                    "continuous",
                    Some(initial),
                );
                variable(xml, h, real)?;
            }
            solver_variables(xml)
        })?;
        element(xml, "ModelStructure", &vec![], |xml| {
            element(xml, "Outputs", &vec![], |xml| {
                // A state exposed as an output is itself: a constant factor of 1.
                for (i, s) in decl.states.iter().enumerate() {
                    if s.initial.is_exact() {
                        let itself = Dependency {
                            known: Slot::State(i),
                            kind: Kind::Constant,
                        };
                        unknown(xml, decl, decl.index_of(Slot::State(i)), &[itself])?;
                    }
                }
                for (i, d) in deps.outputs.iter().enumerate() {
                    unknown(xml, decl, decl.index_of(Slot::Output(i)), d)?;
                }
                Ok(())
            })?;
            // The schema wants at least one Unknown in a <Derivatives>: a model without states
            // (a controller) has none.
            if !deps.derivatives.is_empty() {
                element(xml, "Derivatives", &vec![], |xml| {
                    for (i, d) in deps.derivatives.iter().enumerate() {
                        unknown(xml, decl, decl.index_of(Slot::Derivative(i)), d)?;
                    }
                    Ok(())
                })?;
            }
            // Exactly the calculated states, the state derivatives and the calculated outputs,
            // in index order (ModelVariables has them in that order).
            element(xml, "InitialUnknowns", &vec![], |xml| {
                for (i, d) in deps.initial_states.iter().enumerate() {
                    if !decl.states[i].initial.is_exact() {
                        unknown(xml, decl, decl.index_of(Slot::State(i)), d)?;
                    }
                }
                for (i, d) in deps.initial_derivatives.iter().enumerate() {
                    unknown(xml, decl, decl.index_of(Slot::Derivative(i)), d)?;
                }
                for (i, d) in deps.initial_outputs.iter().enumerate() {
                    if !decl.outputs[i].initial.is_exact() {
                        unknown(xml, decl, decl.index_of(Slot::Output(i)), d)?;
                    }
                }
                Ok(())
            })
        })
    })?;
    let mut text = String::from_utf8(std::mem::take(xml.get_mut())).map_err(io::Error::other)?;
    text.push('\n');
    Ok(text)
}
