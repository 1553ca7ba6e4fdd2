//! Mechanical systems in Lagrangian form (NTNU TTK4130 exercise 10, Problem 4):
//!
//! ```text
//! M(q) q'' + C(q, q') q' + g(q) = tau(q, u)
//! ```
//!
//! A model author writes three functions of a [`Lagrangian`] system: the mass matrix M(q),
//! the potential energy U(q) and the input map tau(q, u) (the generalized forces of the
//! inputs). Everything else comes from them here: g(q) = dU/dq, C(q, q') from the Christoffel
//! symbols of M, the accelerations (M solved by Cholesky factorisation), the state derivatives
//! of x = (q, q') for [`crate::Model::derivatives`], and the energy T + U and the power
//! q'^T tau for [`crate::Model::outputs`].
//!
//! The partial derivatives of M and U are exact: they are taken in the scalar's
//! [`Differentiable::Tangent`], so equations evaluated in dual numbers (for the dependency
//! structure, later for directional derivatives) differentiate through them exactly too.

use nalgebra::{SMatrix, SVector};

use crate::model::{unpack, Differentiable, Scalar};
use crate::split_mix::SplitMix;

/// A mechanical system with `N` generalized coordinates q and `P` parameters, in the order of
/// the model's declaration.
pub trait Lagrangian<const N: usize, const P: usize> {
    /// M(q): the kinetic energy is T = 1/2 q'^T M(q) q'. Symmetric positive definite.
    fn mass_matrix<T: Scalar>(p: &[T; P], q: &[T; N]) -> SMatrix<T, N, N>;

    /// U(q).
    fn potential_energy<T: Scalar>(p: &[T; P], q: &[T; N]) -> T;

    /// tau(q, u): the generalized forces of the model's inputs `u` (the input map), so that
    /// the power they deliver is q'^T tau.
    fn generalized_forces<T: Scalar>(p: &[T; P], q: &[T; N], u: &[T]) -> SVector<T, N>;
}

/// M, its partial derivatives and g at one configuration q.
#[derive(Clone, Debug)]
pub struct Configuration<T: Scalar, const N: usize> {
    /// M(q).
    pub mass_matrix: SMatrix<T, N, N>,
    /// dM/dq_k, for k = 1..N.
    pub mass_matrix_partials: [SMatrix<T, N, N>; N],
    /// g(q) = dU/dq.
    pub gravity: SVector<T, N>,
}

/// Evaluates M(q), dM/dq and dU/dq: one evaluation of M and U per coordinate, in the tangent
/// scalar with that coordinate as its variable.
pub fn configuration<L, T, const N: usize, const P: usize>(
    p: &[T; P],
    q: &[T; N],
) -> Configuration<T, N>
where
    L: Lagrangian<N, P>,
    T: Differentiable,
{
    let parameters: [T::Tangent; P] = p.map(T::constant_in_tangent);
    let mut gravity = SVector::<T, N>::zeros();
    let mass_matrix_partials = std::array::from_fn(|k| {
        let q_k: [T::Tangent; N] = std::array::from_fn(|i| {
            if i == k {
                q[i].tangent_variable()
            } else {
                q[i].constant_in_tangent()
            }
        });
        gravity[k] = T::tangent_part(L::potential_energy(&parameters, &q_k));
        L::mass_matrix(&parameters, &q_k).map(T::tangent_part)
    });
    Configuration {
        mass_matrix: L::mass_matrix(p, q),
        mass_matrix_partials,
        gravity,
    }
}

impl<T: Scalar, const N: usize> Configuration<T, N> {
    /// The Christoffel symbol of the first kind
    /// Γ_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i), 0-based indices.
    pub fn christoffel(&self, i: usize, j: usize, k: usize) -> T {
        let dm = &self.mass_matrix_partials;
        T::constant(0.5) * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)])
    }

    /// C(q, q') with C_ij = sum_k Γ_ijk q'_k (Problem 4f): C q' holds the Coriolis and
    /// centrifugal forces, and M' - 2C is skew-symmetric.
    pub fn coriolis_matrix(&self, velocity: &SVector<T, N>) -> SMatrix<T, N, N> {
        SMatrix::from_fn(|i, j| {
            (0..N).fold(T::zero(), |sum, k| {
                sum + self.christoffel(i, j, k) * velocity[k]
            })
        })
    }

    /// M'(q, q') = sum_k dM/dq_k q'_k, the time derivative of M along the motion.
    pub fn mass_matrix_rate(&self, velocity: &SVector<T, N>) -> SMatrix<T, N, N> {
        self.mass_matrix_partials
            .iter()
            .zip(velocity.iter())
            .fold(SMatrix::zeros(), |sum, (partial, &rate)| {
                sum + partial * rate
            })
    }
}

