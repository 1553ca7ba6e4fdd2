//! `declare_model!`, re-exported as `fmu_core::declare_model!`: a model's one declaration,
//! expanded into
//!
//! - the `fmu_core::ModelDeclaration` the runtime, the XML writer and the packager read
//!   (`pub const DECLARATION`), with the value references assigned here;
//! - the typed views of its variables, `#[repr(C)]` structs generic over the scalar, one field
//!   per variable: `Parameters<T>`, `Inputs<T>`, `States<T>` (also the derivatives' view) and
//!   `Outputs<T>`, each with `START` (the start values) for `T = f64`;
//! - `impl fmu_core::Variables for Model`, which ties the views to the model type, with
//!   `NOMINALS`, the states' nominal values read from the declaration as one table.
//!
//! A proc-macro rather than `macro_rules!` because the value references are assigned and
//! checked while the macro expands: a clash, a reserved value reference or a name declared
//! twice is a compile error naming the model and both variables, pointing at the variable.
//! The grammar and an example are in `fmu_core::model`'s documentation.

use proc_macro2::{Span, TokenStream};
use quote::{format_ident, quote, quote_spanned};
use syn::parse::{Parse, ParseStream};
use syn::{braced, Attribute, Expr, Ident, LitInt, Token};

/// Value references from here up belong to the runtime (`solver`, `fixed_step`); the same
/// number as `fmu_core::solver::settings::FIRST_RESERVED_VALUE_REFERENCE` (a test there
/// keeps them equal).
const FIRST_RESERVED_VALUE_REFERENCE: u64 = 1_000_000_000;

#[proc_macro]
pub fn declare_model(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    match syn::parse::<ModelInput>(input).and_then(|model| expand(&model)) {
        Ok(tokens) => tokens.into(),
        Err(error) => error.to_compile_error().into(),
    }
}

/// One variable: `name @ 12: expression`, the `@ 12` optional.
struct Variable {
    attributes: Vec<Attribute>,
    name: Ident,
    value_reference: Option<LitInt>,
    spec: Expr,
}

/// A group: `parameters @ 0: { ... }`, the `@ 0` optional.
#[derive(Default)]
struct Group {
    base: Option<LitInt>,
    variables: Vec<Variable>,
}

struct ModelInput {
    model: Ident,
    description: Option<Expr>,
    parameters: Group,
    inputs: Group,
    states: Group,
    /// `derivatives @ +10`: der(x) has the value reference of x plus this.
    derivative_offset: Option<LitInt>,
    outputs: Group,
    default_experiment: Option<Expr>,
    documentation: Option<Expr>,
    arrays: Option<Expr>,
}

fn parse_base(input: ParseStream) -> syn::Result<Option<LitInt>> {
    if input.peek(Token![@]) {
        input.parse::<Token![@]>()?;
        Ok(Some(input.parse()?))
    } else {
        Ok(None)
    }
}

fn parse_variables(input: ParseStream) -> syn::Result<Vec<Variable>> {
    let content;
    braced!(content in input);
    let mut variables = Vec::new();
    while !content.is_empty() {
        let attributes = content.call(Attribute::parse_outer)?;
        let name: Ident = content.parse()?;
        let value_reference = parse_base(&content)?;
        content.parse::<Token![:]>()?;
        let spec: Expr = content.parse()?;
        variables.push(Variable {
            attributes,
            name,
            value_reference,
            spec,
        });
        if content.is_empty() {
            break;
        }
        content.parse::<Token![,]>()?;
    }
    Ok(variables)
}

