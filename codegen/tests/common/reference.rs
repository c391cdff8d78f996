//! Independent numeric reference for `M(q) q̈ + H(q, q̇) = Γ`.
//!
//! Shares no code with the symbolic engine: it reads only the parsed [`Robot`]. Two
//! families, deliberately built on separate kinematics so that they check each other:
//!
//! - [`rnea`] and [`kinetic_energy`]: recursive Newton–Euler in Khalil's 3D-vector form, every
//!   quantity in its own link frame, link-to-link placements composed as nalgebra isometries.
//! - [`crba`] and [`potential_energy`]: everything in the base frame, poses as explicit 4×4
//!   homogeneous matrices, spatial (6D Plücker) inertias summed into composite bodies.
//!
//! Geometry: Khalil–Kleinfinger modified DH. Frame j relative to frame j−1 is the product,
//! left to right, of `frame.placement`, then `Rot(z, q + offset)` (revolute) or
//! `Trans(z, q + offset)` (prismatic); a fixed frame is its placement only and carries no
//! inertia. Inertial parameters are Khalil's standard ones, about O_j in frame j; the rotor
//! inertia `Ia_j` adds `Ia_j q̈_j` to `Γ_j`. Gravity enters as the base acceleration `−g`.
//!
//! Derivatives: the algorithms are generic over the scalar ([`dual::Real`]), and
//! [`torque_derivatives`], [`gravity_derivative`] and [`forward_dynamics_derivatives`] run them
//! on dual numbers (forward mode, one input direction per pass), exact to rounding.
#![allow(dead_code)]

use dynsimp_codegen::robot::{Elementary, Frame, Inertials, JointKind, LinkInertia, Robot};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Matrix4, Matrix6, Vector3, Vector6};

#[path = "dual.rs"]
pub mod dual;
use dual::{constants, seeded, Dual, Real};

/// The standard parameters, one per moving frame; panics on base parameters.
fn standard_inertials(robot: &Robot) -> &[LinkInertia] {
    match &robot.inertials {
        Inertials::Standard(links) => {
            assert_eq!(
                links.len(),
                robot.dof(),
                "{}: one standard inertia per moving frame expected",
                robot.name
            );
            links
        }
        Inertials::Base(_) => panic!(
            "{}: the numeric reference needs standard inertial parameters, \
             not identified base parameters",
            robot.name
        ),
    }
}

fn check_len<T>(robot: &Robot, what: &str, v: &[T]) {
    assert_eq!(
        v.len(),
        robot.dof(),
        "{}: {what} has the wrong length",
        robot.name
    );
}

/// Khalil's inertia tensor about O_j, in frame j.
fn tensor(l: &LinkInertia) -> Matrix3<f64> {
    Matrix3::new(l.xx, l.xy, l.xz, l.xy, l.yy, l.yz, l.xz, l.yz, l.zz)
}

fn first_moment(l: &LinkInertia) -> Vector3<f64> {
    Vector3::new(l.mx, l.my, l.mz)
}

/// `c` as a matrix of the scalar `T` (its entries are constants of the robot file).
fn constant<T: Real, const R: usize, const C: usize>(
    c: &nalgebra::SMatrix<f64, R, C>,
) -> nalgebra::SMatrix<T, R, C> {
    c.map(T::constant)
}

/// The matrix of `v ×`.
fn skew<T: Real>(v: &Vector3<T>) -> Matrix3<T> {
    let o = T::zero();
    Matrix3::new(o, -v.z, v.y, v.z, o, -v.x, -v.y, v.x, o)
}

/// `Rot(z, θ)` as a 3×3 matrix.
fn rot_z<T: Real>(theta: T) -> Matrix3<T> {
    let (s, c) = theta.sin_cos();
    let (o, l) = (T::zero(), T::one());
    Matrix3::new(c, -s, o, s, c, o, o, o, l)
}

// ---------------------------------------------------------------------------------------
// Family 1: link-frame recursion (RNEA, kinetic energy)
// ---------------------------------------------------------------------------------------

