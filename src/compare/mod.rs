//! Model versus measurement (thesis 5.2): residuals R_j (5.2.5) and the net error J (5.2.2 as
//! the spec reads it), on the measurement's own samples. Gaps stay out of the score: nothing is
//! interpolated into the measurement; the model (sampled every dt) is interpolated to the
//! measurement times ([`measurement`]).

mod measurement;

pub use measurement::{Measurement, Positions, measured_velocity};

use serde::{Deserialize, Serialize};

/// A compared variable (5.2): the upper body's horizontal position and velocity, and the
/// local normal force of the skate on the ice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variable {
    XB,
    YB,
    VxB,
    VyB,
    FN,
}

impl Variable {
    /// Every variable, in the order of [`PerVariable`] arrays and of [`Residuals`].
    pub const ALL: [Variable; 5] = [
        Variable::XB,
        Variable::YB,
        Variable::VxB,
        Variable::VyB,
        Variable::FN,
    ];

    /// `x_b`, `y_b`, `vx_b`, `vy_b`, `f_n`: the names in reports and Rerun paths.
    pub fn name(self) -> &'static str {
        match self {
            Variable::XB => "x_b",
            Variable::YB => "y_b",
            Variable::VxB => "vx_b",
            Variable::VyB => "vy_b",
            Variable::FN => "f_n",
        }
    }

    /// Place in [`PerVariable`] arrays.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Whether Table 23 relates R_j to the measured values' average magnitude (velocities
    /// and the force) rather than to the area they cover (positions: the straight's length
    /// for y, the strokes' width for x).
    pub fn percent_of_mean(self) -> bool {
        matches!(self, Variable::VxB | Variable::VyB | Variable::FN)
    }
}

/// One value per compared variable, in the order of [`Variable::ALL`].
pub type PerVariable<T> = [T; 5];

/// One value per compared variable.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Residuals {
    pub x_b: f64,
    pub y_b: f64,
    pub vx_b: f64,
    pub vy_b: f64,
    pub f_n: f64,
}

impl Residuals {
    fn from_array(a: PerVariable<f64>) -> Self {
        let [x_b, y_b, vx_b, vy_b, f_n] = a;
        Self {
            x_b,
            y_b,
            vx_b,
            vy_b,
            f_n,
        }
    }

    pub fn to_array(self) -> PerVariable<f64> {
        [self.x_b, self.y_b, self.vx_b, self.vy_b, self.f_n]
    }
}

/// Pairs of (model, measured) values per variable.
#[derive(Clone, Debug, Default)]
pub struct Pairs {
    pub values: PerVariable<Vec<(f64, f64)>>,
}
/// The outcome of a comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Mean absolute differences R_j [m, m/s, N].
    pub residuals: Residuals,
    /// R_j as a percentage of what was measured, as in Table 23: of the area covered for the
    /// positions (the measured range: the strokes' width for x_B, the distance covered for
    /// y_B), of the mean magnitude for the velocities and the force.
    pub percent: Residuals,
    /// Samples compared per variable.
    pub samples: PerVariable<usize>,
    /// Net error J [-] (5.2.2, unit weights).
    pub j: f64,
    /// Precision-weighted error: the mean over variables of `mean(((ŷ - y)/σ_j)²)`, σ_j the
    /// measurement noise of variable j; J with weights `w_j = ȳ_j²/σ_j²` up to a constant
    /// factor. About 1 for a model that explains the data to their noise.
    pub chi2: f64,
}

/// Weights w_j of the variables in J.
pub const WEIGHTS: PerVariable<f64> = [1.0; 5];

impl Pairs {
    /// The pairs of `variable`.
    pub fn of(&self, variable: Variable) -> &[(f64, f64)] {
        &self.values[variable.index()]
    }

    /// R_j, the percentages, J and (given the noise levels `sigma`) the precision-weighted
    /// error; variables without samples drop out.
    pub fn score(&self, weights: &PerVariable<f64>, sigma: &PerVariable<f64>) -> Comparison {
        let mut residuals = [0.0; 5];
        let mut percent = [0.0; 5];
        let mut samples = [0; 5];
        for variable in Variable::ALL {
            let j = variable.index();
            let v = &self.values[j];
            samples[j] = v.len();
            if v.is_empty() {
                continue;
            }
            let n = v.len() as f64;
            residuals[j] = v.iter().map(|(m, y)| (m - y).abs()).sum::<f64>() / n;
            let lo = v.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let hi = v.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            let scale = if variable.percent_of_mean() {
                v.iter().map(|p| p.1.abs()).sum::<f64>() / n
            } else {
                hi - lo
            };
            percent[j] = if scale.abs() > 0.0 {
                100.0 * residuals[j] / scale.abs()
            } else {
                0.0
            };
        }
        let sum_of_squares = |scales: PerVariable<f64>| -> f64 {
            (0..5)
                .map(|j| {
                    let s = scales[j];
                    self.values[j]
                        .iter()
                        .map(|(m, y)| (s * (m - y)).powi(2))
                        .sum::<f64>()
                })
                .sum()
        };
        Comparison {
            residuals: Residuals::from_array(residuals),
            percent: Residuals::from_array(percent),
            samples,
            j: sum_of_squares(self.residual_scales(weights, sigma, false)),
            chi2: sum_of_squares(self.residual_scales(weights, sigma, true)),
        }
    }

    /// Factors `s_j` that turn these pairs' differences into least-squares residuals:
    /// `Σ_j Σ_i (s_j (ŷ_ij - y_ij))²` is J (`precision` false: each variable scaled by its
    /// RMS, weighted by `weights`) or the precision-weighted error (`precision` true: the mean
    /// over variables of `mean(((ŷ - y)/σ_j)²)`); variables without samples, or without RMS or
    /// σ, drop out.
    pub fn residual_scales(
        &self,
        weights: &PerVariable<f64>,
        sigma: &PerVariable<f64>,
        precision: bool,
    ) -> PerVariable<f64> {
        let count = |j: usize| self.values[j].len() as f64;
        let rms = |j: usize| {
            (self.values[j].iter().map(|(_, y)| y * y).sum::<f64>() / count(j).max(1.0)).sqrt()
        };
        let used: Vec<usize> = (0..5)
            .filter(|&j| {
                count(j) > 0.0
                    && if precision {
                        sigma[j] > 0.0
                    } else {
                        rms(j) > 0.0
                    }
            })
            .collect();
        let total_weight: f64 = used.iter().map(|&j| weights[j]).sum();
        let mut scales = [0.0; 5];
        for &j in &used {
            scales[j] = if precision {
                1.0 / (sigma[j] * (used.len() as f64 * count(j)).sqrt())
            } else {
                (weights[j] / (total_weight * count(j))).sqrt() / rms(j)
            };
        }
        scales
    }
}
