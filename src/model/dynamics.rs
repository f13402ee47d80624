//! Kinematics of the leg extension and the closed-form equations of motion at one instant
//! (spec "Inputs", "Constraints (2.5)", "Forces (2.6, 1.5.13, 1.5.18)" and
//! "Equations of motion", the reduced form of (1.6.4)).

use super::plan::{LegExtension, Params, Side};
use glam::{DVec2, DVec3};

/// The horizontal frame of a blade (spec "Inputs"): the heading `h` along the blade and the
/// outward lateral unit vector `n_out`. With `s = +1` for R and `-1` for L,
/// `h = (s sin θ, cos θ)` and `n_out = (s cos θ, -sin θ)`, so `dh/dθ = n_out` and
/// `dn_out/dθ = -h`; θ is positive outward for both skates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BladeFrame {
    /// Unit heading along the blade (horizontal).
    pub h: DVec2,
    /// Outward lateral unit vector (horizontal).
    pub n_out: DVec2,
}

impl BladeFrame {
    /// The frame of `side`'s blade at heading `theta` [rad].
    pub fn new(side: Side, theta: f64) -> Self {
        let s = match side {
            Side::Left => -1.0,
            Side::Right => 1.0,
        };
        let (sin, cos) = theta.sin_cos();
        Self {
            h: DVec2::new(s * sin, cos),
            n_out: DVec2::new(s * cos, -sin),
        }
    }
}

/// Geometry of the active skate relative to B at one instant: blade frame, the relative
/// position `r = -u h + v n_out - w ẑ` ((1.4.5) corrected) and its time derivatives.
#[derive(Clone, Copy, Debug)]
pub struct Blade {
    pub side: Side,
    pub leg: LegExtension,
    /// Unit heading along the blade (horizontal).
    pub h: DVec2,
    /// Outward lateral unit vector (horizontal).
    pub n_out: DVec2,
    pub r: DVec3,
    pub r_dot: DVec3,
    pub r_ddot: DVec3,
}

impl Blade {
    /// Blade frame ([`BladeFrame`]) and relative motion for `side` with leg extension `leg`:
    /// since `dh/dθ = n_out` and `dn_out/dθ = -h`,
    /// `ṙ = -(u̇ + vθ̇) h + (v̇ - uθ̇) n_out - ẇ ẑ` and `r̈` likewise.
    pub fn new(side: Side, leg: LegExtension) -> Self {
        let BladeFrame { h, n_out } = BladeFrame::new(side, leg.theta.value);
        let (u, v, w, th) = (leg.u, leg.v, leg.w, leg.theta);
        // ṙ = -A h + B n_out with A = u̇ + v θ̇, B = v̇ - u θ̇.
        let a = u.rate + v.value * th.rate;
        let b = v.rate - u.value * th.rate;
        let a_dot = u.accel + v.rate * th.rate + v.value * th.accel;
        let b_dot = v.accel - u.rate * th.rate - u.value * th.accel;
        let r = -u.value * h + v.value * n_out;
        let r_dot = -a * h + b * n_out;
        let r_ddot = -(a_dot + b * th.rate) * h + (b_dot - a * th.rate) * n_out;
        Self {
            side,
            leg,
            h,
            n_out,
            r: r.extend(-w.value),
            r_dot: r_dot.extend(-w.rate),
            r_ddot: r_ddot.extend(-w.accel),
        }
    }

    /// Time derivative of `n_out`: `-θ̇ h`.
    pub fn n_out_dot(&self) -> DVec2 {
        -self.leg.theta.rate * self.h
    }

    /// Skate velocity `v_S = v_B + ṙ` (horizontal) for body velocity `v_b`.
    pub fn skate_velocity(&self, v_b: DVec2) -> DVec2 {
        v_b + self.r_dot.truncate()
    }