impl Parse for ModelInput {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let model: Ident = input.parse()?;
        let content;
        braced!(content in input);
        let mut this = ModelInput {
            model,
            description: None,
            parameters: Group::default(),
            inputs: Group::default(),
            states: Group::default(),
            derivative_offset: None,
            outputs: Group::default(),
            default_experiment: None,
            documentation: None,
            arrays: None,
        };
        let mut seen: Vec<String> = Vec::new();
        while !content.is_empty() {
            let key: Ident = content.parse()?;
            let name = key.to_string();
            if seen.contains(&name) {
                return Err(syn::Error::new(
                    key.span(),
                    format!("`{name}` is given twice"),
                ));
            }
            seen.push(name.clone());
            match name.as_str() {
                "description" | "default_experiment" | "documentation" | "arrays" => {
                    content.parse::<Token![:]>()?;
                    let value: Expr = content.parse()?;
                    match name.as_str() {
                        "description" => this.description = Some(value),
                        "default_experiment" => this.default_experiment = Some(value),
                        "arrays" => this.arrays = Some(value),
                        _ => this.documentation = Some(value),
                    }
                }
                "parameters" | "inputs" | "states" | "outputs" => {
                    let base = parse_base(&content)?;
                    if name == "states" && content.peek(Token![,]) {
                        content.parse::<Token![,]>()?;
                        let derivatives: Ident = content.parse()?;
                        if derivatives != "derivatives" {
                            return Err(syn::Error::new(
                                derivatives.span(),
                                "expected `derivatives @ +N` after `states @ M,`",
                            ));
                        }
                        content.parse::<Token![@]>()?;
                        content.parse::<Token![+]>()?;
                        this.derivative_offset = Some(content.parse()?);
                    }
                    content.parse::<Token![:]>()?;
                    let group = Group {
                        base,
                        variables: parse_variables(&content)?,
                    };
                    match name.as_str() {
                        "parameters" => this.parameters = group,
                        "inputs" => this.inputs = group,
                        "states" => this.states = group,
                        _ => this.outputs = group,
                    }
                }
                _ => {
                    return Err(syn::Error::new(
                        key.span(),
                        format!(
                        "unknown key `{name}`: a model declares description, parameters, inputs, \
                             states, outputs, default_experiment and documentation (and may \
                             declare arrays)"
                    ),
                    ))
                }
            }
            if content.is_empty() {
                break;
            }
            content.parse::<Token![,]>()?;
        }
        for (key, given) in [
            ("description", this.description.is_some()),
            ("default_experiment", this.default_experiment.is_some()),
            ("documentation", this.documentation.is_some()),
        ] {
            if !given {
                return Err(syn::Error::new(
                    this.model.span(),
                    format!("model {}: `{key}` is missing", this.model),
                ));
            }
        }
        Ok(this)
    }
}

/// The value references of every variable, in ModelVariables order.
#[derive(Debug, PartialEq)]
struct ValueReferences {
    parameters: Vec<u32>,
    inputs: Vec<u32>,
    states: Vec<u32>,
    derivatives: Vec<u32>,
    outputs: Vec<u32>,
}

fn literal(value: &LitInt) -> syn::Result<u64> {
    value.base10_parse::<u64>()
}

/// Value references in declaration order (parameters, inputs, states, derivatives,
/// outputs), each one after the previous variable's, unless a group (`inputs @ 10`) or a
/// variable (`alpha @ 26`) gives its own, from which the count goes on; with
/// `derivatives @ +K`, der(x) has x's value reference plus K. Refuses clashes, reserved and
/// out-of-range value references and names declared twice, naming the model and the
/// variables.
fn assign(model: &ModelInput) -> syn::Result<ValueReferences> {
    let name = &model.model;
    let mut next: u64 = 0;
    // (value reference, variable name as in ModelVariables, where it is declared)
    let mut taken: Vec<(u64, String, Span)> = Vec::new();
    let mut check = |vr: u64, variable: String, span: Span| -> syn::Result<u32> {
        if vr >= FIRST_RESERVED_VALUE_REFERENCE {
            return Err(syn::Error::new(
                span,
                format!(
                    "model {name}: value reference {vr} of {variable} is reserved for the runtime \
                     (from {FIRST_RESERVED_VALUE_REFERENCE} up: solver, fixed_step)"
                ),
            ));
        }
        if let Some((_, other, _)) = taken.iter().find(|(v, _, _)| *v == vr) {
            return Err(syn::Error::new(
                span,
                format!(
                    "model {name}: value reference {vr} is used by both {other} and {variable}"
                ),
            ));
        }
        if let Some((_, other, _)) = taken.iter().find(|(_, n, _)| *n == variable) {
            return Err(syn::Error::new(
                span,
                format!("model {name}: variable name {other} is declared twice"),
            ));
        }
        taken.push((vr, variable, span));
        Ok(vr as u32)
    };
    let group = |group: &Group,
                 next: &mut u64,
                 taken: &mut dyn FnMut(u64, String, Span) -> syn::Result<u32>| {
        if let Some(base) = &group.base {
            *next = literal(base)?;
        }
        group
            .variables
            .iter()
            .map(|v| {
                if let Some(explicit) = &v.value_reference {
                    *next = literal(explicit)?;
                }
                let span = v
                    .value_reference
                    .as_ref()
                    .map_or(v.name.span(), |l| l.span());
                let vr = taken(*next, v.name.to_string(), span)?;
                *next += 1;
                Ok(vr)
            })
            .collect::<syn::Result<Vec<u32>>>()
    };
    let parameters = group(&model.parameters, &mut next, &mut check)?;
    let inputs = group(&model.inputs, &mut next, &mut check)?;
    let states = group(&model.states, &mut next, &mut check)?;
    let offset = model.derivative_offset.as_ref().map(literal).transpose()?;
    let derivatives = model
        .states
        .variables
        .iter()
        .zip(&states)
        .map(|(v, &state_vr)| {
            let vr = match offset {
                Some(offset) => u64::from(state_vr) + offset,
                None => next,
            };
            next = vr + 1;
            let span = model
                .derivative_offset
                .as_ref()
                .map_or(v.name.span(), |l| l.span());
            check(vr, format!("der({})", v.name), span)
        })
        .collect::<syn::Result<Vec<u32>>>()?;
    let outputs = group(&model.outputs, &mut next, &mut check)?;
    Ok(ValueReferences {
        parameters,
        inputs,
        states,
        derivatives,
        outputs,
    })
}

