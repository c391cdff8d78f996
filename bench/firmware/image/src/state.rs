//! The states the image evaluates: drawn from the robot's box (a fixed pattern of fractions,
//! computed in `f64`), the torque `exact::torque` gives there (the input of forward dynamics),
//! and a desired trajectory nearby for the computed-torque law.

/// One state and what the measured functions read besides it.
#[derive(Clone, Copy)]
pub struct State<T, const N: usize> {
    pub q: [T; N],
    pub qd: [T; N],
    pub qdd: [T; N],
    /// joint torques, the input of forward dynamics
    pub tau: [T; N],
    /// desired position and velocity; `qdd` is the desired acceleration
    pub q_d: [T; N],
    pub qd_d: [T; N],
}

/// How many states of the box each function is evaluated at (the first one is measured).
pub const STATES: usize = 4;

const FRACTIONS: [f64; 7] = [0.5, 0.13, 0.87, 0.31, 0.66, 0.05, 0.94];

fn draw<const N: usize>(range: &[[f64; 2]; N], k: usize, column: usize) -> [f64; N] {
    let mut x = [0.0; N];
    for (j, r) in range.iter().enumerate() {
        let f = FRACTIONS[(3 * k + j + 2 * column) % FRACTIONS.len()];
        x[j] = r[0] + (r[1] - r[0]) * f;
    }
    x
}

/// A torque function of the exact model: `(q, qd, qdd) -> tau`.
pub type Torque<const N: usize> = fn(&[f64; N], &[f64; N], &[f64; N]) -> [f64; N];

/// State `k` of the box `(position, velocity, acceleration)`; `torque` is the exact model.
pub fn in_box<const N: usize>(
    position: &[[f64; 2]; N],
    velocity: &[[f64; 2]; N],
    acceleration: &[[f64; 2]; N],
    torque: Torque<N>,
    k: usize,
) -> State<f64, N> {
    let q = draw(position, k, 0);
    let qd = draw(velocity, k, 1);
    let qdd = draw(acceleration, k, 2);
    let mut q_d = q;
    let mut qd_d = qd;
    for j in 0..N {
        q_d[j] += 0.01 * (j + 1) as f64;
        qd_d[j] *= 0.9;
    }
    State {
        q,
        qd,
        qdd,
        tau: torque(&q, &qd, &qdd),
        q_d,
        qd_d,
    }
}

/// Every position set to `x` (NaN, ±inf, a huge angle): the inputs of the worst case.
pub fn with_positions<T: Copy, const N: usize>(s: &State<T, N>, x: T) -> State<T, N> {
    State { q: [x; N], ..*s }
}

fn to_f32<const N: usize>(x: &[f64; N]) -> [f32; N] {
    x.map(|v| v as f32)
}

pub fn single<const N: usize>(s: &State<f64, N>) -> State<f32, N> {
    State {
        q: to_f32(&s.q),
        qd: to_f32(&s.qd),
        qdd: to_f32(&s.qdd),
        tau: to_f32(&s.tau),
        q_d: to_f32(&s.q_d),
        qd_d: to_f32(&s.qd_d),
    }
}
