//! The dependency structure of a model (ModelStructure's `dependencies` and
//! `dependenciesKind`), found from the model's own equations by forward-mode differentiation
//! ([`crate::derivatives::Duals`]) at several pseudo-random points: an entry that is non-zero
//! anywhere is a dependency. Structural zeros stay zero exactly; an accidental zero at every
//! point has probability zero. The last point lies close to the start values (a thousandth
//! of the usual spread): a controller that saturates is unsaturated there, near its operating
//! point, while the points far from it may all saturate and hide the inputs and gains its
//! output depends on.
//!
//! A dependency is `constant` (the known enters as c * v with c a constant) when its partial
//! derivative is bitwise the same number at every point, although parameters, inputs, states
//! and exact outputs all differ between the points (e.g. der(q1) = dq1: always exactly 1).
//! Anything else is `dependent`, which is always a correct description: a factor that only
//! depends on parameters ("fixed") is reported as `dependent` too.

use fmu_core::declaration::Slot;
use fmu_core::derivatives::Duals;
use fmu_core::split_mix::SplitMix;
use fmu_core::variables::{Phase, Variable};
use fmu_core::Model;

/// How a known enters an unknown (`dependenciesKind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// No particular structure.
    Dependent,
    /// As c * v with a constant c.
    Constant,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Dependent => "dependent",
            Kind::Constant => "constant",
        }
    }
}

/// One entry of a `dependencies` list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dependency {
    pub known: Slot,
    pub kind: Kind,
}

/// Which knowns each unknown depends on, and how.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dependencies {
    /// Per state derivative: the inputs and states it depends on.
    pub derivatives: Vec<Vec<Dependency>>,
    /// Per output: the inputs and states it depends on.
    pub outputs: Vec<Vec<Dependency>>,
    /// Per output, at initialization: the knowns of initialization it depends on (parameters,
    /// inputs, and the states and outputs with `initial="exact"`).
    pub initial_outputs: Vec<Vec<Dependency>>,
    /// Per state derivative, at initialization: the knowns of initialization.
    pub initial_derivatives: Vec<Vec<Dependency>>,
    /// Per state, at initialization: the knowns of initialization a calculated state is
    /// computed from (for an exact state, itself).
    pub initial_states: Vec<Vec<Dependency>>,
}

/// Eight pseudo-random points and one near the start values.
const POINTS: usize = 9;

/// The partial derivatives of one unknown with respect to one known, one per point.
type Partials = [f64; POINTS];

/// Per unknown, per known: the partial derivatives at every point.
type Table = Vec<Vec<Partials>>;

fn table(unknowns: usize, knowns: usize) -> Table {
    vec![vec![[0.0; POINTS]; knowns]; unknowns]
}

fn classify(partials: &Partials) -> Option<Kind> {
    if partials.iter().all(|d| *d == 0.0) {
        None
    } else if partials
        .iter()
        .all(|d| d.to_bits() == partials[0].to_bits())
    {
        Some(Kind::Constant)
    } else {
        Some(Kind::Dependent)
    }
}

/// The knowns each unknown depends on, and how, from the partials over `knowns`.
fn select(partials: &Table, knowns: &[Slot]) -> Vec<Vec<Dependency>> {
    partials
        .iter()
        .map(|row| {
            knowns
                .iter()
                .zip(row)
                .filter_map(|(slot, partials)| {
                    classify(partials).map(|kind| Dependency { known: *slot, kind })
                })
                .collect()
        })
        .collect()
}

/// Writes the partials of the unknowns `unknown(i)` at `point`, column `k`, after an evaluation.
fn record(partials: &mut Table, duals: &Duals, unknown: fn(usize) -> Slot, k: usize, point: usize) {
    for (i, row) in partials.iter_mut().enumerate() {
        row[k][point] = duals.tangent(unknown(i));
    }
}