/// The view struct of one group, or an alias of `fmu_core::NoVariables` when it is empty.
fn view(kind: &str, doc: &str, start: TokenStream, group: &Group, table: &Ident) -> TokenStream {
    let view = format_ident!("{kind}");
    if group.variables.is_empty() {
        let doc = format!("{doc}: none.");
        return quote! {
            #[doc = #doc]
            pub type #view<T> = ::fmu_core::NoVariables<T>;
        };
    }
    let fields = group.variables.iter().map(|v| {
        let (name, attributes) = (&v.name, &v.attributes);
        quote! { #(#attributes)* pub #name: T }
    });
    let names: Vec<&Ident> = group.variables.iter().map(|v| &v.name).collect();
    let indices = 0..names.len();
    let count = names.len();
    let starts = (0..count).map(|i| {
        let start = start.clone();
        quote! { ::fmu_core::declaration::#start(&DECLARATION.#table[#i]) }
    });
    let doc = format!(
        "{doc}, one field per variable in declaration order, generic over the scalar; \
         `#[repr(C)]`, so the runtime views its slices as this struct without a copy."
    );
    quote! {
        #[doc = #doc]
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        #[allow(non_snake_case)]
        pub struct #view<T> {
            #(#fields,)*
        }

        // SAFETY: `#[repr(C)]` with exactly `LEN` fields, all of type `T`.
        unsafe impl<T: Copy> ::fmu_core::View<T> for #view<T> {
            const LEN: usize = #count;
            fn from_fn(mut value: impl FnMut(usize) -> T) -> Self {
                #view { #(#names: value(#indices),)* }
            }
        }

        impl #view<f64> {
            /// The declared start values (0 where a variable has none).
            pub const START: #view<f64> = #view { #(#names: #starts,)* };
        }
    }
}

