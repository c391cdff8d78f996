//! What the image measures, in order: per robot and form a module of wrappers
//! (`kr500_f32::torque`, …), each `#[inline(never)]` so that it is one symbol of the ELF whose
//! call graph gives its flash and stack, called once between the markers at the first state
//! of the box and then, unmeasured, at the others; its outputs printed at every state.

use core::hint::black_box;

use crate::out::{Line, Words};
use crate::state::{self, State, STATES};
use crate::{dynsimp_measure_begin, dynsimp_measure_end};

/// Gains of the computed-torque law `τ = M (q̈_d + Kp e + Kd ė) + H` (1/s², 1/s).
const KP: f32 = 100.0;
const KD: f32 = 20.0;

macro_rules! wrapper {
    (torque, $m:ident, $t:ty, $n:expr) => {
        #[inline(never)]
        pub fn torque(s: &State<$t, $n>) -> [$t; $n] {
            $m::torque(&s.q, &s.qd, &s.qdd)
        }
    };
    (mass_matrix, $m:ident, $t:ty, $n:expr) => {
        #[inline(never)]
        pub fn mass_matrix(s: &State<$t, $n>) -> [[$t; $n]; $n] {
            $m::mass_matrix(&s.q)
        }
    };
    (h_vector, $m:ident, $t:ty, $n:expr) => {
        #[inline(never)]
        pub fn h_vector(s: &State<$t, $n>) -> [$t; $n] {
            $m::h_vector(&s.q, &s.qd)
        }
    };
    (mass_matrix_and_h_vector, $m:ident, $t:ty, $n:expr) => {
        #[inline(never)]
        pub fn mass_matrix_and_h_vector(s: &State<$t, $n>) -> ([[$t; $n]; $n], [$t; $n]) {
            $m::mass_matrix_and_h_vector(&s.q, &s.qd)
        }
    };
    (gravity, $m:ident, $t:ty, $n:expr) => {
        #[inline(never)]
        pub fn gravity(s: &State<$t, $n>) -> [$t; $n] {
            $m::gravity(&s.q)
        }
    };
    (forward_dynamics, $m:ident, $t:ty, $n:expr) => {
        #[inline(never)]
        pub fn forward_dynamics(s: &State<$t, $n>) -> Option<[$t; $n]> {
            $m::forward_dynamics(&s.q, &s.qd, &s.tau)
        }
    };
    (jacobian, $m:ident, $t:ty, $n:expr) => {
        #[inline(never)]
        pub fn jacobian(s: &State<$t, $n>) -> [[$t; $n]; 6] {
            $m::jacobian(&s.q)
        }
    };
    // one control step: M and H, then τ = M (q̈_d + Kp e + Kd ė) + H
    (computed_torque, $m:ident, $t:ty, $n:expr) => {
        #[inline(never)]
        pub fn computed_torque(s: &State<$t, $n>) -> [$t; $n] {
            let (m, h) = $m::mass_matrix_and_h_vector(&s.q, &s.qd);
            let mut v = [0.0; $n];
            for j in 0..$n {
                v[j] = s.qdd[j]
                    + super::KP as $t * (s.q_d[j] - s.q[j])
                    + super::KD as $t * (s.qd_d[j] - s.qd[j]);
            }
            let mut tau = h;
            for i in 0..$n {
                for j in 0..$n {
                    tau[i] += m[i][j] * v[j];
                }
            }
            tau
        }
    };
}

macro_rules! wrappers {
    ($name:ident = $($m:ident)::+, $t:ty, $n:expr; $($kind:ident),+) => {
        #[allow(dead_code)]
        mod $name {
            use crate::state::State;
            use crate::$($m)::+ as model;
            $( wrapper!($kind, model, $t, $n); )+
        }
    };
}

wrappers!(kr500_f32 = kr500::f32, f32, 6; torque, mass_matrix, h_vector,
    mass_matrix_and_h_vector, gravity, forward_dynamics, jacobian, computed_torque);
wrappers!(panda_f32 = panda::f32, f32, 7; torque, mass_matrix, h_vector,
    mass_matrix_and_h_vector, gravity, forward_dynamics, jacobian, computed_torque);
wrappers!(kr500_unsimplified_f32 = kr500_unsimplified::f32, f32, 6; torque, mass_matrix,
    h_vector, mass_matrix_and_h_vector);
wrappers!(kr500_budget_0_1_f32 = kr500_budget_0_1::f32, f32, 6; torque);
wrappers!(kr500_budget_1_f32 = kr500_budget_1::f32, f32, 6; torque);
wrappers!(kr500_budget_5_f32 = kr500_budget_5::f32, f32, 6; torque);
wrappers!(kr500_f64 = kr500, f64, 6; torque, mass_matrix, h_vector,
    mass_matrix_and_h_vector, gravity, forward_dynamics, jacobian, computed_torque);
