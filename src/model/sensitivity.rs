//! Forward sensitivities: the derivatives of a run's body state and normal force with respect
//! to the constants α, k1, μ and the initial state, integrated alongside the RK4 (the tangent
//! of each stage, so that they are the exact derivatives of the discrete run, not of the
//! continuous ODE). A fit's Jacobian then costs one run instead of one per parameter.
//!
//! The linearisation of the equations of motion at one instant (spec "Equations of motion",
//! `a_B = (F_B + F_S - λ_lat n_out - M_S r̈) / m` with `λ_lat` from (1.6.4) reduced) in the
//! body velocity `v_B` and in the constants, through `M_S = α m/2`, `M_B = (1 - α/2) m`,
//! the drag factors `(1 - α/2) k1`, `(α/2) k1` and the ice friction `μ m g` (2.6).

use super::dynamics::{Blade, Mechanics};
use super::simulate::Sample;
use glam::{DMat2, DVec2};
use std::ops::{Add, Mul};

/// The number of directions a run is differentiated in (see [`Direction`]).
pub const DIRECTIONS: usize = 7;

/// What a run is differentiated with respect to, in the order of the tangents' columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// Mass distribution α.
    Alpha,
    /// Air friction k1.
    K1,
    /// Ice friction μ.
    Mu,
    /// The initial body position x_B, y_B and velocity vx_B, vy_B (before its projection onto
    /// the first skate's constraint).
    X0,
    /// See `X0`.
    Y0,
    /// See `X0`.
    Vx0,
    /// See `X0`.
    Vy0,
}

impl Direction {
    /// The column of this direction.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One horizontal vector per direction: the derivative of a position or velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Columns(pub [DVec2; DIRECTIONS]);

impl Columns {
    pub const ZERO: Self = Self([DVec2::ZERO; DIRECTIONS]);

    /// The columns with each vector's component along the unit vector `n` removed: the linear
    /// part of the velocity projection `v - (n·(v + ṙ)) n` (1.7.2).
    pub fn projected(self, n: DVec2) -> Self {
        Self(self.0.map(|c| c - n.dot(c) * n))
    }
}

impl Add for Columns {
    type Output = Self;
    fn add(self, other: Self) -> Self {
        let mut out = self;
        for (a, b) in out.0.iter_mut().zip(other.0) {
            *a += b;
        }
        out
    }
}

impl Mul<f64> for Columns {
    type Output = Self;
    fn mul(self, k: f64) -> Self {
        Self(self.0.map(|c| c * k))
    }
}

/// The derivatives of the state (`p_B`, `v_B`) in every direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateTangent {
    pub p: Columns,
    pub v: Columns,
}

impl StateTangent {
    /// At the start: the initial position's own directions, and the initial velocity's after
    /// its projection onto `blade`'s constraint.
    pub fn initial(blade: &Blade) -> Self {
        let (mut p, mut v) = (Columns::ZERO, Columns::ZERO);
        p.0[Direction::X0.index()] = DVec2::X;
        p.0[Direction::Y0.index()] = DVec2::Y;
        v.0[Direction::Vx0.index()] = DVec2::X;
        v.0[Direction::Vy0.index()] = DVec2::Y;
        Self {
            p,
            v: v.projected(blade.n_out),
        }
    }
}

/// The derivatives of one output sample's compared quantities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleTangent {
    /// Of (x_B, y_B).
    pub position: Columns,
    /// Of (vx_B, vy_B).
    pub velocity: Columns,
    /// Of the local normal force f_n.
    pub f_n: [f64; DIRECTIONS],
}

