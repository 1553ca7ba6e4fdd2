//! Exact derivatives of a model's own equations, by forward-mode dual numbers: the same
//! generic `derivatives` and `outputs` the integrator runs in `f64`, run once more in
//! `Dual64` (first order) or `Dual2_64` (second order).
//!
//! - Directional derivatives: seed a direction in the knowns, evaluate once, read the tangent
//!   of each unknown (`fmi2GetDirectionalDerivative`, and the ModelStructure dependencies
//!   the packager finds, `fmu-describe`). While the FMU runs the knowns are parameters,
//!   inputs and states;
//!   before initialization ends they are parameters, inputs and the exact states and outputs,
//!   and the calculated states follow from them through `Model::initial_states`.
//! - Time derivatives along the solution (`fmi2GetRealOutputDerivatives`): with
//!   x' = f(x, u), x'' = f_x x' + f_u u' is the tangent of f in the direction (x', u'), and
//!   the outputs' first and second time derivatives are the `Dual2` parts of y evaluated on
//!   the curve (x + x' t + x'' t^2/2, u + u' t + u'' t^2/2).
//!
//! Exact to rounding: no step size, no truncation error. The work arrays are sized once per
//! instance, so no call allocates.

use num_dual::{Dual2_64, Dual64};

use crate::declaration::{ModelDeclaration, Slot};
use crate::fmu_state::Fields;
use crate::model::{Model, Slices};
use crate::variables::{is_known, Phase};

/// The highest order of `fmi2GetRealOutputDerivatives` (`maxOutputDerivativeOrder`), and of
/// the input derivatives `fmi2SetRealInputDerivatives` accepts.
pub const MAX_DERIVATIVE_ORDER: usize = 2;

/// `K` consecutive arrays in one allocation (an instance's work arrays are many and small:
/// one allocation per element type keeps `fmi2Instantiate` cheap).
struct Arrays<T, const K: usize> {
    data: Vec<T>,
    /// Where each array ends in `data`.
    ends: [usize; K],
}

impl<T: Clone, const K: usize> Arrays<T, K> {
    fn new(value: T, lengths: [usize; K]) -> Arrays<T, K> {
        let mut ends = [0; K];
        let mut end = 0;
        for (e, n) in ends.iter_mut().zip(lengths) {
            end += n;
            *e = end;
        }
        Arrays {
            data: vec![value; end],
            ends,
        }
    }

    fn get(&self, k: usize) -> &[T] {
        let start = if k == 0 { 0 } else { self.ends[k - 1] };
        &self.data[start..self.ends[k]]
    }

    /// Every array, mutably.
    fn all_mut(&mut self) -> [&mut [T]; K] {
        let mut rest: &mut [T] = &mut self.data;
        let mut start = 0;
        std::array::from_fn(|k| {
            let (part, tail) = std::mem::take(&mut rest).split_at_mut(self.ends[k] - start);
            start = self.ends[k];
            rest = tail;
            part
        })
    }
}

/// The first-order arrays, by index into [`Duals`]'s `first`.
const P: usize = 0;
const U: usize = 1;
const X: usize = 2;
const DX: usize = 3;
const Y: usize = 4;
/// Before initialization ends: the outputs as knowns (those with `initial="exact"`).
const Y_KNOWN: usize = 5;
/// The exact flags, by index into `exact`.
const STATES: usize = 0;
const OUTPUTS: usize = 1;
/// The results of [`Duals::time_derivatives`], by index into `results`: x'' per state, y'
/// and y'' per output.
const STATE_SECOND: usize = 0;
const OUTPUT_FIRST: usize = 1;
const OUTPUT_SECOND: usize = 2;

/// Work arrays for one model, in declaration order.
pub struct Duals {
    /// p, u, x, dx, y, y_known in `Dual64`.
    first: Arrays<Dual64, 6>,
    /// p, u, x, y in `Dual2_64`.
    second: Arrays<Dual2_64, 4>,
    /// Whether each state and each output has `initial="exact"`.
    exact: Arrays<bool, 2>,
    initializing: bool,
    results: Arrays<f64, 3>,
}