wrappers!(kr500_exact_f64 = kr500::exact, f64, 6; torque, mass_matrix, h_vector,
    mass_matrix_and_h_vector, gravity, forward_dynamics);
wrappers!(kr500_harmonic_f64 = kr500::harmonic, f64, 6; torque, mass_matrix, h_vector,
    mass_matrix_and_h_vector, gravity);
wrappers!(kr500_budget_0_1_f64 = kr500_budget_0_1, f64, 6; torque);
wrappers!(kr500_budget_1_f64 = kr500_budget_1, f64, 6; torque);
wrappers!(kr500_budget_5_f64 = kr500_budget_5, f64, 6; torque);
wrappers!(panda_f64 = panda, f64, 7; torque, mass_matrix, h_vector,
    mass_matrix_and_h_vector, gravity, forward_dynamics, jacobian, computed_torque);
wrappers!(panda_exact_f64 = panda::exact, f64, 7; torque, mass_matrix_and_h_vector);

/// Hands out the measurement ids in order and prints what each is.
struct Runner {
    next: u32,
}

impl Runner {
    /// One call between the markers; prints `case ID FUNCTION INPUT` first.
    fn measure<S, R>(&mut self, function: &str, input: &str, f: fn(&S) -> R, s: &S) -> R {
        let id = self.next;
        self.next += 1;
        Line::new("case")
            .number(id)
            .word(function)
            .word(input)
            .end();
        let s = black_box(s);
        dynsimp_measure_begin(id);
        let r = f(s);
        dynsimp_measure_end(id);
        black_box(r)
    }

    /// Measured at the first state, evaluated at all; prints `out FUNCTION K WORDS…`.
    fn evaluate<S, R: Words>(&mut self, function: &str, f: fn(&S) -> R, states: &[S]) {
        for (k, s) in states.iter().enumerate() {
            let r = if k == 0 {
                self.measure(function, "box", f, s)
            } else {
                black_box(f(black_box(s)))
            };
            let mut line = Line::new("out");
            line.word(function).number(k as u32);
            r.words(&mut line);
            line.end();
        }
    }
}

fn print_states<const N: usize>(robot: &str, states: &[State<f64, N>]) {
    for (k, s) in states.iter().enumerate() {
        let mut line = Line::new("state");
        line.word(robot).number(k as u32);
        s.q.words(&mut line);
        s.qd.words(&mut line);
        s.qdd.words(&mut line);
        s.tau.words(&mut line);
        line.end();
    }
}

fn print_bound<B: Words>(function: &str, bound: &B) {
    let mut line = Line::new("bound");
    line.word(function);
    bound.words(&mut line);
    line.end();
}

/// Evaluates `module::kind` for each kind listed, at `states`.
macro_rules! evaluate {
    ($runner:expr, $states:expr, $module:ident: $($kind:ident),+) => {
        $( $runner.evaluate(
            concat!(stringify!($module), "::", stringify!($kind)),
            $module::$kind,
            $states,
        ); )+
    };
}

/// The inputs of the worst case: every joint angle at one of these (the rest of the state in
/// the box).
const SPECIAL_POSITIONS: [(&str, f32); 6] = [
    ("nan", f32::NAN),
    ("+inf", f32::INFINITY),
    ("-inf", f32::NEG_INFINITY),
    ("max", f32::MAX),
    ("2^14", 16384.0),
    ("-2^20", -1048576.0),
];

