//! The colours of everything drawn: the 3D scene, the app's plots and the Rerun export use
//! these, so that one thing has one colour everywhere (and tests find things by colour).

/// Linear RGBA colour.
pub type Color = [f32; 4];

pub const SKY: Color = [0.52, 0.60, 0.70, 1.0];
pub const ICE: Color = [0.80, 0.88, 0.95, 1.0];
pub const TRACK: Color = [0.88, 0.94, 0.99, 1.0];
pub const LANE_LINE: Color = [0.10, 0.25, 0.75, 1.0];
pub const FINISH: Color = [0.85, 0.05, 0.05, 1.0];
pub const BODY: Color = [0.95, 0.45, 0.05, 1.0];
pub const ACTIVE_SKATE: Color = [0.95, 0.80, 0.05, 1.0];
pub const SWING_SKATE: Color = [0.35, 0.35, 0.40, 1.0];
pub const LEG: Color = [0.30, 0.30, 0.30, 1.0];
/// The skater's figure: trunk, head and legs (a skin suit).
pub const SUIT: Color = [0.16, 0.22, 0.45, 1.0];
/// The second straight (two straights side by side): its skater's suit and its curves, a
/// gold that no other thing has.
pub const SECOND_SUIT: Color = [0.80, 0.62, 0.12, 1.0];
pub const MODEL_TRACK: Color = [0.05, 0.55, 0.20, 1.0];
pub const MODEL_SKATE_TRACK: Color = [0.25, 0.70, 0.35, 1.0];
pub const IGPS: Color = [0.80, 0.05, 0.55, 1.0];
pub const LPM: Color = [0.00, 0.60, 0.70, 1.0];
pub const ICE_FORCE: Color = [0.90, 0.10, 0.10, 1.0];
pub const LEG_FORCE: Color = [0.45, 0.10, 0.70, 1.0];
pub const LEAN_MODEL: Color = [0.05, 0.55, 0.20, 1.0];
pub const LEAN_MEASURED: Color = [0.80, 0.05, 0.55, 1.0];
pub const TEXT: Color = [0.05, 0.05, 0.08, 1.0];
/// Scene labels that read a value off the figure (joint angles).
pub const LABEL: Color = TEXT;
/// What the figure cannot show as it is (a skate beyond the leg's reach): a crimson that
/// no layer has (bluer than the ice force, redder than iGPS, and no orange).
pub const WARNING: Color = [0.85, 0.0, 0.25, 1.0];
/// The previous model run (the ghost), kept faint for comparison: a grey blue that no
/// model or measured curve has.
pub const GHOST: Color = [0.45, 0.50, 0.85, 0.55];
/// Motion-capture markers.
pub const MOCAP: Color = [0.55, 0.25, 0.85, 1.0];
/// The left skate's measured curves (forces, lean) in plots.
pub const LEFT: Color = IGPS;
/// The right skate's measured curves in plots.
pub const RIGHT: Color = LPM;

/// A skate's colour: [`LEFT`] or [`RIGHT`].
pub fn of_side(side: crate::model::Side) -> Color {
    match side {
        crate::model::Side::Left => LEFT,
        crate::model::Side::Right => RIGHT,
    }
}
/// Friction power in plots.
pub const FRICTION: Color = [0.78, 0.24, 0.08, 1.0];