/// Sets the values of `out` to `values` and every derivative part to zero.
fn constants<T: From<f64>>(out: &mut [T], values: &[f64]) {
    for (o, &v) in out.iter_mut().zip(values) {
        *o = T::from(v);
    }
}

impl Duals {
    pub fn new(decl: &ModelDeclaration) -> Duals {
        let (np, nu, nx, ny) = (
            decl.parameters.len(),
            decl.inputs.len(),
            decl.states.len(),
            decl.outputs.len(),
        );
        let mut exact = Arrays::new(false, [nx, ny]);
        let [states, outputs] = exact.all_mut();
        for (e, s) in states.iter_mut().zip(decl.states) {
            *e = s.initial.is_exact();
        }
        for (e, o) in outputs.iter_mut().zip(decl.outputs) {
            *e = o.initial.is_exact();
        }
        Duals {
            first: Arrays::new(Dual64::from(0.0), [np, nu, nx, nx, ny, ny]),
            second: Arrays::new(Dual2_64::from(0.0), [np, nu, nx, ny]),
            exact,
            initializing: false,
            results: Arrays::new(0.0, [nx, ny, ny]),
        }
    }

    /// Starts a direction at the point (p, u, x) of a running FMU, every component zero.
    pub fn at(&mut self, p: &[f64], u: &[f64], x: &[f64]) {
        let [dp, du, dx, ..] = self.first.all_mut();
        constants(dp, p);
        constants(du, u);
        constants(dx, x);
        self.initializing = false;
    }

    /// Starts a direction before initialization ends, where the exact outputs `y` are knowns
    /// and the calculated states of `x` follow from the knowns.
    pub fn at_initialization(&mut self, p: &[f64], u: &[f64], x: &[f64], y: &[f64]) {
        self.at(p, u, x);
        let [.., y_known] = self.first.all_mut();
        constants(y_known, y);
        self.initializing = true;
    }

    /// Whether `slot` is a known at the current point.
    pub fn is_known(&self, slot: Slot) -> bool {
        let exact = match slot {
            Slot::State(i) => self.exact.get(STATES)[i],
            Slot::Output(i) => self.exact.get(OUTPUTS)[i],
            Slot::Parameter(_) | Slot::Input(_) => true,
            Slot::Derivative(_) => false,
        };
        let phase = if self.initializing {
            Phase::Initialization
        } else {
            Phase::Running
        };
        is_known(slot, exact, phase)
    }

    /// Adds `amount` to the direction's component along a known; `false` (and nothing
    /// changed) for a slot that is not one ([`Duals::is_known`]).
    pub fn seed(&mut self, known: Slot, amount: f64) -> bool {
        if !self.is_known(known) {
            return false;
        }
        let [p, u, x, _, _, y_known] = self.first.all_mut();
        let component = match known {
            Slot::Parameter(i) => &mut p[i],
            Slot::Input(i) => &mut u[i],
            Slot::State(i) => &mut x[i],
            Slot::Output(i) => &mut y_known[i],
            Slot::Derivative(_) => return false,
        };
        component.eps += amount;
        true
    }

    /// Evaluates the equations in the seeded direction (before initialization ends, the
    /// calculated states first).
    pub fn evaluate<M: Model>(&mut self) {
        let [p, u, x, dx, y, y_known] = self.first.all_mut();
        if self.initializing {
            M::slice_initial_states(p, u, y_known, x);
        }
        M::slice_derivatives(p, u, x, dx);
        M::slice_outputs(p, u, x, y);
    }

    /// The directional derivative of a variable after [`Duals::evaluate`]: of a state
    /// derivative, an output or a calculated state, computed; of a known, its own seed (a
    /// state exposed as an output changes exactly as it is pushed).
    pub fn tangent(&self, slot: Slot) -> f64 {
        let f = &self.first;
        match slot {
            Slot::Parameter(i) => f.get(P)[i].eps,
            Slot::Input(i) => f.get(U)[i].eps,
            Slot::State(i) => f.get(X)[i].eps,
            Slot::Derivative(i) => f.get(DX)[i].eps,
            Slot::Output(i) if self.is_known(slot) => f.get(Y_KNOWN)[i].eps,
            Slot::Output(i) => f.get(Y)[i].eps,
        }
    }

