//! Which point the model takes as its B: the body stream as measured, or the centre-of-mass
//! estimate in its place (`--body com|marker`).

use super::{CentreOfMassError, Settings, estimate};
use crate::recording::{CentreOfMassTrack, Location, Recording};
use std::borrow::Cow;

/// What the model's body point B is taken from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyChoice {
    /// The centre-of-mass estimate: the recording's stored one, else made now.
    CentreOfMass,
    /// The body stream as measured, whatever point it follows.
    Marker,
}

impl BodyChoice {
    /// `com` or `marker` (command line).
    pub fn parse(text: &str) -> Option<Self> {
        match text.trim() {
            "com" => Some(BodyChoice::CentreOfMass),
            "marker" => Some(BodyChoice::Marker),
            _ => None,
        }
    }
}

/// Which body point was used, for every output to say.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyUsed {
    pub choice: BodyChoice,
    /// The body stream behind it (`mocap/body`).
    pub stream: String,
    /// What that stream follows (`right thigh centre of gravity`).
    pub point: String,
    /// Whether the estimate was made for this run (none was stored).
    pub estimated_now: bool,
}

impl BodyUsed {
    /// One line: `body point: the centre-of-mass estimate (from mocap/body, the right thigh
    /// centre of gravity)`.
    pub fn words(&self) -> String {
        match self.choice {
            BodyChoice::CentreOfMass => format!(
                "body point: the centre-of-mass estimate{} (from {}, which follows the {})",
                if self.estimated_now {
                    ", made now"
                } else {
                    " stored in the recording"
                },
                self.stream,
                self.point
            ),
            BodyChoice::Marker => {
                format!(
                    "body point: {} as measured (it follows the {})",
                    self.stream, self.point
                )
            }
        }
    }
}

/// [`with_body`] taking the recording and giving it back, changed only where the body
/// stream was replaced (no copy where the marker stays).
pub fn into_body(
    rec: Recording,
    choice: Option<BodyChoice>,
) -> Result<(Recording, BodyUsed), CentreOfMassError> {
    let (chosen, used) = with_body(&rec, choice)?;
    let replaced = match chosen {
        Cow::Owned(replaced) => Some(replaced),
        Cow::Borrowed(_) => None,
    };
    Ok((replaced.unwrap_or(rec), used))
}

/// The recording with its body stream as `choice` says (default: the centre-of-mass
/// estimate where the recording says its body stream is not the centre of mass and has an
/// estimate stored, the marker otherwise), and what was used. Asked for the centre of mass
/// where none is stored, it is estimated; where it cannot be, the reason.
pub fn with_body(
    rec: &Recording,
    choice: Option<BodyChoice>,
) -> Result<(Cow<'_, Recording>, BodyUsed), CentreOfMassError> {
    let Some((stream, _)) = rec.position(Location::Body) else {
        let used = BodyUsed {
            choice: BodyChoice::Marker,
            stream: "none".into(),
            point: rec.meta.body_point("").to_owned(),
            estimated_now: false,
        };
        return match choice {
            Some(BodyChoice::CentreOfMass) => Err(CentreOfMassError::Lacks(
                "the recording has no 3D body track (motion capture or iGPS)".into(),
            )),
            _ => Ok((Cow::Borrowed(rec), used)),
        };
    };
    let path = stream.path();
    let default = if !rec.meta.body_is_centre_of_mass(&path) && rec.com.is_some() {
        BodyChoice::CentreOfMass
    } else {
        BodyChoice::Marker
    };
    let choice = choice.unwrap_or(default);
    let mut used = BodyUsed {
        choice,
        stream: path.clone(),
        point: rec.meta.body_point(&path).to_owned(),
        estimated_now: false,
    };
    if choice == BodyChoice::Marker {
        return Ok((Cow::Borrowed(rec), used));
    }
    let com: CentreOfMassTrack = match &rec.com {
        Some(stored) => stored.clone(),
        None => {
            used.estimated_now = true;
            estimate(rec, &Settings::default())?.track
        }
    };
    let mut replaced = rec.clone();
    match stream {
        crate::recording::StreamId::Mocap(_) => {
            replaced.mocap.insert(Location::Body, com.positions);
        }
        _ => {
            replaced.igps.insert(Location::Body, com.positions);
        }
    }
    Ok((Cow::Owned(replaced), used))
}