impl SampleTangent {
    /// The tangent of `sample` (evaluated under `blade` with body velocity `v_b`) from the
    /// state's: `f_n = sqrt(λ_lat² + λ_n²)`, `λ_n = M_B (ẅ + g) + M_S g`.
    pub fn new(
        mech: &Mechanics,
        blade: &Blade,
        v_b: DVec2,
        sample: &Sample,
        state: &StateTangent,
    ) -> Self {
        let lin = Linearised::new(mech, blade, v_b);
        let mut f_n = [0.0; DIRECTIONS];
        if sample.f_n > 0.0 {
            let lambda_n_c = lin
                .constants
                .map(|d| (blade.leg.w.accel + mech.g) * d.m_body + mech.g * d.m_skate);
            for (j, out) in f_n.iter_mut().enumerate() {
                let mut d_lat = lin.lambda_v.dot(state.v.0[j]);
                let mut d_n = 0.0;
                if j < 3 {
                    d_lat += lin.lambda_c[j];
                    d_n = lambda_n_c[j];
                }
                *out = (sample.lambda_lat * d_lat + sample.lambda_n * d_n) / sample.f_n;
            }
        }
        Self {
            position: state.p,
            velocity: state.v,
            f_n,
        }
    }
}

/// The derivatives of the mechanics' fields with respect to one of α, k1, μ.
#[derive(Clone, Copy, Debug)]
struct FieldPartials {
    m_body: f64,
    m_skate: f64,
    drag_body: f64,
    drag_skate: f64,
    ice_friction: f64,
}

/// The equations of motion linearised at one instant.
#[derive(Clone, Copy, Debug)]
pub struct Linearised {
    /// `∂a_B/∂v_B`.
    a_v: DMat2,
    /// `∂a_B/∂c` for c = α, k1, μ.
    a_c: [DVec2; 3],
    /// `∂λ_lat/∂v_B` (as a row).
    lambda_v: DVec2,
    /// `∂λ_lat/∂c`.
    lambda_c: [f64; 3],
    /// The fields' derivatives for c = α, k1, μ.
    constants: [FieldPartials; 3],
}

/// `a bᵀ`.
fn outer(a: DVec2, b: DVec2) -> DMat2 {
    DMat2::from_cols(a * b.x, a * b.y)
}

impl Linearised {
    /// With `F_B = -d_B |v_B| v_B`, `F_S = -(d_S a² + μ m g) sgn(a) h` (a = v_S·h, the skate's
    /// speed along its blade), `λ_lat = m (n·r̈ + v_S·ṅ) + n·F_B - M_S n·r̈`.
    pub fn new(mech: &Mechanics, blade: &Blade, v_b: DVec2) -> Self {
        let (m, n, h) = (mech.m, blade.n_out, blade.h);
        let r_ddot = blade.r_ddot.truncate();
        let speed = v_b.length();
        let along = blade.skate_velocity(v_b).dot(h);
        let body_drag_v = if speed > 0.0 {
            (DMat2::IDENTITY * speed + outer(v_b, v_b) * (1.0 / speed)) * -mech.drag_body
        } else {
            DMat2::ZERO
        };
        let skate_drag_v = outer(h, h) * (-2.0 * mech.drag_skate * along.abs());
        let lambda_v = blade.n_out_dot() * m + body_drag_v.transpose() * n;
        let a_v = (body_drag_v + skate_drag_v - outer(n, lambda_v)) * (1.0 / m);
        // Per unit of each field.
        let body_drag_per = -speed * v_b;
        let lambda_per_drag_body = n.dot(body_drag_per);
        let lambda_per_m_skate = -n.dot(r_ddot);
        let a_per_drag_body = (body_drag_per - lambda_per_drag_body * n) / m;
        let a_per_drag_skate = -along * along.abs() * h / m;
        let a_per_ice = if along == 0.0 {
            DVec2::ZERO
        } else {
            -along.signum() * h / m
        };
        let a_per_m_skate = (-lambda_per_m_skate * n - r_ddot) / m;
        let constants = field_partials(mech);
        let a_c = constants.map(|d| {
            a_per_drag_body * d.drag_body
                + a_per_drag_skate * d.drag_skate
                + a_per_ice * d.ice_friction
                + a_per_m_skate * d.m_skate
        });
        let lambda_c =
            constants.map(|d| lambda_per_drag_body * d.drag_body + lambda_per_m_skate * d.m_skate);
        Self {
            a_v,
            a_c,
            lambda_v,
            lambda_c,
            constants,
        }
    }

    /// The acceleration's tangent for the velocity's `v`: `∂a/∂v V + ∂a/∂c`.
    pub fn acceleration_tangent(&self, v: &Columns) -> Columns {
        let mut out = Columns(v.0.map(|c| self.a_v * c));
        for (a, c) in out.0.iter_mut().zip(self.a_c) {
            *a += c;
        }
        out
    }
}

