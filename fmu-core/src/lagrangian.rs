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

use crate::model::{Differentiable, Scalar, Variables, View};
use crate::split_mix::SplitMix;

/// A mechanical system with `N` generalized coordinates q: its states are x = (q, q'), the
/// first `N` states the coordinates and the next `N` their velocities, in the order of the
/// model's declaration. M(q) and U(q) read the coordinates of the state view only (the
/// velocities are there, but [`check_identities`] fails if M depends on them).
pub trait Lagrangian<const N: usize>: Variables {
    /// M(q): the kinetic energy is T = 1/2 q'^T M(q) q'. Symmetric positive definite.
    fn mass_matrix<T: Scalar>(p: &Self::Parameters<T>, q: &Self::States<T>) -> SMatrix<T, N, N>;

    /// U(q).
    fn potential_energy<T: Scalar>(p: &Self::Parameters<T>, q: &Self::States<T>) -> T;

    /// tau(q, u): the generalized forces of the model's inputs `u` (the input map), so that
    /// the power they deliver is q'^T tau.
    fn generalized_forces<T: Scalar>(
        p: &Self::Parameters<T>,
        q: &Self::States<T>,
        u: &Self::Inputs<T>,
    ) -> SVector<T, N>;
}

/// x = (q, q') has 2 N states (a compile error otherwise).
const fn assert_coordinates<L: Lagrangian<N>, const N: usize>() {
    assert!(
        <L::States<f64> as View<f64>>::LEN == 2 * N,
        "a Lagrangian system with N coordinates has 2 N states: x = (q, q')"
    );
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

/// Evaluates M(q), dM/dq and dU/dq at the coordinates of `x`: one evaluation of M and U per
/// coordinate, in the tangent scalar with that coordinate as its variable.
pub fn configuration<L, T, const N: usize>(
    p: &L::Parameters<T>,
    x: &L::States<T>,
) -> Configuration<T, N>
where
    L: Lagrangian<N>,
    T: Differentiable,
{
    const { assert_coordinates::<L, N>() };
    let values = x.as_slice();
    let parameters =
        <L::Parameters<T::Tangent>>::from_fn(|i| p.as_slice()[i].constant_in_tangent());
    let mut gravity = SVector::<T, N>::zeros();
    let mass_matrix_partials = std::array::from_fn(|k| {
        let q_k = <L::States<T::Tangent>>::from_fn(|i| {
            if i == k {
                values[i].tangent_variable()
            } else {
                values[i].constant_in_tangent()
            }
        });
        gravity[k] = T::tangent_part(L::potential_energy(&parameters, &q_k));
        L::mass_matrix(&parameters, &q_k).map(T::tangent_part)
    });
    Configuration {
        mass_matrix: L::mass_matrix(p, x),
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

/// The velocities q' of a state x = (q, q').
pub fn velocity<T: Scalar, const N: usize>(x: &[T]) -> SVector<T, N> {
    SVector::from_column_slice(&x[N..2 * N])
}

/// q'' from M(q) q'' = tau(q, u) - C(q, q') q' - g(q), by Cholesky factorisation of M. If M
/// is not positive definite (inadmissible parameters), the accelerations are NaN, so that
/// the integrator refuses the step instead of returning garbage.
pub fn accelerations<L, T, const N: usize>(
    p: &L::Parameters<T>,
    u: &L::Inputs<T>,
    x: &L::States<T>,
) -> SVector<T, N>
where
    L: Lagrangian<N>,
    T: Differentiable,
{
    let velocity = velocity::<T, N>(x.as_slice());
    let at = configuration::<L, T, N>(p, x);
    let forces =
        L::generalized_forces(p, x, u) - at.coriolis_matrix(&velocity) * velocity - at.gravity;
    match at.mass_matrix.cholesky() {
        Some(cholesky) => cholesky.solve(&forces),
        None => SVector::repeat(T::constant(f64::NAN)),
    }
}

/// [`crate::Model::derivatives`] of a Lagrangian system with states x = (q, q'):
/// dx/dt = (q', q'').
pub fn state_derivatives<L, T, const N: usize>(
    p: &L::Parameters<T>,
    u: &L::Inputs<T>,
    x: &L::States<T>,
    dx: &mut L::States<T>,
) where
    L: Lagrangian<N>,
    T: Differentiable,
{
    let accelerations = accelerations::<L, T, N>(p, u, x);
    let (x, dx) = (x.as_slice(), dx.as_mut_slice());
    dx[..N].copy_from_slice(&x[N..2 * N]);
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

pub fn energy<L, T, const N: usize>(p: &L::Parameters<T>, x: &L::States<T>) -> Energy<T>
where
    L: Lagrangian<N>,
    T: Scalar,
{
    const { assert_coordinates::<L, N>() };
    let velocity = velocity::<T, N>(x.as_slice());
    let kinetic = T::constant(0.5) * velocity.dot(&(L::mass_matrix(p, x) * velocity));
    let potential = L::potential_energy(p, x);
    Energy {
        kinetic,
        potential,
        total: kinetic + potential,
    }
}

/// The power q'^T tau(q, u) the inputs deliver: dE/dt equals it (Problem 4g, passivity).
pub fn power<L, T, const N: usize>(p: &L::Parameters<T>, u: &L::Inputs<T>, x: &L::States<T>) -> T
where
    L: Lagrangian<N>,
    T: Scalar,
{
    const { assert_coordinates::<L, N>() };
    velocity::<T, N>(x.as_slice()).dot(&L::generalized_forces(p, x, u))
}

/// The state view x = (q, q') of coordinates `q` and velocities `dq`.
pub fn state<L: Lagrangian<N>, const N: usize>(q: &[f64; N], dq: &[f64; N]) -> L::States<f64> {
    const { assert_coordinates::<L, N>() };
    <L::States<f64>>::from_fn(|i| if i < N { q[i] } else { dq[i - N] })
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
pub fn check_identities<L, const N: usize>(
    p: &L::Parameters<f64>,
    center: [f64; N],
    spread: [f64; N],
    velocity_spread: [f64; N],
) -> Result<(), String>
where
    L: Lagrangian<N>,
{
    sample_configurations(IDENTITY_POINTS, center, spread, velocity_spread)
        .iter()
        .try_for_each(|(q, dq)| check_identities_at::<L, N>(p, q, dq, IDENTITY_TOLERANCE))
}

/// [`check_identities`] at one (q, q') with relative tolerance `tolerance`. M' is taken here
/// as one directional derivative of M along q' (not from the partials that C is built from),
/// so the check is independent of the Christoffel code it tests. Also checks that M and U
/// read no velocity (their derivative along the velocities is exactly 0).
pub fn check_identities_at<L, const N: usize>(
    p: &L::Parameters<f64>,
    q: &[f64; N],
    dq: &[f64; N],
    tolerance: f64,
) -> Result<(), String>
where
    L: Lagrangian<N>,
{
    let x = state::<L, N>(q, dq);
    let at = configuration::<L, f64, N>(p, &x);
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
    let parameters =
        <L::Parameters<num_dual::Dual64>>::from_fn(|i| p.as_slice()[i].constant_in_tangent());
    let along = |direction: &[f64]| {
        <L::States<num_dual::Dual64>>::from_fn(|i| {
            num_dual::Dual64::new(x.as_slice()[i], direction[i])
        })
    };
    let mut velocities_only = vec![0.0; 2 * N];
    velocities_only[N..].fill(1.0);
    let on_velocities = along(&velocities_only);
    let reads_velocity = L::mass_matrix(&parameters, &on_velocities)
        .iter()
        .any(|m| m.eps != 0.0)
        || L::potential_energy(&parameters, &on_velocities).eps != 0.0;
    if reads_velocity {
        return Err(format!(
            "M(q) or U(q) depends on a velocity at q = {q:?}, q' = {dq:?}: they may read the \
             coordinates (the first {N} states) only"
        ));
    }
    let mut motion = vec![0.0; 2 * N];
    motion[..N].copy_from_slice(dq);
    let rate = L::mass_matrix(&parameters, &along(&motion)).map(f64::tangent_part);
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
    use crate::units::{
        DIMENSIONLESS, KILOGRAM, METRE, METRE_PER_SECOND, NEWTON, NEWTON_PER_METRE, RADIAN,
        RADIAN_PER_SECOND,
    };
    use crate::{Documentation, Experiment, Output, Real, State};
    use nalgebra::{Matrix2, Vector2};
    use num_dual::Dual64;

    /// A particle of mass m in the plane in polar coordinates q = (r, theta), in a potential
    /// U = k r^2 / 2, pushed by a radial force and a torque. Its terms are textbook:
    /// M = diag(m, m r^2), C = [[0, -m r theta'], [m r theta', m r r']], g = (k r, 0).
    struct Polar;

    crate::declare_model! {
        Polar {
            description: "A particle in polar coordinates",
            parameters: {
                m: Real::positive(KILOGRAM, 1.5, "Mass"),
                k: Real::positive(NEWTON_PER_METRE, 4.0, "Stiffness"),
            },
            inputs: {
                radial: Real::finite(NEWTON, 0.0, "Radial force"),
                torque: Real::finite(DIMENSIONLESS, 0.0, "Torque"),
            },
            states: {
                r: State::exact(METRE, 1.0, "Radius"),
                theta: State::exact(RADIAN, 0.0, "Angle"),
                dr: State::exact(METRE_PER_SECOND, 0.0, "Radial velocity"),
                dtheta: State::exact(RADIAN_PER_SECOND, 0.0, "Angular velocity"),
            },
            outputs: {
                unused: Output::calculated(DIMENSIONLESS, ""),
            },
            default_experiment: Experiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: 1e-6 },
            documentation: Documentation { summary: "", equations: "", parameter_source: "" },
        }
    }

    impl Lagrangian<2> for Polar {
        fn mass_matrix<T: Scalar>(p: &Parameters<T>, q: &States<T>) -> Matrix2<T> {
            Matrix2::new(p.m, T::zero(), T::zero(), p.m * q.r * q.r)
        }
        fn potential_energy<T: Scalar>(p: &Parameters<T>, q: &States<T>) -> T {
            T::constant(0.5) * p.k * q.r * q.r
        }
        fn generalized_forces<T: Scalar>(
            _p: &Parameters<T>,
            _q: &States<T>,
            u: &Inputs<T>,
        ) -> Vector2<T> {
            Vector2::new(u.radial, u.torque)
        }
    }

    const P: Parameters<f64> = Parameters::START;

    fn at(r: f64, theta: f64, dr: f64, dtheta: f64) -> States<f64> {
        States {
            r,
            theta,
            dr,
            dtheta,
        }
    }

    #[test]
    fn christoffel_coriolis_matrix_of_polar_coordinates_is_the_textbook_one() {
        let x = at(0.7, 0.3, -0.4, 2.0);
        let dq = Vector2::new(x.dr, x.dtheta);
        let c = configuration::<Polar, f64, 2>(&P, &x);
        let Parameters { m, k } = P;
        let expected = Matrix2::new(0.0, -m * x.r * x.dtheta, m * x.r * x.dtheta, m * x.r * x.dr);
        assert!((c.coriolis_matrix(&dq) - expected).norm() < 1e-14);
        assert!((c.gravity - Vector2::new(k * x.r, 0.0)).norm() < 1e-14);
    }

    #[test]
    fn accelerations_of_polar_coordinates_are_the_radial_and_angular_equations() {
        // m r'' - m r theta'^2 + k r = u_r;  m r^2 theta'' + 2 m r r' theta' = u_theta.
        let Parameters { m, k } = P;
        let (r, theta, dr, dtheta) = (0.7, 0.3, -0.4, 2.0);
        let u = Inputs {
            radial: 0.25,
            torque: -0.5,
        };
        let mut dx = States::default();
        state_derivatives::<Polar, f64, 2>(&P, &u, &at(r, theta, dr, dtheta), &mut dx);
        let ddr = (u.radial + m * r * dtheta * dtheta - k * r) / m;
        let ddtheta = (u.torque - 2.0 * m * r * dr * dtheta) / (m * r * r);
        assert_eq!((dx.r, dx.theta), (dr, dtheta));
        assert!(
            (dx.dr - ddr).abs() < 1e-14 && (dx.dtheta - ddtheta).abs() < 1e-14,
            "{dx:?}"
        );
    }

    #[test]
    fn energy_and_power_follow_the_mass_matrix_and_input_map() {
        let Parameters { m, k } = P;
        let x = at(0.7, 0.3, -0.4, 2.0);
        let e = energy::<Polar, f64, 2>(&P, &x);
        let kinetic = 0.5 * m * (x.dr * x.dr + x.r * x.r * x.dtheta * x.dtheta);
        assert!((e.kinetic - kinetic).abs() < 1e-15);
        assert!((e.potential - 0.5 * k * 0.49).abs() < 1e-15);
        assert!((e.total - (kinetic + 0.5 * k * 0.49)).abs() < 1e-15);
        let u = Inputs {
            radial: 0.25,
            torque: -0.5,
        };
        let power = power::<Polar, f64, 2>(&P, &u, &x);
        assert!((power - (-0.4 * 0.25 + 2.0 * -0.5)).abs() < 1e-15);
    }

    #[test]
    fn identities_hold_for_polar_coordinates_and_fail_for_a_wrong_mass_matrix() {
        check_identities::<Polar, 2>(&P, [1.0, 0.0], [0.5, 3.0], [2.0, 2.0]).unwrap();
        // An indefinite "mass matrix" is caught.
        let negative = Parameters { m: -1.0, k: 4.0 };
        let refused = check_identities_at::<Polar, 2>(&negative, &[1.0, 0.0], &[0.0, 0.0], 1e-12);
        assert!(refused.unwrap_err().contains("not positive definite"));
    }

    /// M(q) that reads a velocity by mistake.
    struct Leaky;

    impl Variables for Leaky {
        const DECLARATION: crate::ModelDeclaration = DECLARATION;
        const NOMINALS: &'static [f64] = <Polar as Variables>::NOMINALS;
        type Parameters<T: Copy> = Parameters<T>;
        type Inputs<T: Copy> = Inputs<T>;
        type States<T: Copy> = States<T>;
        type Outputs<T: Copy> = Outputs<T>;
    }

    impl Lagrangian<2> for Leaky {
        fn mass_matrix<T: Scalar>(p: &Parameters<T>, q: &States<T>) -> Matrix2<T> {
            Matrix2::new(p.m, T::zero(), T::zero(), p.m * q.r * q.dr)
        }
        fn potential_energy<T: Scalar>(p: &Parameters<T>, q: &States<T>) -> T {
            Polar::potential_energy(p, q)
        }
        fn generalized_forces<T: Scalar>(
            p: &Parameters<T>,
            q: &States<T>,
            u: &Inputs<T>,
        ) -> Vector2<T> {
            Polar::generalized_forces(p, q, u)
        }
    }

    #[test]
    fn a_mass_matrix_that_reads_a_velocity_is_refused() {
        let refused = check_identities_at::<Leaky, 2>(&P, &[1.0, 0.0], &[1.0, 0.0], 1e-12);
        assert!(refused.unwrap_err().contains("depends on a velocity"));
    }

    #[test]
    fn dual_evaluation_differentiates_the_accelerations_exactly() {
        // d(theta'')/d(r') by a dual number through the Christoffel symbols (which are
        // themselves derivatives) equals the closed form -2 theta' / r.
        let (r, dtheta) = (0.7, 2.0);
        let p = Parameters {
            m: Dual64::from(P.m),
            k: Dual64::from(P.k),
        };
        let x = States {
            r: Dual64::from(r),
            theta: Dual64::from(0.3),
            dr: Dual64::new(-0.4, 1.0),
            dtheta: Dual64::from(dtheta),
        };
        let u = Inputs::splat(Dual64::from(0.0));
        let mut dx = States::splat(Dual64::from(0.0));
        state_derivatives::<Polar, Dual64, 2>(&p, &u, &x, &mut dx);
        assert!(
            (dx.dtheta.eps - (-2.0 * dtheta / r)).abs() < 1e-14,
            "{}",
            dx.dtheta.eps
        );
        // theta'' does not depend on theta at all: an exact structural zero.
        let x = States {
            theta: Dual64::new(0.3, 1.0),
            dr: Dual64::from(-0.4),
            ..x
        };
        state_derivatives::<Polar, Dual64, 2>(&p, &u, &x, &mut dx);
        assert_eq!((dx.dr.eps, dx.dtheta.eps), (0.0, 0.0));
    }
}
