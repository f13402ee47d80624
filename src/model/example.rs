//! A realistic steady straight, built by the recipe of the spec ("A realistic stroke"):
//! constant outward blade heading, `u = 0`, `w` lowest at the stroke change and a late push
//! in `v`. This is how `assets/steady-straight.json` was made (`skater example-plan`).

use super::plan::{FORMAT, Initial, Params, Side, Stroke, StrokePlan};
use super::series::{HARMONICS, Series};
use std::f64::consts::PI;

/// The knobs of the recipe.
#[derive(Clone, Copy, Debug)]
pub struct SteadyStraight {
    pub strokes: usize,
    /// Stroke duration T [s].
    pub duration: f64,
    /// Start speed along the first blade [m/s].
    pub speed: f64,
    pub params: Params,
    /// Blade heading θ, constant over each stroke [rad].
    pub theta: f64,
    /// Mean height of B, z_ave [m].
    pub z_ave: f64,
    /// Upper-body amplitude as a fraction of z_ave.
    pub amplitude: f64,
    /// Lateral offset v at the stroke start [m].
    pub v_start: f64,
    /// Integration step [s].
    pub dt: f64,
}

impl Default for SteadyStraight {
    /// Six 1.4 s strokes at 8.7 m/s for 77 kg, thesis constants.
    fn default() -> Self {
        Self {
            strokes: 6,
            duration: 1.4,
            speed: 8.7,
            params: Params::default(),
            theta: 0.16,
            z_ave: 1.1,
            amplitude: 0.07,
            v_start: 0.15,
            dt: 0.01,
        }
    }
}

impl SteadyStraight {
    /// The stroke plan, starting on the left skate at the origin.
    pub fn plan(&self) -> StrokePlan {
        let t = self.duration;
        // w(τ) = z_ave - a z_ave cos(2πτ/T).
        let mut w = Series::constant(self.z_ave);
        w.b[0] = -self.amplitude * self.z_ave;
        // v̇(τ) = K ((1 - cos φ)/2)^4, φ = πτ/T, expands to
        // K (35/128 - 7/16 cos φ + 7/32 cos 2φ - 1/16 cos 3φ + 1/128 cos 4φ);
        // K = 2 v_y sin θ with v_y the forward start speed; with period 2T the k-th harmonic is cos kφ, integrating to a_k = K d_k T / (π k).
        let k_push = 2.0 * self.speed * self.theta.cos() * self.theta.sin();
        let d = [-7.0 / 16.0, 7.0 / 32.0, -1.0 / 16.0, 1.0 / 128.0, 0.0];
        let mut a = [0.0; HARMONICS];
        for (k, (ak, dk)) in a.iter_mut().zip(d).enumerate() {
            *ak = k_push * dk * t / (PI * (k + 1) as f64);
        }
        let v = Series {
            c0: self.v_start,
            c1: 35.0 * k_push / 128.0,
            a,
            b: [0.0; HARMONICS],
            period: Some(2.0 * t),
        };
        let strokes = (0..self.strokes)
            .map(|i| Stroke {
                side: if i % 2 == 0 { Side::Left } else { Side::Right },
                t0: i as f64 * t,
                duration: t,
                u: Series::constant(0.0),
                v: v.clone(),
                w: w.clone(),
                theta: Series::constant(self.theta),
            })
            .collect();
        // Along the first (left) blade: h = (-sin θ, cos θ).
        let (sin, cos) = self.theta.sin_cos();
        StrokePlan {
            format: FORMAT.to_owned(),
            params: self.params,
            initial: Initial {
                x: 0.0,
                y: 0.0,
                vx: -self.speed * sin,
                vy: self.speed * cos,
            },
            dt: self.dt,
            double_stance: None,
            strokes,
        }
    }
}
