//! FMI 3.0 array variables over a model's scalars ([`Array`]): where each array's elements
//! are, and what FMI 3.0's value references mean in their presence. An array has the value
//! reference of its first element; a value reference of the array stands for all its
//! elements in row-major order (`nValues` counts elements); the value references of the
//! other elements are no variables of the FMI 3.0 description and are refused. FMI 2.0 sees
//! the scalars only.

use std::borrow::Cow;

use crate::declaration::{Array, ModelDeclaration};
use crate::instance::{FmiError, FmiResult};
use crate::variables::{Name, Variable};

/// An array of a declaration with its elements found: the value references
/// `value_reference .. value_reference + len`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    pub array: &'static Array,
    pub value_reference: u32,
    pub len: u32,
}

impl Placed {
    pub fn contains(&self, vr: u32) -> bool {
        (self.value_reference..self.value_reference + self.len).contains(&vr)
    }
}

/// The arrays of `decl` with the value reference of their first element (an array whose
/// first element is not declared has none, which [`check`] refuses).
pub fn placed(decl: &ModelDeclaration) -> impl Iterator<Item = Placed> + '_ {
    decl.arrays.iter().filter_map(move |array| {
        let first = Variable::all(decl).find(|v| v.name == Name::Plain(array.first))?;
        Some(Placed {
            array,
            value_reference: first.value_reference,
            len: array.len() as u32,
        })
    })
}

/// The array `vr` is an element of, with the element's 0-based index.
pub fn element_of(decl: &ModelDeclaration, vr: u32) -> Option<(Placed, u32)> {
    placed(decl)
        .find(|a| a.contains(vr))
        .map(|a| (a, vr - a.value_reference))
}

/// The scalars' value references behind the FMI 3.0 value references `vrs` (an array's
/// becomes all its elements'), checked against `n_values` values. Borrowed when the model
/// has no arrays.
pub fn element_references<'a>(
    decl: &ModelDeclaration,
    function: &str,
    vrs: &'a [u32],
    (count, n_values): (&str, usize),
) -> FmiResult<Cow<'a, [u32]>> {
    if decl.arrays.is_empty() {
        if vrs.len() != n_values {
            return Err(FmiError::error(format!(
                "{function}: {count} = {n_values} but there are {} value references; every \
                 variable of this FMU is a scalar",
                vrs.len()
            )));
        }
        return Ok(Cow::Borrowed(vrs));
    }
    let mut elements = Vec::with_capacity(n_values.min(vrs.len() * 16));
    for &vr in vrs {
        match element_of(decl, vr) {
            Some((a, 0)) => elements.extend(vr..vr + a.len),
            Some((a, k)) => {
                return Err(FmiError::error(format!(
                    "{function}: value reference {vr} is no variable of the FMI 3.0 description: \
                     it is element {} of the array {} (value reference {}), which has all its \
                     elements under that one",
                    k + 1,
                    a.array.name,
                    a.value_reference
                )))
            }
            None => elements.push(vr),
        }
    }
    if elements.len() != n_values {
        return Err(FmiError::error(format!(
            "{function}: {count} = {n_values} but the {} value references have {} elements \
             (an array counts each of its elements)",
            vrs.len(),
            elements.len()
        )));
    }
    Ok(Cow::Owned(elements))
}

/// The element `k` (0-based, row-major) of `array` as FMI 3.0 names it: the array's name
/// and the element's 1-based indices, `R[2,1]`.
pub fn element_name(array: &Placed, k: u32) -> String {
    let dimensions = array.array.dimensions;
    let mut indices = vec![String::new(); dimensions.len()];
    let mut rest = k;
    for (index, &size) in indices.iter_mut().zip(dimensions).rev() {
        *index = (rest % size.max(1) + 1).to_string();
        rest /= size.max(1);
    }
    format!("{}[{}]", array.array.name, indices.join(","))
}

/// How many scalars the FMI 3.0 value reference `vr` stands for.
pub fn len_of(decl: &ModelDeclaration, vr: u32) -> usize {
    element_of(decl, vr).map_or(1, |(a, _)| a.len as usize)
}