/// `∂(M_B, M_S, d_B, d_S, μ m g)/∂c` for c = α, k1, μ (2.6): `M_S = α m/2`,
/// `d_B = (1 - α/2) k1`, `d_S = (α/2) k1`.
fn field_partials(mech: &Mechanics) -> [FieldPartials; 3] {
    let k1 = mech.drag_body + mech.drag_skate;
    let half_alpha = mech.m_skate / mech.m;
    [
        FieldPartials {
            m_body: -0.5 * mech.m,
            m_skate: 0.5 * mech.m,
            drag_body: -0.5 * k1,
            drag_skate: 0.5 * k1,
            ice_friction: 0.0,
        },
        FieldPartials {
            m_body: 0.0,
            m_skate: 0.0,
            drag_body: 1.0 - half_alpha,
            drag_skate: half_alpha,
            ice_friction: 0.0,
        },
        FieldPartials {
            m_body: 0.0,
            m_skate: 0.0,
            drag_body: 0.0,
            drag_skate: 0.0,
            ice_friction: mech.m * mech.g,
        },
    ]
}

#[cfg(test)]
mod tests {
    use crate::model::example::SteadyStraight;
    use crate::model::plan::{Initial, Params};
    use crate::model::{Run, Schedule};

    /// The run with direction `j` moved by `d`.
    fn moved(schedule: &Schedule, params: Params, initial: Initial, j: usize, d: f64) -> Run {
        let (mut params, mut initial) = (params, initial);
        match j {
            0 => params.alpha += d,
            1 => params.k1 += d,
            2 => params.mu += d,
            3 => initial.x += d,
            4 => initial.y += d,
            5 => initial.vx += d,
            _ => initial.vy += d,
        }
        schedule.run(&params, &initial).unwrap()
    }

    #[test]
    fn tangents_are_the_derivatives_of_the_run() {
        let plan = SteadyStraight::default().plan();
        let params = Params {
            alpha: 0.12,
            ..plan.params
        };
        let schedule = Schedule::new(&plan).unwrap();
        let (run, tangents) = schedule.run_with_tangents(&params, &plan.initial).unwrap();
        let plain = schedule.run(&params, &plan.initial).unwrap();
        assert_eq!(tangents.len(), run.samples.len());
        for (a, b) in run.samples.iter().zip(&plain.samples) {
            assert_eq!(
                (a.x_b, a.vy_b, a.f_n),
                (b.x_b, b.vy_b, b.f_n),
                "bit for bit"
            );
        }
        let steps = [1e-6, 1e-5, 1e-7, 1e-5, 1e-5, 1e-5, 1e-5];
        for (j, step) in steps.into_iter().enumerate() {
            let up = moved(&schedule, params, plan.initial, j, step);
            let down = moved(&schedule, params, plan.initial, j, -step);
            let mut worst = [0.0f64; 5];
            let mut scale = [1e-9f64; 5];
            for (i, t) in tangents.iter().enumerate() {
                let (a, b) = (&up.samples[i], &down.samples[i]);
                let numeric = [
                    (a.x_b - b.x_b) / (2.0 * step),
                    (a.y_b - b.y_b) / (2.0 * step),
                    (a.vx_b - b.vx_b) / (2.0 * step),
                    (a.vy_b - b.vy_b) / (2.0 * step),
                    (a.f_n - b.f_n) / (2.0 * step),
                ];
                let exact = [
                    t.position.0[j].x,
                    t.position.0[j].y,
                    t.velocity.0[j].x,
                    t.velocity.0[j].y,
                    t.f_n[j],
                ];
                for q in 0..5 {
                    worst[q] = worst[q].max((numeric[q] - exact[q]).abs());
                    scale[q] = scale[q].max(numeric[q].abs());
                }
            }
            for q in 0..5 {
                assert!(
                    worst[q] <= 1e-5 * scale[q] + 1e-9,
                    "direction {j}, quantity {q}: off by {} of {}",
                    worst[q],
                    scale[q]
                );
            }
        }
    }
}
