//! Fixed-step explicit integration (docs/model.md §10): the classical fourth-order Runge–Kutta step on a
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

/// One Lawson (integrating-factor) RK4 step of size `dt` for ẋ = L x + N(t, x) with a linear
/// part L whose flow the caller applies exactly: `system` gives the remainder N, `flow` maps
/// x ↦ exp(dt/2 · L) x, and `n1` = N(t, x). With E = exp(dt/2 · L):
///
/// k1 = N(t, x),  k2 = N(t + dt/2, E (x + dt/2 k1)),  k3 = N(t + dt/2, E x + dt/2 k2),
/// k4 = N(t + dt, E² x + dt E k3),  x' = E² x + dt/6 (E² k1 + 2 E (k2 + k3) + k4).
///
/// Fourth order like RK4, and exact — hence stable at any step — on the linear part, so the
/// step is limited by the rest only (L = 0 is RK4).
#[inline]
pub fn lawson_rk4_step_with_k1<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t: Real,
    x: &[Real; N],
    n1: &[Real; N],
    dt: Real,
    flow: impl Fn(&[Real; N]) -> [Real; N],
) -> [Real; N] {
    let h2 = 0.5 * dt;
    let ex = flow(x);
    let k2 = system.derivative(t + h2, &flow(&axpy(x, h2, n1)));
    let k3 = system.derivative(t + h2, &axpy(&ex, h2, &k2));
    let e2x = flow(&ex);
    let ek3 = flow(&k3);
    let k4 = system.derivative(t + dt, &axpy(&e2x, dt, &ek3));
    let e2k1 = flow(&flow(n1));
    let k23: [Real; N] = std::array::from_fn(|i| k2[i] + k3[i]);
    let ek23 = flow(&k23);
    std::array::from_fn(|i| e2x[i] + dt / 6.0 * (e2k1[i] + 2.0 * ek23[i] + k4[i]))
}

/// One RK4 step of size `dt` from (t, x).
/// One RK4 step of size `dt` from (t, x).
#[inline]
pub fn rk4_step<S: OdeSystem<N>, const N: usize>(system: &S, t: Real, x: &[Real; N], dt: Real) -> [Real; N] {
    let k1 = system.derivative(t, x);
    rk4_step_with_k1(system, t, x, &k1, dt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math;

    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn derivative(&self, _t: Real, x: &[Real; 2]) -> [Real; 2] {
            [x[1], -x[0]]
        }
    }

    /// ẋ = L x + sin t with a stiff, overdamped L (eigenvalues −1 and −1e4).
    struct Split;
    const L: [[Real; 2]; 2] = [[0.0, 1.0], [-1e4, -10_001.0]];
    impl OdeSystem<2> for Split {
        fn derivative(&self, t: Real, _x: &[Real; 2]) -> [Real; 2] {
            [0.0, math::sin(t)]
        }
    }

    struct Full;
    impl OdeSystem<2> for Full {
        fn derivative(&self, t: Real, x: &[Real; 2]) -> [Real; 2] {
            [L[0][0] * x[0] + L[0][1] * x[1], L[1][0] * x[0] + L[1][1] * x[1] + math::sin(t)]
        }
    }

    fn lawson(n: usize, t_end: Real) -> [Real; 2] {
        // exp(τL) for L with eigenvalues a = −1, b = −1e4: (b e^{aτ} − a e^{bτ})/(b − a) I +
        // (e^{bτ} − e^{aτ})/(b − a) L.
        let dt = t_end / n as Real;
        let (a, b, tau) = (-1.0_f64, -1e4_f64, 0.5 * dt);
        let c0 = (b * math::exp(a * tau) - a * math::exp(b * tau)) / (b - a);
        let c1 = (math::exp(b * tau) - math::exp(a * tau)) / (b - a);
        let flow = |x: &[Real; 2]| {
            [
                c0 * x[0] + c1 * (L[0][0] * x[0] + L[0][1] * x[1]),
                c0 * x[1] + c1 * (L[1][0] * x[0] + L[1][1] * x[1]),
            ]
        };
        let mut x = [1.0, 0.0];
        for i in 0..n {
            let t = i as Real * dt;
            let n1 = Split.derivative(t, &x);
            x = lawson_rk4_step_with_k1(&Split, t, &x, &n1, dt, flow);
        }
        x
    }

    #[test]
    fn lawson_rk4_is_stable_on_the_stiff_part() {
        // h λ = −100: far beyond RK4's −2.8; the result tracks a fine RK4 reference.
        let (x1, x2, x4) = (lawson(100, 1.0), lawson(200, 1.0), lawson(400, 1.0));
        assert!(x1.iter().all(|v| v.is_finite() && v.abs() < 2.0), "{x1:?}");
        let mut r = [1.0, 0.0];
        let n = 40_000;
        for i in 0..n {
            r = rk4_step(&Full, i as Real / n as Real, &r, 1.0 / n as Real);
        }
        let e = |x: [Real; 2]| (x[0] - r[0]).abs().max((x[1] - r[1]).abs() / 1e2);
        // The forced stiff component's error is first order (Lawson's order reduction) but
        // small; it falls with the step.
        assert!(e(x1) < 2e-5 && e(x2) < e(x1) && e(x4) < e(x2), "{} {} {}", e(x1), e(x2), e(x4));
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |n: usize| {
            let dt = 1.0 / n as f64;
            let mut x = [1.0, 0.0];
            for i in 0..n {
                x = rk4_step(&Oscillator, i as f64 * dt, &x, dt);
            }
            (x[0] - math::cos(1.0)).abs()
        };
        let ratio = err(20) / err(40);
        assert!((ratio - 16.0).abs() < 1.0, "error ratio {ratio}");
    }
}
