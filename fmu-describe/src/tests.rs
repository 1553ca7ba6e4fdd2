//! The model description of the runtime's test model `Toy` (fmu_core::test_model): each kind
//! of variable the declaration knows, a parameter whose default is 0, an exact and a calculated
//! state, an exact and a calculated output.

use fmu_core::test_model::Toy;
use quick_xml::events::Event;
use quick_xml::Reader;

use crate::model_description;

type Element = (String, Vec<(String, String)>);

/// (element name, attributes) of every element, in document order.
fn elements(text: &str) -> Vec<Element> {
    let mut reader = Reader::from_str(text);
    let mut out = Vec::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                            a.unescape_value().unwrap().into_owned(),
                        )
                    })
                    .collect();
                out.push((name, attrs));
            }
            Event::Eof => return out,
            _ => {}
        }
    }
}

fn attr<'a>(e: &'a Element, key: &str) -> Option<&'a str> {
    e.1.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

fn variable<'a>(all: &'a [Element], name: &str) -> (&'a Element, &'a Element) {
    let at = all
        .iter()
        .position(|e| e.0 == "ScalarVariable" && attr(e, "name") == Some(name))
        .unwrap();
    (&all[at], &all[at + 1])
}

#[test]
fn the_guid_attribute_is_the_librarys_compile_time_constant() {
    let (text, guid) = model_description::<Toy>();
    assert_eq!(guid, fmu_core::guid::<Toy>());
    assert_eq!(attr(&elements(&text)[0], "guid"), Some(guid.as_str()));
}

#[test]
fn variables_follow_the_declaration_with_derivatives_pointing_at_their_states() {
    let (text, _) = model_description::<Toy>();
    let all = elements(&text);
    let names: Vec<&str> = all
        .iter()
        .filter(|e| e.0 == "ScalarVariable")
        .map(|e| attr(e, "name").unwrap())
        .collect();
    // The runtime's solver parameters follow the model's own variables.
    assert_eq!(
        names,
        [
            "a",
            "b",
            "u",
            "x0",
            "x1",
            "der(x0)",
            "der(x1)",
            "y0",
            "y1",
            "solver",
            "fixed_step"
        ]
    );
    let derivatives: Vec<&str> = all.iter().filter_map(|e| attr(e, "derivative")).collect();
    assert_eq!(derivatives, ["4", "5"]);
}

#[test]
fn causality_variability_initial_and_start_follow_the_kind_of_variable() {
    let (text, _) = model_description::<Toy>();
    let all = elements(&text);
    let head = |name: &str| {
        let (v, _) = variable(&all, name);
        (
            attr(v, "causality").unwrap().to_string(),
            attr(v, "variability").unwrap().to_string(),
            attr(v, "initial").map(str::to_string),
        )
    };
    let h =
        |c: &str, v: &str, i: Option<&str>| (c.to_string(), v.to_string(), i.map(str::to_string));
    assert_eq!(head("a"), h("parameter", "fixed", Some("exact")));
    assert_eq!(head("u"), h("input", "continuous", None));
    assert_eq!(head("x0"), h("output", "continuous", Some("exact")));
    assert_eq!(head("x1"), h("local", "continuous", Some("calculated")));
    assert_eq!(
        head("der(x1)"),
        h("local", "continuous", Some("calculated"))
    );
    assert_eq!(head("y0"), h("output", "continuous", Some("exact")));
    assert_eq!(head("y1"), h("output", "continuous", Some("calculated")));
    assert_eq!(head("solver"), h("parameter", "fixed", Some("exact")));
    assert_eq!(head("fixed_step"), h("parameter", "fixed", Some("exact")));
    let (_, solver) = variable(&all, "solver");
    assert_eq!(solver.0, "Enumeration");
    assert_eq!(attr(solver, "declaredType"), Some("Solver"));
    let (_, y1) = variable(&all, "y1");
    assert_eq!(attr(y1, "start"), None, "a calculated output has no start");
    let (_, x0) = variable(&all, "x0");
    assert_eq!(attr(x0, "start"), Some("1"));
    assert_eq!(attr(x0, "nominal"), Some("1"));
}

#[test]
fn model_structure_lists_outputs_derivatives_and_initial_unknowns_with_exact_dependencies() {
    let (text, _) = model_description::<Toy>();
    let all = elements(&text);
    let section = |name: &str| -> Vec<(String, String)> {
        let start = all.iter().position(|e| e.0 == name).unwrap();
        all[start + 1..]
            .iter()
            .take_while(|e| e.0 == "Unknown")
            .map(|e| {
                (
                    attr(e, "index").unwrap().to_string(),
                    attr(e, "dependencies").unwrap().to_string(),
                )
            })
            .collect()
    };
    let pairs = |v: &[(&str, &str)]| {
        v.iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect::<Vec<_>>()
    };
    // Indices: a 1, b 2, u 3, x0 4, x1 5, der(x0) 6, der(x1) 7, y0 8, y1 9.
    assert_eq!(
        section("Outputs"),
        pairs(&[("4", "4"), ("8", "5"), ("9", "4 5")])
    );
    assert_eq!(section("Derivatives"), pairs(&[("6", "3 4"), ("7", "5")]));
    assert_eq!(
        section("InitialUnknowns"),
        pairs(&[("5", "8"), ("6", "2 3 4"), ("7", "1 8"), ("9", "4 8")])
    );
}

#[test]
fn every_unit_is_defined_once_with_its_base_units() {
    let (text, _) = model_description::<Toy>();
    let all = elements(&text);
    let units: Vec<&str> = all
        .iter()
        .filter(|e| e.0 == "Unit")
        .map(|e| attr(e, "name").unwrap())
        .collect();
    // "s" is the unit of the runtime's fixed_step.
    assert_eq!(units, ["1/s", "1", "s"]);
    let per_second = all
        .iter()
        .position(|e| e.0 == "Unit" && attr(e, "name") == Some("1/s"))
        .unwrap();
    assert_eq!(all[per_second + 1].1, vec![("s".into(), "-1".into())]);
}