fn expand(model: &ModelInput) -> syn::Result<TokenStream> {
    let vrs = assign(model)?;
    let name = &model.model;
    let model_name = name.to_string();
    let description = &model.description;
    let default_experiment = &model.default_experiment;
    let documentation = &model.documentation;
    let arrays = match &model.arrays {
        Some(arrays) => quote!(#arrays),
        None => quote!(&[]),
    };

    let entries = |group: &Group, ty: TokenStream, vrs: &[u32]| {
        let entries = group.variables.iter().zip(vrs).map(|(v, vr)| {
            let (variable, spec) = (v.name.to_string(), &v.spec);
            quote_spanned! {v.name.span()=>
                #ty { name: #variable, value_reference: #vr, ..#spec }
            }
        });
        quote! { &[#(#entries),*] }
    };
    let parameters = entries(&model.parameters, quote!(::fmu_core::Real), &vrs.parameters);
    let inputs = entries(&model.inputs, quote!(::fmu_core::Real), &vrs.inputs);
    let outputs = entries(&model.outputs, quote!(::fmu_core::Output), &vrs.outputs);
    let states = {
        let entries = model
            .states
            .variables
            .iter()
            .zip(vrs.states.iter().zip(&vrs.derivatives))
            .map(|(v, (vr, der))| {
                let (variable, spec) = (v.name.to_string(), &v.spec);
                quote_spanned! {v.name.span()=>
                    ::fmu_core::State {
                        name: #variable,
                        value_reference: #vr,
                        derivative_value_reference: #der,
                        ..#spec
                    }
                }
            });
        quote! { &[#(#entries),*] }
    };

    let state_indices = 0..model.states.variables.len();
    let table = |t: &str| Ident::new(t, Span::call_site());
    let views = [
        view(
            "Parameters",
            &format!("The parameters of {model_name}"),
            quote!(real_start),
            &model.parameters,
            &table("parameters"),
        ),
        view(
            "Inputs",
            &format!("The inputs of {model_name}"),
            quote!(real_start),
            &model.inputs,
            &table("inputs"),
        ),
        view(
            "States",
            &format!(
                "The continuous states of {model_name}, and in the same fields their time \
                 derivatives"
            ),
            quote!(state_start),
            &model.states,
            &table("states"),
        ),
        view(
            "Outputs",
            &format!("The outputs of {model_name}"),
            quote!(output_start),
            &model.outputs,
            &table("outputs"),
        ),
    ];
    let declaration_doc = format!(
        "The declaration of {model_name}, written by `fmu_core::declare_model!`: what the runtime, \
         the modelDescription.xml writer and the packager read."
    );
    Ok(quote! {
        #[doc = #declaration_doc]
        pub const DECLARATION: ::fmu_core::ModelDeclaration = ::fmu_core::ModelDeclaration {
            name: #model_name,
            description: #description,
            parameters: #parameters,
            inputs: #inputs,
            states: #states,
            outputs: #outputs,
            arrays: #arrays,
            default_experiment: #default_experiment,
            documentation: #documentation,
        };

        #(#views)*

        impl ::fmu_core::Variables for #name {
            const DECLARATION: ::fmu_core::ModelDeclaration = DECLARATION;
            const NOMINALS: &'static [f64] = &[#(DECLARATION.states[#state_indices].nominal),*];
            type Parameters<T: Copy> = Parameters<T>;
            type Inputs<T: Copy> = Inputs<T>;
            type States<T: Copy> = States<T>;
            type Outputs<T: Copy> = Outputs<T>;
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(text: &str) -> ModelInput {
        syn::parse_str(text).unwrap()
    }

    const COMMON: &str = "description: \"\", default_experiment: E, documentation: D";

    #[test]
    fn value_references_follow_declaration_order_unless_given() {
        let m = model(&format!(
            "M {{ {COMMON}, parameters: {{ a: X, b: X }}, inputs @ 10: {{ u: X }}, \
             states: {{ x: S, v @ 20: S }}, outputs: {{ y: O, z @ 5: O, w: O }} }}"
        ));
        assert_eq!(
            assign(&m).unwrap(),
            ValueReferences {
                parameters: vec![0, 1],
                inputs: vec![10],
                states: vec![11, 20],
                derivatives: vec![21, 22],
                outputs: vec![23, 5, 6],
            }
        );
    }

    #[test]
    fn derivative_offset_mirrors_the_states() {
        let m = model(&format!(
            "M {{ {COMMON}, states @ 20, derivatives @ +30: {{ x: S, y: S, w @ 29: S }}, \
             outputs @ 70: {{ r: O }} }}"
        ));
        let vrs = assign(&m).unwrap();
        assert_eq!(vrs.states, vec![20, 21, 29]);
        assert_eq!(vrs.derivatives, vec![50, 51, 59]);
        assert_eq!(vrs.outputs, vec![70]);
    }

    #[test]
    fn a_clash_names_the_model_and_both_variables() {
        let m = model(&format!(
            "Pendulum {{ {COMMON}, parameters: {{ m1: X, m2: X }}, inputs @ 1: {{ tau: X }} }}"
        ));
        let message = assign(&m).unwrap_err().to_string();
        assert_eq!(
            message,
            "model Pendulum: value reference 1 is used by both m2 and tau"
        );
        // A derivative that lands on a state's value reference.
        let m = model(&format!(
            "Pendulum {{ {COMMON}, states @ 20, derivatives @ +1: {{ q1: S, q2: S }} }}"
        ));
        let message = assign(&m).unwrap_err().to_string();
        assert_eq!(
            message,
            "model Pendulum: value reference 21 is used by both q2 and der(q1)"
        );
    }

    #[test]
    fn reserved_value_references_and_names_declared_twice_are_refused() {
        let m = model(&format!(
            "M {{ {COMMON}, parameters: {{ a @ 1000000000: X }} }}"
        ));
        let message = assign(&m).unwrap_err().to_string();
        assert!(
            message.starts_with("model M: value reference 1000000000 of a is reserved"),
            "{message}"
        );
        let m = model(&format!(
            "M {{ {COMMON}, inputs: {{ q: X }}, outputs: {{ q: O }} }}"
        ));
        let message = assign(&m).unwrap_err().to_string();
        assert_eq!(message, "model M: variable name q is declared twice");
    }

    #[test]
    fn a_missing_key_or_an_unknown_one_is_refused() {
        let missing = syn::parse_str::<ModelInput>("M { description: \"\" }");
        assert!(missing
            .err()
            .unwrap()
            .to_string()
            .contains("`default_experiment` is missing"));
        let unknown = syn::parse_str::<ModelInput>(&format!("M {{ {COMMON}, stats: {{}} }}"));
        assert!(unknown
            .err()
            .unwrap()
            .to_string()
            .contains("unknown key `stats`"));
    }

    #[test]
    fn the_expansion_writes_the_declaration_and_the_views() {
        let m = model(&format!(
            "M {{ {COMMON}, parameters: {{ a: X }}, outputs: {{ y: O }} }}"
        ));
        let text = expand(&m).unwrap().to_string();
        assert!(text.contains("pub struct Parameters < T >"), "{text}");
        assert!(
            text.contains("pub type States < T > = :: fmu_core :: NoVariables < T >"),
            "{text}"
        );
        assert!(text.contains("value_reference : 1u32"), "{text}");
    }
}
