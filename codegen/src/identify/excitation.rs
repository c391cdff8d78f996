//! Exciting trajectories: a periodic Fourier motion inside the box whose stacked regressor
//! is as well conditioned as a simple optimiser can make it, for users to run on their robot
//! before identification.
//!
//! **Criterion.** The condition number (2-norm, largest over smallest singular value) of the
//! regressor stacked over `points` states spread evenly over one period, after scaling each
//! column to unit norm. The scaling makes the number independent of the parameters' units (a
//! mass in kg and an inertia in kg·m² would otherwise weigh differently), which is what the
//! least-squares estimate's sensitivity depends on once each column is measured in its own
//! unit.
//!
//! **Optimiser.** A (1+1) evolution strategy with the one-fifth success rule (Rechenberg): the
//! current motion's amplitudes are multiplied by `exp(σ n)` and its phases shifted by `π σ n`
//! (`n` standard normal, one draw per coefficient), the motion is scaled back into the box
//! (each joint by the largest factor that keeps position, velocity and acceleration inside, as
//! [`FourierMotion::fit_into`] does), and the candidate replaces the current motion when its
//! condition number is lower. `σ` grows by 1.5 after a success and shrinks by `1.5^(−1/4)`
//! after a failure, so that about one candidate in five succeeds. It starts from the seeded
//! motion of [`FourierMotion::inside`]; the same seed gives the same result. It finds a good
//! local optimum, not the global one; every motion it returns stays inside the box.

use std::path::Path;

use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

use crate::emit::regressor::Regressor;
use crate::error::Error;
use crate::robot::StateBox;
use crate::trajectory::{FourierMotion, Synthesis};

/// How long to optimise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExcitationOptions {
    /// Candidates evaluated (each one regressor stack and one SVD).
    pub evaluations: usize,
    /// States per period the criterion stacks.
    pub points: usize,
}

impl Default for ExcitationOptions {
    /// 1000 candidates, 150 states per period (a few seconds for six axes).
    fn default() -> Self {
        ExcitationOptions {
            evaluations: 1000,
            points: 150,
        }
    }
}

/// The optimised motion and what the optimisation achieved.
#[derive(Debug, Clone)]
pub struct Excitation {
    /// The motion, inside the box.
    pub motion: FourierMotion,
    /// Its criterion (the column-scaled condition number; see the module's doc).
    pub condition_number: f64,
    /// The criterion of the seeded starting motion.
    pub initial_condition_number: f64,
    /// Candidates evaluated.
    pub evaluations: usize,
}

/// The column-scaled condition number of `regressor` stacked over `points` states of one
/// period of `motion` (infinite when a column vanishes or the stack is rank-deficient).
pub fn condition_number(regressor: &Regressor, motion: &FourierMotion, points: usize) -> f64 {
    let (n, nb) = (regressor.dof(), regressor.columns.names.len());
    let points = points.max(1);
    let period = 2.0 * std::f64::consts::PI / motion.omega;
    let mut stack = DMatrix::<f64>::zeros(points * n, nb);
    let mut rows = vec![0.0; n * nb];
    for s in 0..points {
        let (q, qd, qdd) = motion.state(period * s as f64 / points as f64);
        regressor.eval_into(&q, &qd, &qdd, &mut rows);
        for i in 0..n {
            for c in 0..nb {
                stack[(s * n + i, c)] = rows[i * nb + c];
            }
        }
    }
    for mut col in stack.column_iter_mut() {
        let norm = col.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return f64::INFINITY;
        }
        col /= norm;
    }
    let sv = stack.singular_values();
    let (lo, hi) = (sv.min(), sv.max());
    if lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    }
}

/// An exciting motion inside `state_box` (see the module's doc). `spec` gives the harmonics,
/// the base period and the seed of the starting motion; `source` and `label` name the box in
/// errors.
pub fn exciting_motion(
    regressor: &Regressor,
    state_box: &StateBox,
    spec: &Synthesis,
    source: &Path,
    label: &str,
    options: &ExcitationOptions,
) -> Result<Excitation, Error> {
    if options.evaluations == 0 || options.evaluations > 1_000_000 {
        return Err(Error::Option {
            option: "--evaluations".into(),
            reason: format!("{} is not between 1 and 1000000", options.evaluations),
        });
    }
    let columns = regressor.columns.names.len();
    if options.points == 0 || options.points.saturating_mul(regressor.dof()) < columns {
        return Err(Error::Option {
            option: "--points".into(),
            reason: format!(
                "{} states of {} joints give fewer equations than the {columns} parameters",
                options.points,
                regressor.dof()
            ),
        });
    }
    let mut best = FourierMotion::inside(state_box, spec, source, label)?;
    let mut best_cond = condition_number(regressor, &best, options.points);
    let initial = best_cond;
    let mut rng = StdRng::seed_from_u64(spec.seed);
    let mut sigma: f64 = 0.3;
    for _ in 1..options.evaluations {
        let mut candidate = best.clone();
        for series in &mut candidate.joints {
            for (a, ph) in series.amplitude.iter_mut().zip(&mut series.phase) {
                let (na, np): (f64, f64) = (
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                );
                *a *= (sigma * na).exp();
                *ph += std::f64::consts::PI * sigma * np;
            }
        }
        candidate.fit_into(state_box);
        let cond = condition_number(regressor, &candidate, options.points);
        if cond < best_cond {
            best = candidate;
            best_cond = cond;
            sigma = (sigma * 1.5).min(2.0);
        } else {
            sigma = (sigma * 1.5f64.powf(-0.25)).max(1e-4);
        }
    }
    Ok(Excitation {
        motion: best,
        condition_number: best_cond,
        initial_condition_number: initial,
        evaluations: options.evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The optimiser lowers the criterion well below the seeded start's, and the motion it
    /// returns stays inside the box at every sample.
    #[test]
    fn optimised_motion_is_better_conditioned_and_inside_the_box() {
        let path = Path::new("../robots/puma560.toml");
        let (robot, base) = crate::pipeline::load_base_model(path).expect("robot");
        let regressor = Regressor::new(&robot, &base);
        let spec = Synthesis::default();
        let options = ExcitationOptions {
            evaluations: 80,
            points: 60,
        };
        let b = &robot.workspace;
        let e = exciting_motion(&regressor, b, &spec, path, "workspace", &options).expect("runs");
        assert!(
            e.condition_number < 0.7 * e.initial_condition_number,
            "{} from {}",
            e.condition_number,
            e.initial_condition_number
        );
        // the criterion reported is the motion's
        let again = condition_number(&regressor, &e.motion, options.points);
        assert_eq!(again, e.condition_number);
        let traj = e.motion.sample(0.01, 10.0).expect("samples");
        assert!(traj.inclusion(b).all_inside(), "{:?}", traj.inclusion(b));
    }

    #[test]
    fn too_few_states_for_the_parameters_is_an_option_error() {
        let path = Path::new("../robots/puma560.toml");
        let (robot, base) = crate::pipeline::load_base_model(path).expect("robot");
        let regressor = Regressor::new(&robot, &base);
        let options = ExcitationOptions {
            evaluations: 10,
            points: 2,
        };
        let spec = Synthesis::default();
        let err = exciting_motion(
            &regressor,
            &robot.workspace,
            &spec,
            path,
            "workspace",
            &options,
        )
        .expect_err("12 equations for more parameters");
        assert!(err.to_string().contains("--points"), "{err}");
    }
}