/// `Ok` when every array of `decl` lies over declared scalars: its first element exists,
/// and the scalars with the next value references, as many as it has elements, are of the
/// same section, causality, variability and unit; no scalar belongs to two arrays; no array
/// has a variable's name.
pub fn check(decl: &ModelDeclaration) -> Result<(), String> {
    let mut taken: Vec<Placed> = Vec::new();
    for array in decl.arrays {
        let here = format!("model {}: array {}", decl.name, array.name);
        let placed = placed(decl)
            .find(|p| std::ptr::eq(p.array, array))
            .ok_or_else(|| format!("{here}: its first element {} is no variable", array.first))?;
        if array.is_empty() {
            return Err(format!("{here}: it has no elements"));
        }
        if Variable::all(decl).any(|v| v.name.to_string() == array.name) {
            return Err(format!("{here}: a variable has that name"));
        }
        let first = Variable::all(decl)
            .find(|v| v.value_reference == placed.value_reference)
            .ok_or_else(|| format!("{here}: no first element"))?;
        for vr in placed.value_reference..placed.value_reference + placed.len {
            let v = Variable::all(decl)
                .find(|v| v.value_reference == vr)
                .ok_or_else(|| {
                    format!("{here}: value reference {vr} of an element is no variable")
                })?;
            let same_section = match (v.slot(), first.slot()) {
                (Some(a), Some(b)) => std::mem::discriminant(&a) == std::mem::discriminant(&b),
                _ => false,
            };
            if !same_section
                || v.causality != first.causality
                || v.variability != first.variability
                || v.unit().map(|u| u.name) != first.unit().map(|u| u.name)
            {
                return Err(format!(
                    "{here}: element {} (value reference {vr}) is not of the kind of {}",
                    v.name, first.name
                ));
            }
        }
        if let Some(other) = taken
            .iter()
            .find(|t| t.contains(placed.value_reference) || placed.contains(t.value_reference))
        {
            return Err(format!(
                "{here}: it shares elements with {}",
                other.array.name
            ));
        }
        taken.push(placed);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::Toy;
    use crate::Variables;

    const WITH_ARRAY: ModelDeclaration = ModelDeclaration {
        arrays: &[Array::new("ab", "a", &[2], "a and b")],
        ..<Toy as Variables>::DECLARATION
    };

    #[test]
    fn an_array_stands_for_its_elements_and_refuses_theirs() {
        assert_eq!(
            element_of(&WITH_ARRAY, 1).map(|(a, k)| (a.value_reference, k)),
            Some((0, 1))
        );
        let vrs = element_references(&WITH_ARRAY, "f", &[2, 0], ("nValues", 3)).unwrap();
        assert_eq!(&*vrs, &[2, 0, 1]);
        let element = element_references(&WITH_ARRAY, "f", &[1], ("nValues", 1)).unwrap_err();
        assert!(
            element.message.contains("element 2 of the array ab"),
            "{}",
            element.message
        );
        let count = element_references(&WITH_ARRAY, "f", &[0], ("nValues", 1)).unwrap_err();
        assert!(count
            .message
            .contains("nValues = 1 but the 1 value references have 2"));
        assert_eq!(len_of(&WITH_ARRAY, 0), 2);
        WITH_ARRAY.check().unwrap();
    }

    /// The compiled lookup's FMI 3.0 counts (what fmi3GetFloat64's fast path reads) agree
    /// with [`element_of`]: an array's length for its first element, none for the others,
    /// 1 for every other value reference below the table's end.
    #[test]
    fn the_lookup_counts_an_arrays_elements_as_element_of_does() {
        let lookup = crate::variables::Lookup::of(&WITH_ARRAY);
        for vr in 0..300 {
            let expected = match element_of(&WITH_ARRAY, vr) {
                Some((a, 0)) => Some(a.len as usize),
                Some(_) => None,
                None => Some(1),
            };
            let expected = expected.filter(|_| vr < 256);
            assert_eq!(lookup.fmi3_elements(vr), expected, "vr {vr}");
        }
    }

    #[test]
    fn an_element_is_named_by_its_one_based_indices_in_row_major_order() {
        static MATRIX: Array = Array::new("R", "R11", &[3, 3], "");
        let matrix = Placed {
            array: &MATRIX,
            value_reference: 70,
            len: 9,
        };
        let names: Vec<String> = (0..9).map(|k| element_name(&matrix, k)).collect();
        assert_eq!(
            names,
            [
                "R[1,1]", "R[1,2]", "R[1,3]", "R[2,1]", "R[2,2]", "R[2,3]", "R[3,1]", "R[3,2]",
                "R[3,3]"
            ]
        );
        let (vector, k) = element_of(&WITH_ARRAY, 1).unwrap();
        assert_eq!(element_name(&vector, k), "ab[2]");
    }

    #[test]
    fn a_scalar_model_borrows_and_counts_one_value_per_reference() {
        let decl = <Toy as Variables>::DECLARATION;
        let vrs = element_references(&decl, "f", &[0, 1], ("nValues", 2)).unwrap();
        assert!(matches!(vrs, Cow::Borrowed(_)));
        assert!(element_references(&decl, "f", &[0], ("nSeed", 2)).is_err());
    }

    #[test]
    fn arrays_over_other_sections_unknown_names_or_each_other_are_refused() {
        const CASES: [(&[Array], &str); 4] = [
            (
                &[Array::new("bu", "b", &[2], "")],
                "is not of the kind of b",
            ),
            (&[Array::new("zz", "nothing", &[2], "")], "is no variable"),
            (
                &[Array::new("a", "a", &[2], "")],
                "a variable has that name",
            ),
            (
                &[
                    Array::new("ab", "a", &[2], ""),
                    Array::new("b1", "b", &[1], ""),
                ],
                "shares elements with ab",
            ),
        ];
        for (arrays, why) in CASES {
            let decl = ModelDeclaration {
                arrays,
                ..<Toy as Variables>::DECLARATION
            };
            let error = decl.check().unwrap_err();
            assert!(error.contains(why), "{error}");
        }
    }
}
