//! Fixed-step explicit integration (MODEL §10): the classical fourth-order Runge–Kutta step on a
//! fixed-size state, allocation-free.

use crate::math::Real;

/// A first-order ODE ẋ = f(t, x) on a state of `N` reals.
pub trait OdeSystem<const N: usize> {
    /// The time derivative f(t, x).
    fn derivative(&self, t: Real, x: &[Real; N]) -> [Real; N];
}

#[inline]
fn axpy<const N: usize>(x: &[Real; N], a: Real, k: &[Real; N]) -> [Real; N] {
    std::array::from_fn(|i| x[i] + a * k[i])
}

/// One RK4 step of size `dt` from (t, x), given k1 = f(t, x) already evaluated (callers that
/// need the forces at the step's start evaluate it themselves and pass it in).
#[inline]
pub fn rk4_step_with_k1<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t: Real,
    x: &[Real; N],
    k1: &[Real; N],
    dt: Real,
) -> [Real; N] {
    let k2 = system.derivative(t + 0.5 * dt, &axpy(x, 0.5 * dt, k1));
    let k3 = system.derivative(t + 0.5 * dt, &axpy(x, 0.5 * dt, &k2));
    let k4 = system.derivative(t + dt, &axpy(x, dt, &k3));
    std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]))
}

/// One RK4 step of size `dt` from (t, x).
#[inline]
pub fn rk4_step<S: OdeSystem<N>, const N: usize>(system: &S, t: Real, x: &[Real; N], dt: Real) -> [Real; N] {
    let k1 = system.derivative(t, x);
    rk4_step_with_k1(system, t, x, &k1, dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn derivative(&self, _t: Real, x: &[Real; 2]) -> [Real; 2] {
            [x[1], -x[0]]
        }
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |n: usize| {
            let dt = 1.0 / n as f64;
            let mut x = [1.0, 0.0];
            for i in 0..n {
                x = rk4_step(&Oscillator, i as f64 * dt, &x, dt);
            }
            (x[0] - 1f64.cos()).abs()
        };
        let ratio = err(20) / err(40);
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}");
    }
}