    /// Coordinate projection onto the no-lateral-slip constraint (spec "Integration"):
    /// `v_B - (n_out·(v_B + ṙ)) n_out`, exact in one Gauss–Newton step (1.7.2).
    pub fn project(&self, v_b: DVec2) -> DVec2 {
        v_b - self.n_out.dot(self.skate_velocity(v_b)) * self.n_out
    }

    /// `∂r/∂q` for q = (u, v, w, θ), for the generalized leg forces of (5.5.3).
    pub fn partials(&self) -> [DVec3; 4] {
        let (u, v) = (self.leg.u.value, self.leg.v.value);
        [
            (-self.h).extend(0.0),
            self.n_out.extend(0.0),
            DVec3::NEG_Z,
            (-u * self.n_out - v * self.h).extend(0.0),
        ]
    }
}

/// Masses and friction constants as the equations use them.
#[derive(Clone, Copy, Debug)]
pub struct Mechanics {
    /// Total mass m.
    pub m: f64,
    /// Moving body mass `M_B = (1 - α/2) m` (B with the swing skate lumped in).
    pub m_body: f64,
    /// Active skate mass `M_S = α m / 2`.
    pub m_skate: f64,
    /// Air drag factor on B, `(1 - α/2) k1`.
    pub drag_body: f64,
    /// Air drag factor on the active skate, `(α/2) k1`.
    pub drag_skate: f64,
    /// Ice friction magnitude `μ m g`.
    pub ice_friction: f64,
    pub g: f64,
}

impl Mechanics {
    pub fn new(p: &Params) -> Self {
        let half_alpha = p.alpha / 2.0;
        Self {
            m: p.mass,
            m_body: (1.0 - half_alpha) * p.mass,
            m_skate: half_alpha * p.mass,
            drag_body: (1.0 - half_alpha) * p.k1,
            drag_skate: half_alpha * p.k1,
            ice_friction: p.mu * p.mass * p.g,
            g: p.g,
        }
    }

    /// Solves the equations of motion at one instant for body velocity `v_b`.
    pub fn solve(&self, blade: &Blade, v_b: DVec2) -> Forces {
        self.solve_with(blade, None, v_b).0
    }

    /// [`Mechanics::solve`] with a secondary skate on the ice (double stance,
    /// `docs/model-double-stance.md`): its ice force `F2` on B joins the air drag in the
    /// momentum and `λ_lat` lines and takes `F2z` off `λ_n`; returns `F2` with the forces.
    /// Without one, the spec's equations exactly.
    pub fn solve_with(
        &self,
        blade: &Blade,
        secondary: Option<&Secondary>,
        v_b: DVec2,
    ) -> (Forces, Option<DVec3>) {
        let v_s = blade.skate_velocity(v_b);
        let r_ddot = blade.r_ddot.truncate();
        let f_body = -self.drag_body * v_b.length() * v_b;
        let f2 = secondary.map(|s| s.force(self, blade, v_b));
        // The horizontal external forces on B: the drag, and F2 in double stance.
        let on_body = match f2 {
            Some(f2) => f_body + f2.truncate(),
            None => f_body,
        };
        // Along the blade, against the skate's motion. The constraint makes v_S parallel to h;
        // using h itself (not v_S/|v_S|) keeps F_S exactly tangential, so the closed form
        // for lambda_lat below needs no n_out·F_S term.
        let along = v_s.dot(blade.h);
        let f_skate = if along == 0.0 {
            DVec2::ZERO
        } else {
            -(self.drag_skate * along * along + self.ice_friction) * along.signum() * blade.h
        };
        let n_out = blade.n_out;
        let lambda_lat = self.m * (n_out.dot(r_ddot) + v_s.dot(blade.n_out_dot()))
            + n_out.dot(on_body - self.m_skate * r_ddot);
        let a_b = (on_body + f_skate - lambda_lat * n_out - self.m_skate * r_ddot) / self.m;
        let weight = self.vertical_load(blade);
        let lambda_n = match f2 {
            Some(f2) => weight - f2.z,
            None => weight,
        };
        let forces = Forces {
            a_b,
            v_s,
            f_body,
            f_skate,
            lambda_lat,
            lambda_n,
        };
        (forces, f2)
    }