/// q'' from M(q) q'' = tau(q, u) - C(q, q') q' - g(q), by Cholesky factorisation of M. If M
/// is not positive definite (inadmissible parameters), the accelerations are NaN, so that
/// the integrator refuses the step instead of returning garbage.
pub fn accelerations<L, T, const N: usize, const P: usize>(
    p: &[T; P],
    q: &[T; N],
    velocity: &SVector<T, N>,
    u: &[T],
) -> SVector<T, N>
where
    L: Lagrangian<N, P>,
    T: Differentiable,
{
    let at = configuration::<L, T, N, P>(p, q);
    let forces =
        L::generalized_forces(p, q, u) - at.coriolis_matrix(velocity) * velocity - at.gravity;
    match at.mass_matrix.cholesky() {
        Some(cholesky) => cholesky.solve(&forces),
        None => SVector::repeat(T::constant(f64::NAN)),
    }
}

/// The coordinates q and velocities q' of a state vector x = (q, q').
pub fn coordinates<T: Scalar, const N: usize>(x: &[T]) -> ([T; N], SVector<T, N>) {
    let q = unpack::<N, T>(x);
    let velocity = SVector::from_column_slice(&x[N..2 * N]);
    (q, velocity)
}

/// [`crate::Model::derivatives`] of a Lagrangian system with states x = (q, q'):
/// dx/dt = (q', q'').
pub fn state_derivatives<L, T, const N: usize, const P: usize>(
    p: &[T],
    u: &[T],
    x: &[T],
    dx: &mut [T],
) where
    L: Lagrangian<N, P>,
    T: Differentiable,
{
    let (q, velocity) = coordinates::<T, N>(x);
    let accelerations = accelerations::<L, T, N, P>(&unpack(p), &q, &velocity, u);
    dx[..N].copy_from_slice(velocity.as_slice());
    dx[N..2 * N].copy_from_slice(accelerations.as_slice());
}

/// The energy of a state x = (q, q').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy<T> {
    /// T = 1/2 q'^T M(q) q'.
    pub kinetic: T,
    /// U(q).
    pub potential: T,
    /// T + U.
    pub total: T,
}

pub fn energy<L, T, const N: usize, const P: usize>(p: &[T], x: &[T]) -> Energy<T>
where
    L: Lagrangian<N, P>,
    T: Scalar,
{
    let p = unpack::<P, T>(p);
    let (q, velocity) = coordinates::<T, N>(x);
    let kinetic = T::constant(0.5) * velocity.dot(&(L::mass_matrix(&p, &q) * velocity));
    let potential = L::potential_energy(&p, &q);
    Energy {
        kinetic,
        potential,
        total: kinetic + potential,
    }
}

/// The power q'^T tau(q, u) the inputs deliver: dE/dt equals it (Problem 4g, passivity).
pub fn power<L, T, const N: usize, const P: usize>(p: &[T], u: &[T], x: &[T]) -> T
where
    L: Lagrangian<N, P>,
    T: Scalar,
{
    let (q, velocity) = coordinates::<T, N>(x);
    velocity.dot(&L::generalized_forces(&unpack(p), &q, u))
}

/// `count` deterministic pseudo-random configurations (q, q') with q_i in
/// `center_i ± spread_i` and q'_i in `± velocity_spread_i`, for tests of a system's identities.
pub fn sample_configurations<const N: usize>(
    count: usize,
    center: [f64; N],
    spread: [f64; N],
    velocity_spread: [f64; N],
) -> Vec<([f64; N], [f64; N])> {
    let mut rng = SplitMix(0x1A6_2A61);
    (0..count)
        .map(|_| {
            let q = std::array::from_fn(|i| center[i] + spread[i] * rng.next_signed());
            let dq = std::array::from_fn(|i| velocity_spread[i] * rng.next_signed());
            (q, dq)
        })
        .collect()
}

