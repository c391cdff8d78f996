//! The report an image prints: every function of the module at every state, one line per
//! state and function, each value as the hex bits of its IEEE representation:
//!
//! ```text
//! dynsimp-firmware f32                          the precision evaluated
//! measure 101 kuka_kr500_2mt torque             the marker ids (see `measure`)
//! kuka_kr500_2mt 0 state 1 <q> <qd> <qdd>       state 0, built inside the box (1)
//! kuka_kr500_2mt 0 torque <6 values>
//! kuka_kr500_2mt 0 mass_matrix <36 values, row by row>
//! ...
//! kuka_kr500_2mt 0 forward_dynamics none        (no solution: a pivot not positive)
//! kuka_kr500_2mt 0 in_box 1
//! end
//! ```
//!
//! `forward_dynamics` is evaluated at the torques `torque` gave for the state, so that its
//! result should come back close to the state's `q̈`.

use core::fmt::{self, Write};

use crate::measure::between_markers;
use crate::states::State;

/// The functions evaluated, in the order of each state's lines; a function's marker id is
/// `100 · (robot number) + (its position here, from 1)`.
pub const FUNCTIONS: [&str; 8] = [
    "torque",
    "mass_matrix",
    "h_vector",
    "mass_matrix_and_h_vector",
    "gravity",
    "jacobian",
    "forward_dynamics",
    "in_box",
];

/// The robots, in report order (robot number = position + 1).
pub const ROBOTS: [&str; 2] = ["kuka_kr500_2mt", "franka_panda"];

/// The marker id of `FUNCTIONS[function]` for `ROBOTS[robot]`.
pub const fn measure_id(robot: usize, function: usize) -> u32 {
    (100 * (robot + 1) + function + 1) as u32
}

/// A value printed as its bits.
pub trait Bits: Copy {
    fn write_bits(self, w: &mut dyn Write) -> fmt::Result;
}

impl Bits for f32 {
    fn write_bits(self, w: &mut dyn Write) -> fmt::Result {
        write!(w, " {:08x}", self.to_bits())
    }
}

impl Bits for f64 {
    fn write_bits(self, w: &mut dyn Write) -> fmt::Result {
        write!(w, " {:016x}", self.to_bits())
    }
}

/// One line: `<robot> <state> <function>` and the values.
fn line<F: Bits>(w: &mut dyn Write, prefix: (&str, usize, &str), values: &[F]) -> fmt::Result {
    let (robot, state, function) = prefix;
    write!(w, "{robot} {state} {function}")?;
    for v in values {
        v.write_bits(w)?;
    }
    w.write_char('\n')
}

/// The report's first lines: the precision and the table of marker ids.
fn header(w: &mut dyn Write, precision: &str) -> fmt::Result {
    writeln!(w, "dynsimp-firmware {precision}")?;
    for (r, robot) in ROBOTS.iter().enumerate() {
        for (f, function) in FUNCTIONS.iter().enumerate() {
            writeln!(w, "measure {} {robot} {function}", measure_id(r, f))?;
        }
    }
    Ok(())
}

/// The report of one robot: `$m` is the module evaluated (`kr500::f32`, or `kr500` for the
/// `f64` top level), `$in_box` the box test in the module's precision.
macro_rules! robot_report {
    ($name:ident, $robot:expr, $m:path, $float:ty, $dof:expr, $in_box:expr) => {
        pub fn $name(w: &mut dyn Write, states: &[State<$float, { $dof }>]) -> fmt::Result {
            use $m as m;
            let robot = ROBOTS[$robot];
            let id = |function: &str| {
                let f = FUNCTIONS.iter().position(|f| *f == function).unwrap_or(0);
                measure_id($robot, f)
            };
            for (i, s) in states.iter().enumerate() {
                let (q, qd, qdd) = (&s.q, &s.qd, &s.qdd);
                write!(w, "{robot} {i} state {}", u8::from(s.inside))?;
                for v in q.iter().chain(qd).chain(qdd) {
                    v.write_bits(w)?;
                }
                w.write_char('\n')?;

                let tau = between_markers(id("torque"), || m::torque(q, qd, qdd));
                line(w, (robot, i, "torque"), &tau)?;
                let mm = between_markers(id("mass_matrix"), || m::mass_matrix(q));
                line(w, (robot, i, "mass_matrix"), mm.as_flattened())?;
                let h = between_markers(id("h_vector"), || m::h_vector(q, qd));
                line(w, (robot, i, "h_vector"), &h)?;
                let (mm, h) = between_markers(id("mass_matrix_and_h_vector"), || {
                    m::mass_matrix_and_h_vector(q, qd)
                });
                write!(w, "{robot} {i} mass_matrix_and_h_vector")?;
                for v in mm.as_flattened().iter().chain(&h) {
                    v.write_bits(w)?;
                }
                w.write_char('\n')?;
                let g = between_markers(id("gravity"), || m::gravity(q));
                line(w, (robot, i, "gravity"), &g)?;
                let j = between_markers(id("jacobian"), || m::jacobian(q));
                line(w, (robot, i, "jacobian"), j.as_flattened())?;
                let qdd_back =
                    between_markers(id("forward_dynamics"), || m::forward_dynamics(q, qd, &tau));
                match qdd_back {
                    Some(x) => line(w, (robot, i, "forward_dynamics"), &x)?,
                    None => writeln!(w, "{robot} {i} forward_dynamics none")?,
                }
                let inside = between_markers(id("in_box"), || $in_box(q, qd, qdd));
                writeln!(w, "{robot} {i} in_box {}", u8::from(inside))?;
            }
            Ok(())
        }
    };
}

#[cfg(feature = "f32")]
mod single {
    use super::*;
    use crate::models::{kr500, panda};

    robot_report!(kr500, 0, kr500::f32, f32, kr500::DOF, kr500::f32::in_box);
    robot_report!(panda, 1, panda::f32, f32, panda::DOF, panda::f32::in_box);
}

#[cfg(feature = "f64")]
mod double {
    use super::*;
    use crate::models::{kr500, panda};

    robot_report!(kr500, 0, kr500, f64, kr500::DOF, kr500::in_box);
    robot_report!(panda, 1, panda, f64, panda::DOF, panda::in_box);
}

/// The whole report of the `f32` module, at `crate::states`' states.
#[cfg(feature = "f32")]
pub fn report_f32(w: &mut dyn Write) -> fmt::Result {
    use crate::states::{KR500_F32, PANDA_F32};
    header(w, "f32")?;
    single::kr500(w, &KR500_F32)?;
    single::panda(w, &PANDA_F32)?;
    writeln!(w, "end")
}

/// The whole report of the `f64` top level, at `crate::states`' states.
#[cfg(feature = "f64")]
pub fn report_f64(w: &mut dyn Write) -> fmt::Result {
    use crate::states::{KR500, PANDA};
    header(w, "f64")?;
    double::kr500(w, &KR500)?;
    double::panda(w, &PANDA)?;
    writeln!(w, "end")
}
