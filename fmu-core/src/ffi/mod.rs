//! The C boundary. [`export_fmi2!`](crate::export_fmi2) writes the 44 `extern "C"` functions
//! of FMI 2.0 (Model Exchange and Co-Simulation) for one model from the table of
//! [`crate::fmi2_api`]; each forwards to the generic function of the same name here, which
//! checks the pointer and the call sequence of the instance's interface, catches panics, and
//! turns a typed error into an `fmi2Status` plus one log line. Nothing unwinds into the host.
//!
//! - `boundary`: what every call does around its body (pointer, call sequence, panics, the
//!   error's log line) and the host's arrays as slices;
//! - `lifecycle`: instantiation, freeing, logging settings, initialization, termination;
//! - `values`: `fmi2Get*` / `fmi2Set*`;
//! - `fmu_states`: FMU states and their serialization;
//! - `partials`: directional, input and output derivatives;
//! - `model_exchange`, `co_simulation`: the functions of one interface;
//! - `export`: the `export_fmi2!` macro.
//!
//! Safety: every `unsafe fn` here has the same contract, FMI 2.0's pointer rules: a component
//! is NULL or what an `fmi2Instantiate` returned, and a non-NULL array holds as many elements
//! as its count says.
#![allow(clippy::missing_safety_doc)]

pub(crate) mod boundary;
mod co_simulation;
mod export;
pub(crate) mod fmu_states;
pub(crate) mod lifecycle;
mod model_exchange;
pub(crate) mod partials;
pub(crate) mod values;

pub use boundary::{log_call, unlogged, Component, MAX_VALUE_REFERENCES};
pub use co_simulation::*;
pub use fmu_states::*;
pub use lifecycle::*;
pub use model_exchange::*;
pub use partials::*;
pub use values::*;