    /// The time derivatives of the states (second order) and outputs (first and second
    /// order) along the solution through (p, u, x), with input derivatives `du` and `ddu`
    /// and state derivatives `dx = f(p, u, x)`. Read them with [`Duals::time_derivative`].
    pub fn time_derivatives<M: Model>(
        &mut self,
        p: &[f64],
        u: &[f64],
        du: &[f64],
        ddu: &[f64],
        x: &[f64],
        dx: &[f64],
    ) {
        // x'' = d/dt f(x(t), u(t)) = f_x x' + f_u u': one tangent of f.
        self.at(p, u, x);
        let [p1, u1, x1, dx1, ..] = self.first.all_mut();
        for (i, &rate) in du.iter().enumerate() {
            u1[i].eps = rate;
        }
        for (i, &rate) in dx.iter().enumerate() {
            x1[i].eps = rate;
        }
        M::slice_derivatives(p1, u1, x1, dx1);
        let [state_second, output_first, output_second] = self.results.all_mut();
        for (out, d) in state_second.iter_mut().zip(dx1.iter()) {
            *out = d.eps;
        }
        // y', y'': second-order Taylor arithmetic of y along (x(t), u(t)).
        let [p2, u2, x2, y2] = self.second.all_mut();
        constants(p2, p);
        for (i, out) in u2.iter_mut().enumerate() {
            *out = Dual2_64::new(u[i], du[i], ddu[i]);
        }
        for (i, out) in x2.iter_mut().enumerate() {
            *out = Dual2_64::new(x[i], dx[i], state_second[i]);
        }
        M::slice_outputs(p2, u2, x2, y2);
        for (i, y) in y2.iter().enumerate() {
            output_first[i] = y.v1;
            output_second[i] = y.v2;
        }
    }

    /// After [`Duals::time_derivatives`]: the `order`-th time derivative (1 or 2) of an
    /// output (a state exposed as an output, or a calculated output); `state_first` holds x'.
    pub fn time_derivative(&self, slot: Slot, order: usize, state_first: &[f64]) -> Option<f64> {
        match (slot, order) {
            (Slot::State(i), 1) => Some(state_first[i]),
            (Slot::State(i), 2) => Some(self.results.get(STATE_SECOND)[i]),
            (Slot::Output(i), 1) => Some(self.results.get(OUTPUT_FIRST)[i]),
            (Slot::Output(i), 2) => Some(self.results.get(OUTPUT_SECOND)[i]),
            _ => None,
        }
    }
}

/// The inputs of a Co-Simulation slave as Taylor polynomials about the FMU's current time:
/// u(t + s) = u + u' s + u'' s^2 / 2, with u', u'' set by `fmi2SetRealInputDerivatives` (zero
/// until then, so an input is constant over a step unless the host says otherwise). The
/// values u themselves are the instance's inputs; a step moves the expansion point on.
pub struct InputPolynomials {
    /// Five arrays with one element per input, one after the other in one allocation: the
    /// first and the second time derivatives, the inputs at the time last evaluated (a work
    /// array), and the values and first derivatives at the start of the current step, to
    /// return to. Empty until an input derivative is set (most hosts never set one): the
    /// derivatives are then all zero.
    arrays: Box<[f64]>,
    inputs: usize,
    /// Whether every derivative is zero (the inputs are constant over a step), kept by every
    /// function that writes them, so that a step asks without a scan.
    constant: bool,
}

/// The arrays of [`InputPolynomials`].
const ARRAYS: usize = 5;

impl InputPolynomials {
    pub fn new(inputs: usize) -> InputPolynomials {
        InputPolynomials {
            arrays: Box::default(),
            inputs,
            constant: true,
        }
    }

    fn inputs(&self) -> usize {
        self.inputs
    }

    /// The arrays, allocated (all zero) by the first call that needs them.
    fn allocated(&mut self) -> &mut [f64] {
        if self.arrays.is_empty() {
            self.arrays = vec![0.0; ARRAYS * self.inputs].into_boxed_slice();
        }
        &mut self.arrays
    }

