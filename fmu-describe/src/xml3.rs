//! The FMI 3.0 `modelDescription.xml` writer, from the same declaration, the same
//! [`Variable`]s and the same dependency structure as the FMI 2.0 writer ([`crate::xml`]),
//! whose element helpers, units and log categories it shares. What differs is FMI 3.0's: the
//! `instantiationToken` (the library's compile-time GUID), typed variable elements
//! (`<Float64>`, `<Enumeration>`), the independent variable `time`, references by value
//! reference instead of index, `<EnumerationType>`, FMI 3.0's capability flags, and the
//! ModelStructure's `<Output>`, `<ContinuousStateDerivative>` and `<InitialUnknown>`.

use std::io;

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

use fmu_core::declaration::{ModelDeclaration, Slot};
use fmu_core::description::{CAPABILITIES, GENERATION_TOOL, TIME_VALUE_REFERENCE};
use fmu_core::variables::{Start, Type, Variable};
use fmu_core::Model;

use crate::structure::{dependencies, Dependencies, Dependency, Kind};
use crate::xml::{
    element, empty, enumeration_types, flag, log_categories_and_experiment, number,
    real_attributes, unit_definitions, units, Attributes, Xml,
};

/// The model's FMI 3.0 `modelDescription.xml`.
pub fn model_description_fmi3<M: Model>() -> String {
    let deps = dependencies::<M>();
    write(&M::DECLARATION, &deps, fmu_core::guid::<M>()).unwrap_or_default()
}

/// The value reference of the variable with 1-based ModelVariables index `index` (FMI 2.0's
/// way of referring, which [`Variable`] keeps).
fn value_reference_at(decl: &ModelDeclaration, index: usize) -> u32 {
    Variable::all(decl)
        .find(|v| v.index == index)
        .map_or(u32::MAX, |v| v.value_reference)
}

fn value_reference_of(decl: &ModelDeclaration, slot: Slot) -> u32 {
    value_reference_at(decl, decl.index_of(slot))
}

/// One typed variable element, every attribute as [`Variable`] gives it.
fn variable(xml: &mut Xml, decl: &ModelDeclaration, v: &Variable) -> io::Result<()> {
    let mut attrs: Attributes = vec![
        ("name", v.name.to_string()),
        ("valueReference", v.value_reference.to_string()),
    ];
    if !v.description.is_empty() {
        attrs.push(("description", v.description.to_string()));
    }
    attrs.push(("causality", v.causality.name().to_string()));
    attrs.push(("variability", v.variability.name().to_string()));
    if let Some(initial) = v.initial {
        attrs.push(("initial", initial.name().to_string()));
    }
    match v.kind {
        Type::Real {
            unit,
            nominal,
            derivative_of,
        } => {
            attrs.extend(real_attributes(&unit));
            if let Some(state) = derivative_of {
                attrs.push(("derivative", value_reference_at(decl, state).to_string()));
            }
            if let Some(Start::Real(value)) = v.start {
                attrs.push(("start", number(value)));
            }
            if let Some(nominal) = nominal {
                attrs.push(("nominal", number(nominal)));
            }
            empty(xml, "Float64", &attrs)
        }
        Type::Enumeration(declared) => {
            attrs.push(("declaredType", declared.name.to_string()));
            if let Some(Start::Enumeration(value)) = v.start {
                attrs.push(("start", value.to_string()));
            }
            empty(xml, "Enumeration", &attrs)
        }
    }
}

/// `<name valueReference=... dependencies=... dependenciesKind=.../>` of the ModelStructure.
fn unknown(
    xml: &mut Xml,
    name: &str,
    decl: &ModelDeclaration,
    slot: Slot,
    deps: &[Dependency],
) -> io::Result<()> {
    let references: Vec<String> = deps
        .iter()
        .map(|d| value_reference_of(decl, d.known).to_string())
        .collect();
    let kinds: Vec<&str> = deps.iter().map(|d| d.kind.name()).collect();
    empty(
        xml,
        name,
        &vec![
            ("valueReference", value_reference_of(decl, slot).to_string()),
            ("dependencies", references.join(" ")),
            ("dependenciesKind", kinds.join(" ")),
        ],
    )
}