fn elementary_isometry(e: &Elementary) -> Isometry3<f64> {
    match e {
        Elementary::RotX(c) => Isometry3::rotation(Vector3::x() * c.value),
        Elementary::RotY(c) => Isometry3::rotation(Vector3::y() * c.value),
        Elementary::RotZ(c) => Isometry3::rotation(Vector3::z() * c.value),
        Elementary::TransX(c) => Isometry3::translation(c.value, 0.0, 0.0),
        Elementary::TransY(c) => Isometry3::translation(0.0, c.value, 0.0),
        Elementary::TransZ(c) => Isometry3::translation(0.0, 0.0, c.value),
    }
}

/// One frame relative to its antecedent: `R = ʲ⁻¹R_j`, `p = ʲ⁻¹P_j`, and its joint.
struct Link<T: Real> {
    rot: Matrix3<T>,
    pos: Vector3<T>,
    kind: JointKind,
    /// Index of the joint (moving frame), `None` for a fixed frame.
    joint: Option<usize>,
}

/// Placements of every frame relative to its antecedent at `q`: the fixed placement composed
/// as nalgebra isometries, then the joint's `Rot(z)` or `Trans(z)`.
fn local_links<T: Real>(robot: &Robot, q: &[T]) -> Vec<Link<T>> {
    let mut joint = 0;
    robot
        .frames
        .iter()
        .map(|frame| {
            let iso = frame
                .placement
                .iter()
                .fold(Isometry3::identity(), |acc, e| acc * elementary_isometry(e));
            let rot: Matrix3<T> = constant(&iso.rotation.to_rotation_matrix().into_inner());
            let pos: Vector3<T> = constant(&iso.translation.vector);
            let offset = T::constant(frame.offset.value);
            let (rot, pos, index) = match frame.kind {
                JointKind::Fixed => (rot, pos, None),
                JointKind::Revolute => (rot * rot_z(q[joint] + offset), pos, Some(joint)),
                JointKind::Prismatic => {
                    let along = rot.column(2) * (q[joint] + offset);
                    (rot, pos + along, Some(joint))
                }
            };
            if index.is_some() {
                joint += 1;
            }
            Link {
                rot,
                pos,
                kind: frame.kind,
                joint: index,
            }
        })
        .collect()
}

/// Recursive Newton–Euler: the joint forces/torques `Γ(q, q̇, q̈)`, gravity and rotor
/// inertias included.
pub fn rnea(robot: &Robot, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
    DVector::from_vec(rnea_generic(robot, q, qd, qdd))
}

/// [`rnea`] in any scalar (duals differentiate it).
pub fn rnea_generic<T: Real>(robot: &Robot, q: &[T], qd: &[T], qdd: &[T]) -> Vec<T> {
    let inertias = standard_inertials(robot);
    check_len(robot, "q", q);
    check_len(robot, "qd", qd);
    check_len(robot, "qdd", qdd);
    let links = local_links(robot, q);
    let z = Vector3::<T>::z();
    let two = T::constant(2.0);

    // Forward pass: ω, ω̇ and the origin's acceleration V̇ of each frame, in that frame.
    let mut w = Vector3::<T>::zeros();
    let mut wd = Vector3::<T>::zeros();
    let mut vd: Vector3<T> = -constant(&Vector3::from(robot.gravity));
    let mut wrenches = Vec::with_capacity(links.len());
    for link in &links {
        let rt = link.rot.transpose();
        let p = link.pos;
        vd = rt * (vd + wd.cross(&p) + w.cross(&w.cross(&p)));
        w = rt * w;
        wd = rt * wd;
        let Some(j) = link.joint else {
            wrenches.push((Vector3::zeros(), Vector3::zeros()));
            continue;
        };
        match link.kind {
            JointKind::Revolute => {
                wd += z * qdd[j] + w.cross(&(z * qd[j]));
                w += z * qd[j];
            }
            JointKind::Prismatic => vd += z * qdd[j] + w.cross(&(z * qd[j])) * two,
            JointKind::Fixed => unreachable!(),
        }
        // Newton–Euler about O_j (Khalil): F = M V̇ + ω̇×MS + ω×(ω×MS),
        // N = J ω̇ + ω×(J ω) + MS×V̇.
        let l = &inertias[j];
        let (jj, ms): (Matrix3<T>, Vector3<T>) = (constant(&tensor(l)), constant(&first_moment(l)));
        let f = vd * T::constant(l.m) + wd.cross(&ms) + w.cross(&w.cross(&ms));
        let n = jj * wd + w.cross(&(jj * w)) + ms.cross(&vd);
        wrenches.push((f, n));
    }

    // Backward pass: the wrench each frame's outer subtree exerts through its joint.
    let mut tau = vec![T::zero(); robot.dof()];
    let mut f_out = Vector3::<T>::zeros(); // from the outer subtree, in this frame, about O_j
    let mut n_out = Vector3::<T>::zeros();
    for (link, (f_own, n_own)) in links.iter().zip(&wrenches).rev() {
        let f = f_own + f_out;
        let n = n_own + n_out;
        if let Some(j) = link.joint {
            let along_axis = match link.kind {
                JointKind::Revolute => n.z,
                _ => f.z,
            };
            tau[j] = along_axis + qdd[j] * T::constant(inertias[j].ia);
        }
        f_out = link.rot * f;
        n_out = link.rot * n + link.pos.cross(&f_out);
    }
    tau
}

