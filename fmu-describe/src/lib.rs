//! `fmu-describe`: the model description as a build product. The packager (`build-fmu`) links
//! this crate; an FMU's library never does, so the shipped `.so` holds no XML writer, no
//! quick-xml and no structure analysis.
//!
//! - [`structure`]: the ModelStructure dependencies and their kinds, found by differentiating
//!   the model's equations (dual numbers) at pseudo-random points.
//! - [`xml`]: the `modelDescription.xml` writer; every variable's attributes come from
//!   [`fmu_core::variables::Variable`], the GUID is the library's compile-time constant
//!   [`fmu_core::guid`].

pub mod structure;
pub mod xml;

pub use xml::model_description;

#[cfg(test)]
mod tests;