/// How many configurations [`check_identities`] samples, and its relative tolerance.
const IDENTITY_POINTS: usize = 500;
const IDENTITY_TOLERANCE: f64 = 1e-12;

/// The identities every Lagrangian system obeys, checked at [`IDENTITY_POINTS`] pseudo-random
/// configurations (see [`sample_configurations`]) for a model crate's tests: M symmetric
/// positive definite, and M' - 2C skew-symmetric with C from the Christoffel symbols
/// (Problem 4f). A message names the identity that fails and where.
pub fn check_identities<L, const N: usize, const P: usize>(
    p: &[f64; P],
    center: [f64; N],
    spread: [f64; N],
    velocity_spread: [f64; N],
) -> Result<(), String>
where
    L: Lagrangian<N, P>,
{
    sample_configurations(IDENTITY_POINTS, center, spread, velocity_spread)
        .iter()
        .try_for_each(|(q, dq)| check_identities_at::<L, N, P>(p, q, dq, IDENTITY_TOLERANCE))
}

/// [`check_identities`] at one (q, q') with relative tolerance `tolerance`. M' is taken here
/// as one directional derivative of M along q' (not from the partials that C is built from),
/// so the check is independent of the Christoffel code it tests.
pub fn check_identities_at<L, const N: usize, const P: usize>(
    p: &[f64; P],
    q: &[f64; N],
    dq: &[f64; N],
    tolerance: f64,
) -> Result<(), String>
where
    L: Lagrangian<N, P>,
{
    let at = configuration::<L, f64, N, P>(p, q);
    let m = at.mass_matrix;
    let scale = m.norm();
    let asymmetry = (m - m.transpose()).norm();
    if asymmetry > tolerance * scale {
        return Err(format!(
            "M is not symmetric at q = {q:?}: |M - M^T| = {asymmetry:e}"
        ));
    }
    // Positive definite exactly when the Cholesky factorisation exists with positive pivots.
    let smallest_pivot = m.cholesky().map(|c| c.l().diagonal().min());
    if !smallest_pivot.is_some_and(|pivot| pivot > 0.0) {
        return Err(format!(
            "M is not positive definite at q = {q:?}: no Cholesky factorisation"
        ));
    }
    let parameters = p.map(f64::constant_in_tangent);
    let moving: [num_dual::Dual64; N] = std::array::from_fn(|i| num_dual::Dual64::new(q[i], dq[i]));
    let rate = L::mass_matrix(&parameters, &moving).map(f64::tangent_part);
    let velocity = SVector::from_column_slice(dq);
    let n = rate - at.coriolis_matrix(&velocity) * 2.0;
    let defect = (n + n.transpose()).norm();
    let rate_scale = rate.norm() + scale * velocity.norm();
    if defect > tolerance * rate_scale {
        return Err(format!(
            "M' - 2C is not skew-symmetric at q = {q:?}, q' = {dq:?}: |N + N^T| = {defect:e}"
        ));
    }
    let partial_rate = at.mass_matrix_rate(&velocity);
    if (partial_rate - rate).norm() > tolerance * rate_scale {
        return Err(format!(
            "sum_k dM/dq_k q'_k differs from the directional derivative of M at q = {q:?}"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};
    use num_dual::Dual64;

    /// A particle of mass m in the plane in polar coordinates q = (r, theta), in a potential
    /// U = k r^2 / 2, pushed by a radial force u[0] and a torque u[1]. Its terms are textbook:
    /// M = diag(m, m r^2), C = [[0, -m r theta'], [m r theta', m r r']], g = (k r, 0).
    struct Polar;

    impl Lagrangian<2, 2> for Polar {
        fn mass_matrix<T: Scalar>(p: &[T; 2], q: &[T; 2]) -> Matrix2<T> {
            let [m, _k] = *p;
            let [r, _theta] = *q;
            Matrix2::new(m, T::zero(), T::zero(), m * r * r)
        }
        fn potential_energy<T: Scalar>(p: &[T; 2], q: &[T; 2]) -> T {
            T::constant(0.5) * p[1] * q[0] * q[0]
        }
        fn generalized_forces<T: Scalar>(_p: &[T; 2], _q: &[T; 2], u: &[T]) -> Vector2<T> {
            Vector2::new(u[0], u[1])
        }
    }

    const P: [f64; 2] = [1.5, 4.0];

    #[test]
    fn christoffel_coriolis_matrix_of_polar_coordinates_is_the_textbook_one() {
        let (q, dq) = ([0.7, 0.3], Vector2::new(-0.4, 2.0));
        let at = configuration::<Polar, f64, 2, 2>(&P, &q);
        let [m, k] = P;
        let expected = Matrix2::new(0.0, -m * q[0] * dq[1], m * q[0] * dq[1], m * q[0] * dq[0]);
        assert!((at.coriolis_matrix(&dq) - expected).norm() < 1e-14);
        assert!((at.gravity - Vector2::new(k * q[0], 0.0)).norm() < 1e-14);
    }

    #[test]
    fn accelerations_of_polar_coordinates_are_the_radial_and_angular_equations() {
        // m r'' - m r theta'^2 + k r = u_r;  m r^2 theta'' + 2 m r r' theta' = u_theta.
        let [m, k] = P;
        let (r, theta, dr, dtheta, u) = (0.7, 0.3, -0.4, 2.0, [0.25, -0.5]);
        let x = [r, theta, dr, dtheta];
        let mut dx = [0.0; 4];
        state_derivatives::<Polar, f64, 2, 2>(&P, &u, &x, &mut dx);
        let ddr = (u[0] + m * r * dtheta * dtheta - k * r) / m;
        let ddtheta = (u[1] - 2.0 * m * r * dr * dtheta) / (m * r * r);
        assert_eq!(&dx[..2], &[dr, dtheta]);
        assert!(
            (dx[2] - ddr).abs() < 1e-14 && (dx[3] - ddtheta).abs() < 1e-14,
            "{dx:?}"
        );
    }

    #[test]
    fn energy_and_power_follow_the_mass_matrix_and_input_map() {
        let [m, k] = P;
        let x = [0.7, 0.3, -0.4, 2.0];
        let e = energy::<Polar, f64, 2, 2>(&P, &x);
        let kinetic = 0.5 * m * (x[2] * x[2] + x[0] * x[0] * x[3] * x[3]);
        assert!((e.kinetic - kinetic).abs() < 1e-15);
        assert!((e.potential - 0.5 * k * 0.49).abs() < 1e-15);
        assert!((e.total - (kinetic + 0.5 * k * 0.49)).abs() < 1e-15);
        let power = power::<Polar, f64, 2, 2>(&P, &[0.25, -0.5], &x);
        assert!((power - (-0.4 * 0.25 + 2.0 * -0.5)).abs() < 1e-15);
    }

    #[test]
    fn identities_hold_for_polar_coordinates_and_fail_for_a_wrong_mass_matrix() {
        check_identities::<Polar, 2, 2>(&P, [1.0, 0.0], [0.5, 3.0], [2.0, 2.0]).unwrap();
        // An indefinite "mass matrix" is caught.
        let refused =
            check_identities_at::<Polar, 2, 2>(&[-1.0, 4.0], &[1.0, 0.0], &[0.0, 0.0], 1e-12);
        assert!(refused.unwrap_err().contains("not positive definite"));
    }

    #[test]
    fn dual_evaluation_differentiates_the_accelerations_exactly() {
        // d(theta'')/d(r') by a dual number through the Christoffel symbols (which are
        // themselves derivatives) equals the closed form -2 theta' / r.
        let (r, dtheta) = (0.7, 2.0);
        let p = P.map(Dual64::from);
        let x = [
            Dual64::from(r),
            Dual64::from(0.3),
            Dual64::new(-0.4, 1.0),
            Dual64::from(dtheta),
        ];
        let u = [Dual64::from(0.0); 2];
        let mut dx = [Dual64::from(0.0); 4];
        state_derivatives::<Polar, Dual64, 2, 2>(&p, &u, &x, &mut dx);
        assert!(
            (dx[3].eps - (-2.0 * dtheta / r)).abs() < 1e-14,
            "{}",
            dx[3].eps
        );
        // theta'' does not depend on theta at all: an exact structural zero.
        let x = [
            Dual64::from(r),
            Dual64::new(0.3, 1.0),
            Dual64::from(-0.4),
            Dual64::from(dtheta),
        ];
        state_derivatives::<Polar, Dual64, 2, 2>(&p, &u, &x, &mut dx);
        assert_eq!((dx[2].eps, dx[3].eps), (0.0, 0.0));
    }
}