pub fn dependencies<M: Model>() -> Dependencies {
    let d = &M::DECLARATION;
    let (nx, ny) = (d.states.len(), d.outputs.len());
    // Knowns in ModelVariables order, as fmu_core::variables defines them for each phase.
    let knowns = |phase: Phase| -> Vec<Slot> {
        Variable::all(d)
            .filter(|v| v.is_structure_known(phase))
            .filter_map(|v| v.slot())
            .collect()
    };
    let running = knowns(Phase::Running);
    let initial = knowns(Phase::Initialization);
    let mut dx_running = table(nx, running.len());
    let mut y_running = table(ny, running.len());
    let mut dx_init = table(nx, initial.len());
    let mut y_init = table(ny, initial.len());
    let mut x_init = table(nx, initial.len());
    let typical: Vec<f64> = d
        .parameters
        .iter()
        .map(|v| {
            let sizes: Vec<f64> = d
                .parameters
                .iter()
                .filter(|w| w.unit.name == v.unit.name && w.start != 0.0)
                .map(|w| w.start.abs())
                .collect();
            if sizes.is_empty() {
                1.0
            } else {
                sizes.iter().sum::<f64>() / sizes.len() as f64
            }
        })
        .collect();
    let mut duals = Duals::new(d);
    let mut rng = SplitMix(0x5EED_F00D);
    for point in 0..POINTS {
        let scale = if point == POINTS - 1 { 1e-3 } else { 1.0 };
        let mut spread = || scale * rng.next_signed();
        // Parameters near their defaults (keeping their sign), inputs, states and exact
        // outputs spread around their start values by their nominal size. A parameter whose
        // default is 0 (a product of inertia) is spread by a tenth of the typical size of the
        // parameters of its unit: held at 0, it would hide the dependencies it creates.
        let p: Vec<f64> = d
            .parameters
            .iter()
            .zip(&typical)
            .map(|(v, size)| {
                let spread = spread();
                if v.start == 0.0 {
                    0.1 * size * spread
                } else {
                    v.start * (1.0 + 0.3 * spread)
                }
            })
            .collect();
        let u: Vec<f64> = d.inputs.iter().map(|v| v.start + spread()).collect();
        let mut x: Vec<f64> = d
            .states
            .iter()
            .map(|s| s.start_value() + s.nominal * spread())
            .collect();
        let y: Vec<f64> = d
            .outputs
            .iter()
            .map(|o| match o.initial.start() {
                Some(start) => start + spread(),
                None => 0.0,
            })
            .collect();
        if point == POINTS - 1 {
            // A calculated state has no start value: near the start it is what
            // initialization makes of the values there (a unit quaternion, not the
            // placeholder 0).
            M::initial_states(&p, &u, &y, &mut x);
        }
        for (k, &known) in running.iter().enumerate() {
            duals.at(&p, &u, &x);
            duals.seed(known, 1.0);
            duals.evaluate::<M>();
            record(&mut dx_running, &duals, Slot::Derivative, k, point);
            record(&mut y_running, &duals, Slot::Output, k, point);
        }
        for (k, &known) in initial.iter().enumerate() {
            duals.at_initialization(&p, &u, &x, &y);
            duals.seed(known, 1.0);
            duals.evaluate::<M>();
            record(&mut x_init, &duals, Slot::State, k, point);
            record(&mut dx_init, &duals, Slot::Derivative, k, point);
            record(&mut y_init, &duals, Slot::Output, k, point);
        }
    }
    Dependencies {
        derivatives: select(&dx_running, &running),
        outputs: select(&y_running, &running),
        initial_outputs: select(&y_init, &initial),
        initial_derivatives: select(&dx_init, &initial),
        initial_states: select(&x_init, &initial),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_core::test_model::{DrivenPendulum, Toy};
    use Kind::{Constant, Dependent};

    const A: Slot = Slot::Parameter(0);
    const B: Slot = Slot::Parameter(1);
    const U: Slot = Slot::Input(0);
    const X0: Slot = Slot::State(0);
    const X1: Slot = Slot::State(1);
    const Y0: Slot = Slot::Output(0);

    fn knowns(deps: &[Dependency]) -> Vec<Slot> {
        deps.iter().map(|d| d.known).collect()
    }

    fn listed(deps: &[Dependency]) -> Vec<(Slot, Kind)> {
        deps.iter().map(|d| (d.known, d.kind)).collect()
    }

    #[test]
    fn running_dependencies_are_the_exact_sparsity_of_the_equations() {
        let d = dependencies::<Toy>();
        assert_eq!(knowns(&d.derivatives[0]), [U, X0]);
        assert_eq!(knowns(&d.derivatives[1]), [X1]);
        assert_eq!(knowns(&d.outputs[0]), [X1]);
        assert_eq!(knowns(&d.outputs[1]), [X0, X1]);
    }

    #[test]
    fn initial_dependencies_go_through_the_calculated_states_to_the_exact_outputs() {
        let d = dependencies::<Toy>();
        assert_eq!(listed(&d.initial_states[1]), [(Y0, Constant)]);
        // b defaults to 0 and still shows: a parameter held at 0 would hide it.
        assert_eq!(knowns(&d.initial_derivatives[0]), [B, U, X0]);
        assert_eq!(knowns(&d.initial_derivatives[1]), [A, Y0]);
        assert_eq!(knowns(&d.initial_outputs[1]), [X0, Y0]);
    }

    #[test]
    fn constant_factors_are_marked_and_parameter_factors_are_not() {
        let d = dependencies::<Toy>();
        // x0' = b x0 + u: u enters with factor 1, x0 with the parameter b.
        assert_eq!(listed(&d.derivatives[0]), [(U, Constant), (X0, Dependent)]);
        // y0 = 2 x1, y1 = x0 + x1.
        assert_eq!(listed(&d.outputs[0]), [(X1, Constant)]);
        assert_eq!(listed(&d.outputs[1]), [(X0, Constant), (X1, Constant)]);
        // x1' = a x1, and at initialization x1 = y0 / 2: a y0 / 2.
        assert_eq!(
            listed(&d.initial_derivatives[1]),
            [(A, Dependent), (Y0, Dependent)]
        );
    }

    #[test]
    fn nonlinear_dependencies_are_dependent_and_linear_ones_constant() {
        let deps = dependencies::<DrivenPendulum>();
        let (x1, x2) = (X0, X1);
        // x1' = x2: exactly 1 * x2.
        assert_eq!(listed(&deps.derivatives[0]), [(x2, Constant)]);
        // x2' = -k sin(x1) - c x2 + u.
        assert_eq!(
            listed(&deps.derivatives[1]),
            [(U, Constant), (x1, Dependent), (x2, Dependent)]
        );
        // y1 = x1^2 x2 + u^3, y2 = k x2.
        assert_eq!(
            listed(&deps.outputs[0]),
            [(U, Dependent), (x1, Dependent), (x2, Dependent)]
        );
        assert_eq!(listed(&deps.outputs[1]), [(x2, Dependent)]);
    }
}