    /// The first and second time derivatives of the inputs: `[first, second][k - 1][i]` is
    /// the k-th time derivative of input i (the arrays are allocated if they are not yet).
    pub fn derivatives(&mut self) -> [&[f64]; MAX_DERIVATIVE_ORDER] {
        let n = self.inputs();
        let arrays = self.allocated();
        [&arrays[..n], &arrays[n..2 * n]]
    }

    /// Every input's first time derivative, then every input's second (none before the
    /// arrays are allocated).
    fn derivatives_mut(&mut self) -> &mut [f64] {
        let n = self.inputs();
        self.arrays
            .get_mut(..MAX_DERIVATIVE_ORDER * n)
            .unwrap_or_default()
    }

    /// Every input's first time derivative, then every input's second, as the field of an
    /// FMU state (read or restored): zeros while none was set, and the arrays are allocated
    /// when a state read has one that is not (+0.0).
    pub fn fields(&mut self, f: &mut impl Fields) {
        let count = MAX_DERIVATIVE_ORDER * self.inputs();
        if self.arrays.is_empty() {
            let mut read = |start: usize, piece: &[f64]| {
                if !self.arrays.is_empty() || piece.iter().any(|v| v.to_bits() != 0) {
                    self.allocated()[start..start + piece.len()].copy_from_slice(piece);
                }
            };
            f.zeros("input derivatives", count, Some(&mut read));
        } else {
            f.reals("input derivatives", self.derivatives_mut());
        }
        self.constant = self.derivatives_mut().iter().all(|d| *d == 0.0);
    }

    /// Sets the `order`-th time derivative (1 or 2) of input `i` (what
    /// `fmi2SetRealInputDerivatives` sets); whether that changed it (bitwise), `None` for
    /// no such derivative.
    pub fn set_derivative(&mut self, order: usize, i: usize, value: f64) -> Option<bool> {
        let n = self.inputs();
        if !(i < n && (1..=MAX_DERIVATIVE_ORDER).contains(&order)) {
            return None;
        }
        let known = &mut self.allocated()[(order - 1) * n + i];
        let changed = known.to_bits() != value.to_bits();
        *known = value;
        self.constant = self.derivatives_mut().iter().all(|d| *d == 0.0);
        Some(changed)
    }

    /// The five arrays, in the order of the field's description.
    fn all_mut(&mut self) -> [&mut [f64]; ARRAYS] {
        let n = self.inputs();
        let (first, rest) = self.arrays.split_at_mut(n);
        let (second, rest) = rest.split_at_mut(n);
        let (at, rest) = rest.split_at_mut(n);
        let (start_values, start_first) = rest.split_at_mut(n);
        [first, second, at, start_values, start_first]
    }

    /// Back to constant inputs.
    pub fn clear(&mut self) {
        self.derivatives_mut().fill(0.0);
        self.constant = true;
    }

    /// Whether no input derivative is set: the inputs are constant over a step.
    #[inline]
    pub fn is_constant(&self) -> bool {
        self.constant
    }

    /// The inputs `s` seconds after the expansion point, where they are `values`.
    pub fn evaluate<'a>(&'a mut self, values: &'a [f64], s: f64) -> &'a [f64] {
        if self.is_constant() {
            return values;
        }
        let [first, second, at, ..] = self.all_mut();
        for (i, at) in at.iter_mut().enumerate() {
            *at = values[i] + s * (first[i] + 0.5 * s * second[i]);
        }
        at
    }

    /// Remembers the inputs at the start of a step, for [`InputPolynomials::undo_step`]
    /// (nothing to remember while they are constant: no step moves them).
    #[inline]
    pub fn begin_step(&mut self, values: &[f64]) {
        if self.constant {
            return;
        }
        let [first, _, _, start_values, start_first] = self.all_mut();
        start_values.copy_from_slice(values);
        start_first.copy_from_slice(first);
    }

    /// Back to the inputs at the start of the step (a step that is not kept).
    pub fn undo_step(&mut self, values: &mut [f64]) {
        if self.constant {
            return;
        }
        let [first, _, _, start_values, start_first] = self.all_mut();
        values.copy_from_slice(start_values);
        first.copy_from_slice(start_first);
    }

