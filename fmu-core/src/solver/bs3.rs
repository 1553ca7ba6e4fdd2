//! Bogacki–Shampine 3(2): P. Bogacki, L. F. Shampine, "A 3(2) pair of Runge–Kutta formulas",
//! Appl. Math. Lett. 2 (1989) 321–325; coefficients as SciPy's `RK23`. Three stages, first
//! same as last: with the derivative at the end of the step, four evaluations make a step
//! from a point whose derivative is not known, three from one whose is. The dense output is
//! the cubic Hermite polynomial of the step's end points. [`RALSTON`]: the same stages with
//! another embedded solution.

use super::embedded::{DenseOutput, ErrorEstimate, Tableau};

pub const TABLEAU: Tableau = Tableau {
    c: &[0.0, 0.5, 0.75],
    a: &[&[], &[0.5], &[0.0, 0.75]],
    b: &[2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0],
    // b - b̂ of the second-order solution; the last weight is on f(t + h, x_new).
    error: ErrorEstimate::Embedded(&[5.0 / 72.0, -1.0 / 12.0, -1.0 / 9.0, 1.0 / 8.0]),
    error_order: 2,
    dense: DenseOutput::Powers(&[
        &[1.0, -4.0 / 3.0, 5.0 / 9.0],
        &[0.0, 1.0, -2.0 / 3.0],
        &[0.0, 4.0 / 3.0, -8.0 / 9.0],
        &[0.0, -1.0, 1.0],
    ]),
};

/// Ralston's third-order method (the three stages and weights of Bogacki–Shampine) with the
/// embedded second-order solution `(1/3, 0, 2/3)` of the same stages: no derivative at the
/// end, so that a step from a point whose derivative is known takes two evaluations, and one
/// that lands where the host then sets new inputs wastes none (Ralston, "Runge-Kutta methods
/// with minimum error bounds", Math. Comp. 16 (1962) 431–437). Its polynomial is
/// Bogacki–Shampine's (a step that ends past the target evaluates the end derivative, which
/// only a step that reaches the target leaves unknown). Its error estimate is cruder than
/// Bogacki–Shampine's, but `auto` takes it only for steps that land on a communication point,
/// where the host's next values restart the integration.
pub const RALSTON: Tableau = Tableau {
    error: ErrorEstimate::Embedded(&[-1.0 / 9.0, 1.0 / 3.0, -2.0 / 9.0]),
    ..TABLEAU
};
