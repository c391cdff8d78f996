//! Randomly generated serial chains in modified DH, with physically valid inertias.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::PathBuf;

use dynsimp_codegen::robot::{
    Constant, DhRow, Elementary, Frame, Inertials, JointKind, LinkInertia, Range, Robot, StateBox,
};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// An `n`-joint all-revolute random chain (see [`random_chain_with`]).
pub fn random_chain(seed: u64, n: usize) -> Robot {
    random_chain_with(seed, &vec![JointKind::Revolute; n])
}

/// A random serial chain with the given joint kinds, base outwards (`Fixed` entries make
/// rigidly attached frames without inertia).
///
/// Twists α are random in (−π, π) and kept away from multiples of π/2; d and r are zero
/// with probability 1/5, otherwise ±0.05..1 m; θ offsets are non-zero with probability 1/2.
/// Gravity has a random direction and |g| = 9.81. Workspace: positions ±π (revolute) or
/// ±0.5 m (prismatic), velocities ±2, accelerations ±5. Inertias: mass 1..50 kg, centre of
/// mass within 0.3 m of O_j, a random physically valid tensor about the centre of mass moved
/// to O_j by the parallel-axis theorem; rotor inertia zero with probability 1/3.
pub fn random_chain_with(seed: u64, kinds: &[JointKind]) -> Robot {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = Vec::with_capacity(kinds.len());
    let mut inertias = Vec::new();
    let mut position = Vec::new();
    for (index, &kind) in kinds.iter().enumerate() {
        let alpha = random_twist(&mut rng);
        let d = random_length(&mut rng);
        let r = random_length(&mut rng);
        let theta = if rng.gen_bool(0.5) {
            rng.gen_range(-PI..PI)
        } else {
            0.0
        };
        let mut placement = vec![
            Elementary::RotX(number(alpha)),
            Elementary::TransX(number(d)),
        ];
        let offset = match kind {
            JointKind::Revolute => {
                placement.push(Elementary::TransZ(number(r)));
                theta
            }
            JointKind::Prismatic => {
                placement.push(Elementary::RotZ(number(theta)));
                r
            }
            JointKind::Fixed => {
                placement.push(Elementary::RotZ(number(theta)));
                placement.push(Elementary::TransZ(number(r)));
                0.0
            }
        };
        placement.retain(|e| !constant_of(e).is_zero());
        frames.push(Frame {
            name: (index + 1).to_string(),
            kind,
            actuated: kind != JointKind::Fixed,
            placement,
            offset: number(offset),
            dh: Some(DhRow {
                alpha: number(alpha),
                d: number(d),
                theta: number(theta),
                r: number(r),
            }),
            link: None,
        });
        match kind {
            JointKind::Fixed => {}
            JointKind::Revolute => position.push(Range { lo: -PI, hi: PI }),
            JointKind::Prismatic => position.push(Range { lo: -0.5, hi: 0.5 }),
        }
        if kind != JointKind::Fixed {
            inertias.push(random_inertia(&mut rng));
        }
    }
    let dof = position.len();
    let g = random_unit(&mut rng) * 9.81;
    Robot {
        name: format!("random_chain_{seed}"),
        source: PathBuf::from(format!("<random chain {seed}>")),
        gravity: [g.x, g.y, g.z],
        lengths: BTreeMap::new(),
        frames,
        workspace: StateBox {
            position,
            velocity: vec![Range { lo: -2.0, hi: 2.0 }; dof],
            acceleration: vec![Range { lo: -5.0, hi: 5.0 }; dof],
        },
        boxes: BTreeMap::new(),
        inertials: Inertials::Standard(inertias),
        notes: Vec::new(),
        friction: vec![Default::default(); dof],
        inputs: Vec::new(),
    }
}

fn number(value: f64) -> Constant {
    Constant {
        value,
        symbol: None,
    }
}

fn constant_of(e: &Elementary) -> &Constant {
    match e {
        Elementary::RotX(c)
        | Elementary::RotY(c)
        | Elementary::RotZ(c)
        | Elementary::TransX(c)
        | Elementary::TransY(c)
        | Elementary::TransZ(c) => c,
    }
}

/// A twist in (−π, π) at least 0.05 rad away from every multiple of π/2.
fn random_twist(rng: &mut StdRng) -> f64 {
    loop {
        let a: f64 = rng.gen_range(-PI..PI);
        let to_multiple = (a / FRAC_PI_2 - (a / FRAC_PI_2).round()).abs() * FRAC_PI_2;
        if to_multiple > 0.05 {
            return a;
        }
    }
}

/// Zero with probability 1/5, otherwise a magnitude in 0.05..1 m with a random sign.
fn random_length(rng: &mut StdRng) -> f64 {
    if rng.gen_bool(0.2) {
        0.0
    } else {
        let magnitude = rng.gen_range(0.05..1.0);
        if rng.gen_bool(0.5) {
            magnitude
        } else {
            -magnitude
        }
    }
}

/// A uniformly distributed unit vector (rejection sampling in the unit ball).
fn random_unit(rng: &mut StdRng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let norm = v.norm();
        if norm > 0.1 && norm <= 1.0 {
            return v / norm;
        }
    }
}

/// A uniformly distributed rotation (normalised quaternion from the unit 4-ball).
fn random_rotation(rng: &mut StdRng) -> Matrix3<f64> {
    loop {
        let q = Quaternion::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let norm = q.norm();
        if norm > 0.1 && norm <= 1.0 {
            return UnitQuaternion::from_quaternion(q)
                .to_rotation_matrix()
                .into_inner();
        }
    }
}

/// Khalil's parameters of a random, physically valid rigid body.
fn random_inertia(rng: &mut StdRng) -> LinkInertia {
    let m: f64 = rng.gen_range(1.0..50.0);
    let com = random_unit(rng) * rng.gen_range(0.0..0.3);
    // Principal second moments σ_k = ∫x_k² dm ≥ 0; the principal moments of inertia
    // σ₂+σ₃, σ₁+σ₃, σ₁+σ₂ then satisfy the triangle inequality by construction.
    let sigma: Vec<f64> = (0..3)
        .map(|_| m * rng.gen_range(0.02f64..0.3).powi(2))
        .collect();
    let principal = Matrix3::from_diagonal(&Vector3::new(
        sigma[1] + sigma[2],
        sigma[0] + sigma[2],
        sigma[0] + sigma[1],
    ));
    let rot = random_rotation(rng);
    let about_com = rot * principal * rot.transpose();
    let about_origin =
        about_com + m * (com.norm_squared() * Matrix3::identity() - com * com.transpose());
    let ms = m * com;
    let ia = if rng.gen_bool(1.0 / 3.0) {
        0.0
    } else {
        rng.gen_range(0.01..2.0)
    };
    LinkInertia {
        xx: about_origin[(0, 0)],
        xy: about_origin[(0, 1)],
        xz: about_origin[(0, 2)],
        yy: about_origin[(1, 1)],
        yz: about_origin[(1, 2)],
        zz: about_origin[(2, 2)],
        mx: ms.x,
        my: ms.y,
        mz: ms.z,
        m,
        ia,
    }
}
