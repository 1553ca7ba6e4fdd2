//! `fmu-describe`: the model description as a build product. The packager (`build-fmu`) links
//! this crate; an FMU's library never does, so the shipped `.so` holds no XML writer, no
//! quick-xml and no structure analysis.
//!
//! - [`structure`]: the ModelStructure dependencies and their kinds, found by differentiating
//!   the model's equations (dual numbers) at pseudo-random points.
//! - [`xml`]: the `modelDescription.xml` writer; every variable's attributes come from
//!   [`fmu_core::variables::Variable`], the GUID is the library's compile-time constant
//!   [`fmu_core::guid`].
//! - [`xml3`]: the FMI 3.0 `modelDescription.xml` from the same declaration and structure.

pub mod structure;
pub mod xml;
pub mod xml3;

pub use xml::model_description;
pub use xml3::model_description_fmi3;

#[cfg(test)]
mod tests;