    /// The vertical load the skates carry under `blade`'s vertical motion, `M_B (ẅ + g) +
    /// M_S g`: `λ_n` in single stance, shared in double stance.
    pub fn vertical_load(&self, blade: &Blade) -> f64 {
        self.m_body * (blade.leg.w.accel + self.g) + self.m_skate * self.g
    }

    /// Horizontal acceleration of B only (the right-hand side of the ODE).
    pub fn acceleration(&self, blade: &Blade, v_b: DVec2) -> DVec2 {
        self.solve(blade, v_b).a_b
    }

    /// [`Mechanics::acceleration`] with a secondary skate on the ice, where there is one.
    pub fn acceleration_with(
        &self,
        blade: &Blade,
        secondary: Option<&Secondary>,
        v_b: DVec2,
    ) -> DVec2 {
        self.solve_with(blade, secondary, v_b).0.a_b
    }
}

/// The solution of the equations of motion at one instant.
#[derive(Clone, Copy, Debug)]
pub struct Forces {
    /// Horizontal acceleration of B.
    pub a_b: DVec2,
    /// Horizontal velocity of the active skate.
    pub v_s: DVec2,
    /// Air drag on B, `-(1 - α/2) k1 |v_B| v_B`.
    pub f_body: DVec2,
    /// Air and ice friction on the skate, along the blade.
    pub f_skate: DVec2,
    /// Lateral ice reaction along `n_in = -n_out` (positive pushes the skate inward).
    pub lambda_lat: f64,
    /// Vertical ice reaction, `M_B (ẅ + g) + M_S g`.
    pub lambda_n: f64,
}

impl Forces {
    /// Leg force on the skate: `F_leg = M_S a_S - λ_lat n_in - λ_n ẑ - F_S + M_S g ẑ`.
    pub fn leg_force(&self, mech: &Mechanics, blade: &Blade) -> DVec3 {
        let a_s = self.a_b + blade.r_ddot.truncate();
        let horizontal = mech.m_skate * a_s + self.lambda_lat * blade.n_out - self.f_skate;
        horizontal.extend(-self.lambda_n + mech.m_skate * mech.g)
    }
}

/// What the secondary skate's force follows at one instant.
#[derive(Clone, Copy, Debug)]
pub enum Law {
    /// The measured force along the measured blade's inward normal `n_in` and up.
    Measured { f_n: f64, lean: f64, n_in: DVec2 },
    /// `c` the stiffness, `share` the secondary skate's part of the weight.
    Compliant { c: f64, share: f64 },
}

/// The secondary skate at one instant: its blade (from its own stroke's extension) and law.
#[derive(Clone, Copy, Debug)]
pub struct Secondary {
    pub blade: Blade,
    pub law: Law,
}

impl Secondary {
    /// The ice force on the secondary skate `F2` for body velocity `v_b`, with the primary
    /// blade's vertical motion giving the weight to share (`W = M_B (ẅ + g) + M_S g`).
    pub fn force(&self, mech: &Mechanics, primary: &Blade, v_b: DVec2) -> DVec3 {
        match self.law {
            Law::Measured { f_n, lean, n_in } => {
                let (sin, cos) = lean.sin_cos();
                (f_n * sin * n_in).extend(f_n * cos)
            }
            Law::Compliant { c, share } => {
                // The lateral grip grows with the skate's load: no jump at touchdown or
                // lift-off, where its share is zero.
                let slip = self.slip(v_b);
                let weight = mech.vertical_load(primary);
                (c * share * slip * -self.blade.n_out).extend(share * weight)
            }
        }
    }

    /// Lateral slip velocity of the secondary skate, `n_out2 · v_S2` [m/s].
    pub fn slip(&self, v_b: DVec2) -> f64 {
        self.blade.n_out.dot(self.blade.skate_velocity(v_b))
    }
}