/// `H(q, q̇) = Γ(q, q̇, 0)`: Coriolis, centrifugal and gravity terms.
pub fn h_vector(robot: &Robot, q: &[f64], qd: &[f64]) -> DVector<f64> {
    rnea(robot, q, qd, &vec![0.0; robot.dof()])
}

/// Gravity torques `G(q) = Γ(q, 0, 0)`.
pub fn gravity_vector(robot: &Robot, q: &[f64]) -> DVector<f64> {
    let zero = vec![0.0; robot.dof()];
    rnea(robot, q, &zero, &zero)
}

/// Kinetic energy of links and rotors, from the link-frame velocity recursion.
pub fn kinetic_energy(robot: &Robot, q: &[f64], qd: &[f64]) -> f64 {
    let inertias = standard_inertials(robot);
    check_len(robot, "q", q);
    check_len(robot, "qd", qd);
    let z = Vector3::z();
    let mut w = Vector3::zeros();
    let mut v = Vector3::zeros();
    let mut energy = 0.0;
    for link in local_links(robot, q) {
        let rt = link.rot.transpose();
        v = rt * (v + w.cross(&link.pos));
        w = rt * w;
        let Some(j) = link.joint else { continue };
        match link.kind {
            JointKind::Revolute => w += qd[j] * z,
            _ => v += qd[j] * z,
        }
        let l = &inertias[j];
        let ms = first_moment(l);
        energy += 0.5 * l.m * v.norm_squared()
            + v.dot(&w.cross(&ms))
            + 0.5 * w.dot(&(tensor(l) * w))
            + 0.5 * l.ia * qd[j] * qd[j];
    }
    energy
}

// ---------------------------------------------------------------------------------------
// Family 2: base-frame quantities (CRBA, potential energy)
// ---------------------------------------------------------------------------------------

/// `Rot(axis, a)` as a 4×4 homogeneous matrix.
fn rotation_about<T: Real>(axis: usize, a: T) -> Matrix4<T> {
    let (s, c) = a.sin_cos();
    let (i, k) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut m = Matrix4::identity();
    m[(i, i)] = c;
    m[(i, k)] = -s;
    m[(k, i)] = s;
    m[(k, k)] = c;
    m
}

/// `Trans(axis, d)` as a 4×4 homogeneous matrix.
fn translation_along<T: Real>(axis: usize, d: T) -> Matrix4<T> {
    let mut m = Matrix4::identity();
    m[(axis, 3)] = d;
    m
}

fn homogeneous<T: Real>(e: &Elementary) -> Matrix4<T> {
    match e {
        Elementary::RotX(c) => rotation_about(0, T::constant(c.value)),
        Elementary::RotY(c) => rotation_about(1, T::constant(c.value)),
        Elementary::RotZ(c) => rotation_about(2, T::constant(c.value)),
        Elementary::TransX(c) => translation_along(0, T::constant(c.value)),
        Elementary::TransY(c) => translation_along(1, T::constant(c.value)),
        Elementary::TransZ(c) => translation_along(2, T::constant(c.value)),
    }
}

fn joint_homogeneous<T: Real>(frame: &Frame, q: T) -> Matrix4<T> {
    let value = q + T::constant(frame.offset.value);
    match frame.kind {
        JointKind::Revolute => rotation_about(2, value),
        JointKind::Prismatic => translation_along(2, value),
        JointKind::Fixed => Matrix4::identity(),
    }
}