/// Writes the FMI 3.0 document with `token` as its `instantiationToken`.
pub fn write(decl: &ModelDeclaration, deps: &Dependencies, token: &str) -> io::Result<String> {
    let mut xml = Writer::new_with_indent(Vec::new(), b' ', 2);
    let xml = &mut xml;
    xml.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let root: Attributes = vec![
        ("fmiVersion", "3.0".to_string()),
        ("modelName", decl.name.to_string()),
        ("instantiationToken", token.to_string()),
        ("description", decl.description.to_string()),
        ("generationTool", GENERATION_TOOL.to_string()),
        ("variableNamingConvention", "structured".to_string()),
    ];
    element(xml, "fmiModelDescription", &root, |xml| {
        let c = CAPABILITIES;
        // One binary for both interfaces: the same identifier and common capabilities, each
        // interface's own flags after them. Only what is implemented is declared.
        let interface = |own: Attributes| -> Attributes {
            let mut attributes: Attributes = vec![
                ("modelIdentifier", decl.name.to_string()),
                ("needsExecutionTool", flag(false)),
                ("canBeInstantiatedOnlyOncePerProcess", flag(false)),
                ("canGetAndSetFMUState", flag(c.can_get_and_set_fmu_state)),
                ("canSerializeFMUState", flag(c.can_serialize_fmu_state)),
                (
                    "providesDirectionalDerivatives",
                    flag(c.provides_directional_derivative),
                ),
                (
                    "providesAdjointDerivatives",
                    flag(c.provides_directional_derivative),
                ),
                ("providesPerElementDependencies", flag(false)),
            ];
            attributes.extend(own);
            attributes
        };
        empty(
            xml,
            "ModelExchange",
            &interface(vec![
                (
                    "needsCompletedIntegratorStep",
                    flag(!c.completed_integrator_step_not_needed),
                ),
                ("providesEvaluateDiscreteStates", flag(false)),
            ]),
        )?;
        empty(
            xml,
            "CoSimulation",
            &interface(vec![
                ("canHandleVariableCommunicationStepSize", flag(true)),
                (
                    "maxOutputDerivativeOrder",
                    c.max_output_derivative_order.to_string(),
                ),
                ("providesIntermediateUpdate", flag(false)),
                ("mightReturnEarlyFromDoStep", flag(false)),
                ("canReturnEarlyAfterIntermediateUpdate", flag(false)),
                ("hasEventMode", flag(false)),
                ("providesEvaluateDiscreteStates", flag(false)),
            ]),
        )?;
        unit_definitions(xml, decl)?;
        let types = enumeration_types(decl);
        if !types.is_empty() {
            element(xml, "TypeDefinitions", &vec![], |xml| {
                for declared in types {
                    let attributes = vec![
                        ("name", declared.name.to_string()),
                        ("description", declared.description.to_string()),
                    ];
                    element(xml, "EnumerationType", &attributes, |xml| {
                        for item in declared.items {
                            let item = vec![
                                ("name", item.name.to_string()),
                                ("value", item.value.to_string()),
                                ("description", item.description.to_string()),
                            ];
                            empty(xml, "Item", &item)?;
                        }
                        Ok(())
                    })?;
                }
                Ok(())
            })?;
        }
        log_categories_and_experiment(xml, decl)?;
        element(xml, "ModelVariables", &vec![], |xml| {
            // FMI 3.0 requires exactly one independent variable: time.
            let mut time: Attributes = vec![
                ("name", "time".to_string()),
                ("valueReference", TIME_VALUE_REFERENCE.to_string()),
                ("description", "Simulation time".to_string()),
                ("causality", "independent".to_string()),
                ("variability", "continuous".to_string()),
            ];
            if units(decl).iter().any(|u| u.name == "s") {
                time.push(("unit", "s".to_string()));
            }
            empty(xml, "Float64", &time)?;
            for v in Variable::all(decl) {
                variable(xml, decl, &v)?;
            }
            Ok(())
        })?;
        element(xml, "ModelStructure", &vec![], |xml| {
            // A state exposed as an output is itself: a constant factor of 1.
            for (i, s) in decl.states.iter().enumerate() {
                if s.initial.is_exact() {
                    let itself = Dependency {
                        known: Slot::State(i),
                        kind: Kind::Constant,
                    };
                    unknown(xml, "Output", decl, Slot::State(i), &[itself])?;
                }
            }
            for (i, d) in deps.outputs.iter().enumerate() {
                unknown(xml, "Output", decl, Slot::Output(i), d)?;
            }
            for (i, d) in deps.derivatives.iter().enumerate() {
                unknown(
                    xml,
                    "ContinuousStateDerivative",
                    decl,
                    Slot::Derivative(i),
                    d,
                )?;
            }
            // The calculated states, the state derivatives and the calculated outputs.
            for (i, d) in deps.initial_states.iter().enumerate() {
                if !decl.states[i].initial.is_exact() {
                    unknown(xml, "InitialUnknown", decl, Slot::State(i), d)?;
                }
            }
            for (i, d) in deps.initial_derivatives.iter().enumerate() {
                unknown(xml, "InitialUnknown", decl, Slot::Derivative(i), d)?;
            }
            for (i, d) in deps.initial_outputs.iter().enumerate() {
                if !decl.outputs[i].initial.is_exact() {
                    unknown(xml, "InitialUnknown", decl, Slot::Output(i), d)?;
                }
            }
            Ok(())
        })
    })?;
    let mut text = String::from_utf8(std::mem::take(xml.get_mut())).map_err(io::Error::other)?;
    text.push('\n');
    Ok(text)
}
