//! The `modelDescription.xml` writer. Everything in it comes from a [`ModelDeclaration`]
//! through [`Variable`] (the FMI semantics of every variable, the runtime's too), the
//! runtime's [`CAPABILITIES`], and the dependency structure of the model's own equations; the
//! GUID is the library's compile-time constant ([`fmu_core::guid`]), so a binary and an XML
//! of different interfaces can never pair.

use std::io;

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

use fmu_core::declaration::{BaseUnit, ModelDeclaration, Slot, Unit};
use fmu_core::description::{CAPABILITIES, GENERATION_TOOL};
use fmu_core::logging::CATEGORIES;
use fmu_core::variables::{Start, Type, Variable};
use fmu_core::Model;

use crate::structure::{dependencies, Dependencies, Dependency, Kind};

/// The attributes of one element, in the order they are written.
pub type Attributes = Vec<(&'static str, String)>;

/// A real number as XML text: the shortest text that reads back to the same `f64`.
pub fn number(value: f64) -> String {
    // Rust prints the shortest text that reads back to the same f64.
    format!("{value}")
}

pub(crate) fn flag(value: bool) -> String {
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

/// The model's `modelDescription.xml` and its GUID.
pub fn model_description<M: Model>() -> (String, String) {
    let guid = fmu_core::guid::<M>();
    let deps = dependencies::<M>();
    (
        write(&M::DECLARATION, &deps, guid).unwrap_or_default(),
        guid.to_string(),
    )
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

pub(crate) fn unit_element(xml: &mut Xml, unit: &Unit) -> io::Result<()> {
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

pub(crate) fn real_attributes(unit: &Unit) -> Attributes {
    let mut attrs: Attributes = vec![("unit", unit.name.to_string())];
    if let Some(display) = unit.display_units.first() {
        attrs.push(("displayUnit", display.name.to_string()));
    }
    attrs
}

/// One `<ScalarVariable>` with its type element, every attribute as [`Variable`] gives it.
fn scalar_variable(xml: &mut Xml, v: &Variable) -> io::Result<()> {
    let mut head: Attributes = vec![
        ("name", v.name.to_string()),
        ("valueReference", v.value_reference.to_string()),
    ];
    if !v.description.is_empty() {
        head.push(("description", v.description.to_string()));
    }
    head.push(("causality", v.causality.name().to_string()));
    head.push(("variability", v.variability.name().to_string()));
    if let Some(initial) = v.initial {
        head.push(("initial", initial.name().to_string()));
    }
    let start = |attrs: &mut Attributes| match v.start {
        Some(Start::Real(value)) => attrs.push(("start", number(value))),
        Some(Start::Enumeration(value)) => attrs.push(("start", value.to_string())),
        None => {}
    };
    element(xml, "ScalarVariable", &head, |xml| match v.kind {
        Type::Real {
            unit,
            nominal,
            derivative_of,
        } => {
            let mut real = real_attributes(&unit);
            if let Some(state) = derivative_of {
                real.push(("derivative", state.to_string()));
            }
            start(&mut real);
            if let Some(nominal) = nominal {
                real.push(("nominal", number(nominal)));
            }
            empty(xml, "Real", &real)
        }
        Type::Enumeration(declared) => {
            let mut enumeration: Attributes = vec![("declaredType", declared.name.to_string())];
            start(&mut enumeration);
            empty(xml, "Enumeration", &enumeration)
        }
    })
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

/// `<TypeDefinitions>`: the Enumeration types of the variables (the runtime's `solver`).
fn type_definitions(xml: &mut Xml, decl: &ModelDeclaration) -> io::Result<()> {
    element(xml, "TypeDefinitions", &vec![], |xml| {
        for declared in enumeration_types(decl) {
            let simple_type = vec![
                ("name", declared.name.to_string()),
                ("description", declared.description.to_string()),
            ];
            element(xml, "SimpleType", &simple_type, |xml| {
                element(xml, "Enumeration", &vec![], |xml| {
                    for item in declared.items {
                        let item = vec![
                            ("name", item.name.to_string()),
                            ("value", item.value.to_string()),
                            ("description", item.description.to_string()),
                        ];
                        empty(xml, "Item", &item)?;
                    }
                    Ok(())
                })
            })?;
        }
        Ok(())
    })
}

/// Every unit a variable uses, each once: the model's in their order of first use in the
/// declaration (a state's unit, then its derivative's), then the runtime's.
pub(crate) fn units(decl: &ModelDeclaration) -> Vec<Unit> {
    let mut units: Vec<Unit> = decl.units();
    let runtime = Variable::all(decl).filter(|v| v.is_runtime());
    for unit in runtime.filter_map(|v| v.unit()) {
        if !units.iter().any(|u| u.name == unit.name) {
            units.push(unit);
        }
    }
    units
}

/// `<UnitDefinitions>` (FMI 2.0 and 3.0 alike).
pub(crate) fn unit_definitions(xml: &mut Xml, decl: &ModelDeclaration) -> io::Result<()> {
    element(xml, "UnitDefinitions", &vec![], |xml| {
        for unit in units(decl) {
            unit_element(xml, &unit)?;
        }
        Ok(())
    })
}

/// `<LogCategories>` and `<DefaultExperiment>` (FMI 2.0 and 3.0 alike).
pub(crate) fn log_categories_and_experiment(
    xml: &mut Xml,
    decl: &ModelDeclaration,
) -> io::Result<()> {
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
    )
}

/// The Enumeration types the variables use (the runtime's `solver`), each once.
pub(crate) fn enumeration_types(
    decl: &ModelDeclaration,
) -> Vec<&'static fmu_core::declaration::EnumerationType> {
    let mut types: Vec<&'static fmu_core::declaration::EnumerationType> = Vec::new();
    for v in Variable::all(decl) {
        if let Type::Enumeration(declared) = v.kind {
            if !types.iter().any(|t| t.name == declared.name) {
                types.push(declared);
            }
        }
    }
    types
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
        ("generationTool", GENERATION_TOOL.to_string()),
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
        unit_definitions(xml, decl)?;
        type_definitions(xml, decl)?;
        log_categories_and_experiment(xml, decl)?;
        element(xml, "ModelVariables", &vec![], |xml| {
            for v in Variable::all(decl) {
                scalar_variable(xml, &v)?;
            }
            Ok(())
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