/// Base-frame pose `⁰T_j` of each moving frame, in joint order.
fn joint_poses<T: Real>(robot: &Robot, q: &[T]) -> Vec<Matrix4<T>> {
    let mut t = Matrix4::identity();
    let mut poses = Vec::with_capacity(robot.dof());
    for frame in &robot.frames {
        for e in &frame.placement {
            t *= homogeneous::<T>(e);
        }
        if frame.kind != JointKind::Fixed {
            t *= joint_homogeneous(frame, q[poses.len()]);
            poses.push(t);
        }
    }
    poses
}

fn rotation_of<T: Real>(t: &Matrix4<T>) -> Matrix3<T> {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

fn origin_of<T: Real>(t: &Matrix4<T>) -> Vector3<T> {
    t.fixed_view::<3, 1>(0, 3).into_owned()
}

/// Spatial inertia of a link about the base origin, in base axes, for motion vectors
/// `[ω; v_O]`: `[[J_O, S(h)], [S(h)ᵀ, m 1]]` with `h` the first moment about the base origin.
fn spatial_inertia<T: Real>(l: &LinkInertia, pose: &Matrix4<T>) -> Matrix6<T> {
    let r = rotation_of(pose);
    let o = origin_of(pose);
    let m = T::constant(l.m);
    let h_p = r * constant(&first_moment(l)); // first moment about O_j, base axes
    let j_p = r * constant(&tensor(l)) * r.transpose();
    let (sh, so) = (skew(&h_p), skew(&o));
    // J about the base origin: ∫ −S(x + o)² dm with x = position relative to O_j.
    let j_o = j_p - sh * so - so * sh - so * so * m;
    let h = h_p + o * m;
    let mut inertia = Matrix6::zeros();
    inertia.fixed_view_mut::<3, 3>(0, 0).copy_from(&j_o);
    inertia.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&h));
    inertia
        .fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&skew(&h).transpose());
    inertia
        .fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * m));
    inertia
}

/// Composite-rigid-body algorithm: the joint-space inertia matrix `M(q)`, rotor inertias on
/// the diagonal. All spatial quantities are in base coordinates, so the composite inertia of
/// the subtree beyond joint i is a plain sum, and `M_ij = S_jᵀ I^c_i S_i` for j ≤ i.
pub fn crba(robot: &Robot, q: &[f64]) -> DMatrix<f64> {
    crba_generic(robot, q)
}

/// [`crba`] in any scalar (duals differentiate it).
pub fn crba_generic<T: Real>(robot: &Robot, q: &[T]) -> DMatrix<T> {
    let inertias = standard_inertials(robot);
    check_len(robot, "q", q);
    let n = robot.dof();
    let poses = joint_poses(robot, q);
    let axes: Vec<Vector6<T>> = robot
        .joints()
        .zip(&poses)
        .map(|(frame, pose)| {
            let a: Vector3<T> = pose.fixed_view::<3, 1>(0, 2).into_owned();
            let (top, bottom) = match frame.kind {
                JointKind::Revolute => (a, origin_of(pose).cross(&a)),
                _ => (Vector3::zeros(), a),
            };
            Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z)
        })
        .collect();

    let mut m = DMatrix::zeros(n, n);
    let mut composite = Matrix6::zeros();
    for i in (0..n).rev() {
        composite += spatial_inertia(&inertias[i], &poses[i]);
        let force = composite * axes[i];
        m[(i, i)] = axes[i].dot(&force) + T::constant(inertias[i].ia);
        for j in 0..i {
            m[(i, j)] = axes[j].dot(&force);
            m[(j, i)] = m[(i, j)];
        }
    }
    m
}

/// Potential energy of gravity, `U = −Σ g·(M_j ⁰P_j + ⁰R_j MS_j)`.
pub fn potential_energy(robot: &Robot, q: &[f64]) -> f64 {
    let inertias = standard_inertials(robot);
    check_len(robot, "q", q);
    let g = Vector3::from(robot.gravity);
    joint_poses(robot, q)
        .iter()
        .zip(inertias)
        .map(|(pose, l)| -g.dot(&(l.m * origin_of(pose) + rotation_of(pose) * first_moment(l))))
        .sum()
}