/// Runs every case; false if something could not be evaluated.
// `as f64` on the bounds: they are `f64` today, and the casts keep this working were an `f32`
// module to give them as `f32`.
#[allow(clippy::unnecessary_cast)]
pub fn run() -> bool {
    let mut r = Runner { next: 0 };
    Line::new("image")
        .word(if cfg!(feature = "m7") {
            "cortex-m7"
        } else {
            "cortex-m4f"
        })
        .end();
    // the empty window: what the markers alone count
    r.measure("overhead", "none", |_: &()| (), &());

    let kr500: [State<f64, 6>; STATES] = core::array::from_fn(|k| {
        use crate::kr500 as m;
        state::in_box(
            &m::BOX_POSITION,
            &m::BOX_VELOCITY,
            &m::BOX_ACCELERATION,
            m::exact::torque,
            k,
        )
    });
    let panda: [State<f64, 7>; STATES] = core::array::from_fn(|k| {
        use crate::panda as m;
        state::in_box(
            &m::BOX_POSITION,
            &m::BOX_VELOCITY,
            &m::BOX_ACCELERATION,
            m::exact::torque,
            k,
        )
    });
    print_states("kr500", &kr500);
    print_states("panda", &panda);
    let kr500_32 = kr500.map(|s| state::single(&s));
    let panda_32 = panda.map(|s| state::single(&s));

    print_bound(
        "kr500_f32::torque",
        &crate::kr500::f32::TORQUE_ERROR_BOUND.map(|b| b as f64),
    );
    print_bound(
        "kr500_f64::torque",
        &crate::kr500::TORQUE_ERROR_BOUND.map(|b| b as f64),
    );
    print_bound(
        "kr500_f32::mass_matrix",
        &crate::kr500::f32::MASS_MATRIX_ERROR_BOUND.map(|row| row.map(|b| b as f64)),
    );
    print_bound(
        "kr500_f32::h_vector",
        &crate::kr500::f32::H_VECTOR_ERROR_BOUND.map(|b| b as f64),
    );
    print_bound(
        "kr500_f32::gravity",
        &crate::kr500::f32::GRAVITY_ERROR_BOUND.map(|b| b as f64),
    );
    print_bound(
        "kr500_f64::mass_matrix",
        &crate::kr500::MASS_MATRIX_ERROR_BOUND.map(|row| row.map(|b| b as f64)),
    );
    print_bound(
        "kr500_f64::h_vector",
        &crate::kr500::H_VECTOR_ERROR_BOUND.map(|b| b as f64),
    );
    print_bound(
        "kr500_f64::gravity",
        &crate::kr500::GRAVITY_ERROR_BOUND.map(|b| b as f64),
    );

    evaluate!(r, &kr500_32, kr500_f32: torque, mass_matrix, h_vector, mass_matrix_and_h_vector,
        gravity, forward_dynamics, jacobian, computed_torque);
    evaluate!(r, &kr500_32, kr500_unsimplified_f32: torque, mass_matrix, h_vector,
        mass_matrix_and_h_vector);
    evaluate!(r, &kr500_32, kr500_budget_0_1_f32: torque);
    evaluate!(r, &kr500_32, kr500_budget_1_f32: torque);
    evaluate!(r, &kr500_32, kr500_budget_5_f32: torque);
    evaluate!(r, &panda_32, panda_f32: torque, mass_matrix, h_vector, mass_matrix_and_h_vector,
        gravity, forward_dynamics, jacobian, computed_torque);

    // the worst case of every f32 function of the KR500
    for (input, x) in SPECIAL_POSITIONS {
        let s = state::with_positions(&kr500_32[0], x);
        r.measure("kr500_f32::torque", input, kr500_f32::torque, &s);
        r.measure("kr500_f32::mass_matrix", input, kr500_f32::mass_matrix, &s);
        r.measure("kr500_f32::h_vector", input, kr500_f32::h_vector, &s);
        r.measure(
            "kr500_f32::mass_matrix_and_h_vector",
            input,
            kr500_f32::mass_matrix_and_h_vector,
            &s,
        );
        r.measure("kr500_f32::gravity", input, kr500_f32::gravity, &s);
        r.measure(
            "kr500_f32::forward_dynamics",
            input,
            kr500_f32::forward_dynamics,
            &s,
        );
        r.measure("kr500_f32::jacobian", input, kr500_f32::jacobian, &s);
    }

    // double precision: in hardware on the Cortex-M7, in software on the Cortex-M4F (there
    // only the two torques, for the record)
    evaluate!(r, &kr500, kr500_f64: torque);
    evaluate!(r, &kr500, kr500_exact_f64: torque);
    if cfg!(feature = "m7") {
        evaluate!(r, &kr500, kr500_f64: mass_matrix, h_vector, mass_matrix_and_h_vector,
            gravity, forward_dynamics, jacobian, computed_torque);
        evaluate!(r, &kr500, kr500_exact_f64: mass_matrix, h_vector, mass_matrix_and_h_vector,
            gravity, forward_dynamics);
        evaluate!(r, &kr500, kr500_harmonic_f64: torque, mass_matrix, h_vector,
            mass_matrix_and_h_vector, gravity);
        evaluate!(r, &kr500, kr500_budget_0_1_f64: torque);
        evaluate!(r, &kr500, kr500_budget_1_f64: torque);
        evaluate!(r, &kr500, kr500_budget_5_f64: torque);
        evaluate!(r, &panda, panda_f64: torque, mass_matrix, h_vector, mass_matrix_and_h_vector,
            gravity, forward_dynamics, jacobian, computed_torque);
        evaluate!(r, &panda, panda_exact_f64: torque, mass_matrix_and_h_vector);
    }
    Line::new("done").number(r.next).end();
    true
}