    /// Moves the expansion point `s` seconds on: the values and first derivatives follow the
    /// polynomials, so a host that sets them once gets the same ramp or parabola for ever.
    pub fn advance(&mut self, values: &mut [f64], s: f64) {
        if self.is_constant() {
            return;
        }
        let [first, second, ..] = self.all_mut();
        for (i, value) in values.iter_mut().enumerate() {
            *value += s * (first[i] + 0.5 * s * second[i]);
            first[i] += s * second[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Variables;
    use crate::test_model::DrivenPendulum;

    fn evaluate(p: &[f64], u: &[f64], x: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let (mut dx, mut y) = (vec![0.0; 2], vec![0.0; 2]);
        DrivenPendulum::slice_derivatives(p, u, x, &mut dx);
        DrivenPendulum::slice_outputs(p, u, x, &mut y);
        (dx, y)
    }

    #[test]
    fn arrays_are_consecutive_disjoint_slices_of_their_lengths() {
        let mut arrays = Arrays::new(0, [2, 0, 3]);
        let [a, b, c] = arrays.all_mut();
        assert_eq!((a.len(), b.len(), c.len()), (2, 0, 3));
        a.fill(1);
        c.fill(3);
        assert_eq!(arrays.data, [1, 1, 3, 3, 3]);
        assert_eq!(arrays.get(2), [3, 3, 3]);
        assert!(arrays.get(1).is_empty());
    }

    #[test]
    fn directional_derivatives_equal_central_differences() {
        let (p, u, x) = ([2.0, 0.3], [0.7], [0.4, -1.1]);
        let direction = ([0.3, -0.2], [0.5], [1.0, 0.25]);
        let mut duals = Duals::new(&DrivenPendulum::DECLARATION);
        duals.at(&p, &u, &x);
        for i in 0..2 {
            duals.seed(Slot::Parameter(i), direction.0[i]);
            duals.seed(Slot::State(i), direction.2[i]);
        }
        duals.seed(Slot::Input(0), direction.1[0]);
        duals.evaluate::<DrivenPendulum>();
        let h = 1e-6;
        let shifted = |s: f64| {
            let p: Vec<f64> = (0..2).map(|i| p[i] + s * direction.0[i]).collect();
            let x: Vec<f64> = (0..2).map(|i| x[i] + s * direction.2[i]).collect();
            evaluate(&p, &[u[0] + s * direction.1[0]], &x)
        };
        let (plus, minus) = (shifted(h), shifted(-h));
        for i in 0..2 {
            let fd_dx = (plus.0[i] - minus.0[i]) / (2.0 * h);
            let fd_y = (plus.1[i] - minus.1[i]) / (2.0 * h);
            let (ad_dx, ad_y) = (
                duals.tangent(Slot::Derivative(i)),
                duals.tangent(Slot::Output(i)),
            );
            assert!(
                (ad_dx - fd_dx).abs() <= 1e-8 * fd_dx.abs().max(1.0),
                "der {i}: {ad_dx} vs {fd_dx}"
            );
            assert!(
                (ad_y - fd_y).abs() <= 1e-8 * fd_y.abs().max(1.0),
                "y {i}: {ad_y} vs {fd_y}"
            );
            assert_eq!(duals.tangent(Slot::State(i)), direction.2[i]);
        }
        assert!(
            !duals.seed(Slot::Output(0), 1.0),
            "an output is not a known"
        );
    }

    #[test]
    fn input_polynomials_extrapolate_and_move_their_expansion_point_along() {
        let mut polynomials = InputPolynomials::new(2);
        let mut values = [1.0, -2.0];
        assert!(polynomials.is_constant());
        assert_eq!(polynomials.evaluate(&values, 0.5), [1.0, -2.0]);
        // Nothing allocated until a derivative is set.
        assert!(polynomials.arrays.is_empty());
        assert_eq!(polynomials.set_derivative(1, 0, 2.0), Some(true));
        assert!(!polynomials.is_constant());
        assert_eq!(polynomials.set_derivative(2, 1, 4.0), Some(true));
        assert_eq!(polynomials.set_derivative(2, 1, 4.0), Some(false));
        assert_eq!(polynomials.evaluate(&values, 0.5), [2.0, -1.5]);
        polynomials.advance(&mut values, 0.5);
        assert_eq!(values, [2.0, -1.5]);
        assert_eq!(polynomials.derivatives(), [[2.0, 2.0], [0.0, 4.0]]);
        assert_eq!(polynomials.set_derivative(3, 1, 1.0), None);
        assert_eq!(polynomials.set_derivative(1, 2, 1.0), None);
        // The same parabola about the new point: u(1) = -2 + 2 * 1^2 = 0.
        assert_eq!(polynomials.evaluate(&values, 0.5)[1], 0.0);
        // Back to zero one by one: constant again.
        for (order, i) in [(1, 0), (1, 1), (2, 1)] {
            assert!(!polynomials.is_constant());
            polynomials.set_derivative(order, i, 0.0);
        }
        assert!(polynomials.is_constant());
        polynomials.set_derivative(1, 0, 1.0);
        polynomials.clear();
        assert!(polynomials.is_constant());
        assert_eq!(polynomials.evaluate(&values, 3.0), values);
    }

    #[test]
    fn time_derivatives_follow_the_solution_to_second_order() {
        // Along the exact solution with u(t) = u0 + u1 t + u2 t^2 / 2, compare with central
        // differences of y(t) from a Taylor expansion computed independently here.
        let (p, x) = ([2.0, 0.3], [0.4, -1.1]);
        let (u0, u1, u2) = (0.7, -0.4, 1.5);
        let (dx, _) = evaluate(&p, &[u0], &x);
        let mut duals = Duals::new(&DrivenPendulum::DECLARATION);
        duals.time_derivatives::<DrivenPendulum>(&p, &[u0], &[u1], &[u2], &x, &dx);
        // By hand: x1'' = x2' ; x2'' = -k cos(x1) x1' - c x2' + u'.
        let x2_dot = dx[1];
        let expected_x_second = [x2_dot, -p[0] * x[0].cos() * dx[0] - p[1] * x2_dot + u1];
        for (i, expected) in expected_x_second.iter().enumerate() {
            let got = duals.time_derivative(Slot::State(i), 2, &dx).unwrap();
            assert!((got - expected).abs() < 1e-13, "x{i}'': {got}");
        }
        // y2 = k x2: y2' = k x2', y2'' = k x2''.
        let y2_first = duals.time_derivative(Slot::Output(1), 1, &dx).unwrap();
        let y2_second = duals.time_derivative(Slot::Output(1), 2, &dx).unwrap();
        assert!((y2_first - p[0] * dx[1]).abs() < 1e-13);
        assert!((y2_second - p[0] * expected_x_second[1]).abs() < 1e-13);
        // y1 = x1^2 x2 + u^3, differentiated by hand twice along the curve.
        let (a, b) = (x[0], x[1]);
        let (da, db) = (dx[0], dx[1]);
        let (dda, ddb) = (expected_x_second[0], expected_x_second[1]);
        let y1_first = 2.0 * a * da * b + a * a * db + 3.0 * u0 * u0 * u1;
        let y1_second = 2.0 * da * da * b
            + 2.0 * a * dda * b
            + 4.0 * a * da * db
            + a * a * ddb
            + 6.0 * u0 * u1 * u1
            + 3.0 * u0 * u0 * u2;
        let got_first = duals.time_derivative(Slot::Output(0), 1, &dx).unwrap();
        let got_second = duals.time_derivative(Slot::Output(0), 2, &dx).unwrap();
        assert!(
            (got_first - y1_first).abs() < 1e-13,
            "{got_first} vs {y1_first}"
        );
        assert!(
            (got_second - y1_second).abs() < 1e-12,
            "{got_second} vs {y1_second}"
        );
        assert_eq!(duals.time_derivative(Slot::Output(0), 3, &dx), None);
        assert_eq!(duals.time_derivative(Slot::Input(0), 1, &dx), None);
    }
}