/// Joint friction of Eq. (1), `FV q̇ + FS sign(q̇) + OFF` per joint, from the robot file's
/// values, with `sign(0) = 0` (the convention dynsimp documents: no Coulomb torque at rest).
pub fn friction(robot: &Robot, qd: &[f64]) -> DVector<f64> {
    DVector::from_vec(friction_generic(robot, qd))
}

/// [`friction`] in any scalar: the derivative of `sign` is taken as 0, so `∂/∂q̇` is `FV`.
pub fn friction_generic<T: Real>(robot: &Robot, qd: &[T]) -> Vec<T> {
    check_len(robot, "qd", qd);
    robot
        .friction
        .iter()
        .zip(qd)
        .map(|(f, &v)| {
            let s = if v.value() == 0.0 {
                0.0
            } else {
                v.value().signum()
            };
            v * T::constant(f.viscous) + T::constant(f.coulomb * s + f.offset)
        })
        .collect()
}

/// The whole rigid-body-plus-friction torque `M q̈ + H + F_fr`.
pub fn torque(robot: &Robot, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
    DVector::from_vec(torque_generic(robot, q, qd, qdd))
}

/// [`torque`] in any scalar.
pub fn torque_generic<T: Real>(robot: &Robot, q: &[T], qd: &[T], qdd: &[T]) -> Vec<T> {
    let rigid = rnea_generic(robot, q, qd, qdd);
    let friction = friction_generic(robot, qd);
    rigid
        .into_iter()
        .zip(friction)
        .map(|(a, b)| a + b)
        .collect()
}

/// Forward dynamics `q̈ = M⁻¹ (Γ − H − F_fr)`: [`crba`]'s `M` solved, by Gaussian elimination,
/// against [`rnea`]'s `H` and the friction; `None` when a pivot is zero or not finite.
pub fn forward_dynamics(robot: &Robot, q: &[f64], qd: &[f64], tau: &[f64]) -> Option<DVector<f64>> {
    forward_dynamics_generic(robot, q, qd, tau).map(DVector::from_vec)
}

/// [`forward_dynamics`] in any scalar (duals differentiate it, the solve included).
pub fn forward_dynamics_generic<T: Real>(
    robot: &Robot,
    q: &[T],
    qd: &[T],
    tau: &[T],
) -> Option<Vec<T>> {
    check_len(robot, "tau", tau);
    let n = robot.dof();
    let bias = torque_generic(robot, q, qd, &vec![T::zero(); n]);
    let rhs: Vec<T> = tau.iter().zip(bias).map(|(&t, b)| t - b).collect();
    solve(crba_generic(robot, q), rhs)
}

/// `a x = b` by Gaussian elimination with partial pivoting (on the values).
fn solve<T: Real>(mut a: DMatrix<T>, mut b: Vec<T>) -> Option<Vec<T>> {
    let n = b.len();
    for k in 0..n {
        let p =
            (k..n).max_by(|&i, &j| a[(i, k)].value().abs().total_cmp(&a[(j, k)].value().abs()))?;
        let pivot = a[(p, k)];
        if pivot.value() == 0.0 || !pivot.value().is_finite() {
            return None;
        }
        a.swap_rows(k, p);
        b.swap(k, p);
        for i in k + 1..n {
            let factor = a[(i, k)] / pivot;
            for j in k..n {
                let subtract = factor * a[(k, j)];
                a[(i, j)] -= subtract;
            }
            let subtract = factor * b[k];
            b[i] -= subtract;
        }
    }
    for k in (0..n).rev() {
        let mut x = b[k];
        for j in k + 1..n {
            x -= a[(k, j)] * b[j];
        }
        b[k] = x / a[(k, k)];
    }
    Some(b)
}

// ---------------------------------------------------------------------------------------
// Derivatives, by forward-mode differentiation (dual numbers) of the functions above
// ---------------------------------------------------------------------------------------

/// The `n × n` Jacobian whose column `j` is the derivative part of `column(j)`, a function
/// evaluated with its input seeded along `e_j`.
pub fn jacobian_by_duals(n: usize, column: impl Fn(usize) -> Vec<Dual>) -> DMatrix<f64> {
    let mut jac = DMatrix::zeros(n, n);
    for j in 0..n {
        let col = column(j);
        assert_eq!(col.len(), n, "a square Jacobian is expected");
        for (i, d) in col.iter().enumerate() {
            jac[(i, j)] = d.eps;
        }
    }
    jac
}

