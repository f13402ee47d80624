//! The rigid transform from a lab's frame into the rink frame (x lateral, y along the
//! straight, z up): `p_rink = R p_lab + offset`, R a rotation.

use serde::{Deserialize, Serialize};

/// A rigid transform into the rink frame. Written as axes, `x=-y,y=x,z=z` (each rink axis is
/// a signed lab axis), or as a rotation matrix; with an offset [m] added after rotating.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "FrameSpec", into = "FrameSpec")]
pub struct Frame {
    /// Rows of R: rink axis `i` is `Σ_j R[i][j]` lab axis `j`.
    pub rotation: [[f64; 3]; 3],
    pub offset: [f64; 3],
}

impl Default for Frame {
    fn default() -> Self {
        Self {
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            offset: [0.0; 3],
        }
    }
}

/// How a frame is written in an import map.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameSpec {
    /// `x=-y,y=x,z=z`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axes: Option<String>,
    /// Rows of the rotation matrix.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rotation: Option<[[f64; 3]; 3]>,
    #[serde(default)]
    offset: [f64; 3],
}

/// Why a lab frame cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FrameError {
    #[error("give either axes or a rotation, not both")]
    AxesAndRotation,
    #[error("{0:?} is not a rotation (orthonormal rows, determinant +1)")]
    NotARotation([[f64; 3]; 3]),
    #[error("offset {0:?} must be finite")]
    Offset([f64; 3]),
    #[error("axes `{0}`: expected e.g. `x=-y,y=x,z=z`")]
    Axes(String),
    #[error("axes `{0}`: rink axis given twice")]
    AxisTwice(String),
    #[error("axes `{0}`: all of x, y and z are needed")]
    AxisMissing(String),
}

impl TryFrom<FrameSpec> for Frame {
    type Error = FrameError;

    fn try_from(spec: FrameSpec) -> Result<Self, FrameError> {
        let rotation = match (&spec.axes, spec.rotation) {
            (Some(_), Some(_)) => return Err(FrameError::AxesAndRotation),
            (Some(axes), None) => Frame::parse_axes(axes)?.rotation,
            (None, Some(r)) => r,
            (None, None) => Frame::default().rotation,
        };
        Frame::new(rotation, spec.offset)
    }
}

impl From<Frame> for FrameSpec {
    fn from(frame: Frame) -> Self {
        Self {
            axes: None,
            rotation: Some(frame.rotation),
            offset: frame.offset,
        }
    }
}

impl Frame {
    /// A frame with `rotation` (which must be a rotation: orthonormal, determinant +1, to
    /// 1e-6) and `offset` (finite).
    pub fn new(rotation: [[f64; 3]; 3], offset: [f64; 3]) -> Result<Self, FrameError> {
        let r = glam::DMat3::from_cols_array_2d(&rotation).transpose();
        let orthonormal = (r * r.transpose() - glam::DMat3::IDENTITY)
            .to_cols_array()
            .iter()
            .all(|x| x.abs() < 1e-6);
        if !(orthonormal && (r.determinant() - 1.0).abs() < 1e-6) {
            return Err(FrameError::NotARotation(rotation));
        }
        if !offset.iter().all(|x| x.is_finite()) {
            return Err(FrameError::Offset(offset));
        }
        Ok(Self { rotation, offset })
    }

    /// The frame written as axes: `x=-y,y=x,z=z` puts the lab's -y along the rink's x, its x
    /// along the rink's y, and keeps z; each rink axis once, a right-handed result.
    pub fn parse_axes(text: &str) -> Result<Self, FrameError> {
        let mut rotation = [[0.0; 3]; 3];
        let mut seen = [false; 3];
        let axis = |name: &str| match name.trim() {
            "x" => Some(0),
            "y" => Some(1),
            "z" => Some(2),
            _ => None,
        };
        let bad = || FrameError::Axes(text.into());
        for part in text.split(',') {
            let (rink, lab) = part.split_once('=').ok_or_else(bad)?;
            let rink = axis(rink).ok_or_else(bad)?;
            let lab = lab.trim();
            let (sign, lab) = match lab.strip_prefix('-') {
                Some(rest) => (-1.0, rest),
                None => (1.0, lab.strip_prefix('+').unwrap_or(lab)),
            };
            let lab = axis(lab).ok_or_else(bad)?;
            if seen[rink] {
                return Err(FrameError::AxisTwice(text.into()));
            }
            seen[rink] = true;
            rotation[rink][lab] = sign;
        }
        if !seen.iter().all(|&s| s) {
            return Err(FrameError::AxisMissing(text.into()));
        }
        Frame::new(rotation, [0.0; 3])
    }

    /// `p` from the lab frame in the rink frame.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        std::array::from_fn(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + self.offset[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_permute_and_flip_and_must_stay_right_handed() {
        let f = Frame::parse_axes("x=-y, y=x, z=z").unwrap();
        assert_eq!(f.apply([1.0, 2.0, 3.0]), [-2.0, 1.0, 3.0]);
        assert!(
            Frame::parse_axes("x=y,y=x,z=z").is_err(),
            "a mirror is no rotation"
        );
        assert!(Frame::parse_axes("x=x,y=y").is_err());
        assert!(Frame::parse_axes("x=x,x=y,z=z").is_err());
        let shifted = Frame::new(f.rotation, [10.0, 0.0, -1.0]).unwrap();
        assert_eq!(shifted.apply([1.0, 2.0, 3.0]), [8.0, 1.0, 2.0]);
    }
}