/// `(∂Γ/∂q, ∂Γ/∂q̇)` of [`torque`], entry `(i, j)` = `∂Γ_i/∂x_j`; friction's `∂/∂q̇` is `FV`
/// (the derivative of `sign(q̇)` taken as 0).
pub fn torque_derivatives(
    robot: &Robot,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = robot.dof();
    let (q0, qd0, qdd0) = (constants(q), constants(qd), constants(qdd));
    let dq = jacobian_by_duals(n, |j| torque_generic(robot, &seeded(q, j), &qd0, &qdd0));
    let dqd = jacobian_by_duals(n, |j| torque_generic(robot, &q0, &seeded(qd, j), &qdd0));
    (dq, dqd)
}

/// `∂G/∂q`, entry `(i, j)` = `∂G_i/∂q_j`.
pub fn gravity_derivative(robot: &Robot, q: &[f64]) -> DMatrix<f64> {
    let zero = constants(&vec![0.0; robot.dof()]);
    jacobian_by_duals(robot.dof(), |j| {
        rnea_generic(robot, &seeded(q, j), &zero, &zero)
    })
}

/// `(∂q̈/∂q, ∂q̈/∂q̇, M⁻¹)` of [`forward_dynamics`] at torque `tau`: with `Γ` held fixed,
/// `∂q̈/∂x = −M⁻¹ ∂Γ/∂x` at the forward dynamics' `q̈`. `None` where the forward dynamics is.
pub fn forward_dynamics_derivatives(
    robot: &Robot,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Option<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    let qdd = forward_dynamics(robot, q, qd, tau)?;
    let m_inv = crba(robot, q).try_inverse()?;
    let (dq, dqd) = torque_derivatives(robot, q, qd, qdd.as_slice());
    Some((-&m_inv * dq, -&m_inv * dqd, m_inv))
}

/// The pose of the last frame of the chain (the tool frame) in the base frame, as a 4×4
/// homogeneous matrix: every frame's placement and joint composed.
pub fn tool_pose(robot: &Robot, q: &[f64]) -> Matrix4<f64> {
    check_len(robot, "q", q);
    let mut t = Matrix4::identity();
    let mut joint = 0;
    for frame in &robot.frames {
        for e in &frame.placement {
            t *= homogeneous::<f64>(e);
        }
        if frame.kind != JointKind::Fixed {
            t *= joint_homogeneous(frame, q[joint]);
            joint += 1;
        }
    }
    t
}

/// The tool frame's geometric Jacobian (6 × n, linear rows first, base frame) by five-point
/// central differences of [`tool_pose`] in each joint: the linear part is `∂p/∂q_j`, the
/// angular part the axial vector of `(∂R/∂q_j) Rᵀ`. It shares nothing with the joint-axis
/// construction (`z_j × (p − p_j)`) the generator uses; its error is of order 1e-12.
pub fn tool_jacobian(robot: &Robot, q: &[f64]) -> DMatrix<f64> {
    let n = robot.dof();
    let step = 1e-3;
    let r0 = rotation_of(&tool_pose(robot, q));
    let mut jac = DMatrix::zeros(6, n);
    for j in 0..n {
        let at = |t: f64| {
            let mut qt = q.to_vec();
            qt[j] += t;
            tool_pose(robot, &qt)
        };
        let (a, b, c, d) = (at(2.0 * step), at(step), at(-step), at(-2.0 * step));
        let dt = (-a + 8.0 * b - 8.0 * c + d) / (12.0 * step);
        let dp = origin_of(&dt);
        let s = rotation_of(&dt) * r0.transpose();
        let w = Vector3::new(
            s[(2, 1)] - s[(1, 2)],
            s[(0, 2)] - s[(2, 0)],
            s[(1, 0)] - s[(0, 1)],
        ) / 2.0;
        for a in 0..3 {
            jac[(a, j)] = dp[a];
            jac[(a + 3, j)] = w[a];
        }
    }
    jac
}

/// `max |a_i − b_i| / max(max |a_i|, max |b_i|)`, 0 when both are zero.
pub fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "length mismatch");
    let diff = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let scale = a.iter().chain(b).map(|x| x.abs()).fold(0.0, f64::max);
    if diff == 0.0 {
        0.0
    } else {
        diff / scale
    }
}
