//! Session metadata, cleaning reports and attachments: the records besides the messages.

use crate::model::{PlanError, StrokePlan};
use crate::recording::foreign;
use crate::recording::{CleaningReport, Recording, SessionMeta};
use mcap::Attachment;
use mcap::records::{AttachmentHeader, Metadata};
use std::borrow::Cow;
use std::collections::BTreeMap;

/// Writes the session metadata, the cleaning reports, the stroke plans and the other
/// attachments of `rec`: the records a reader needs before any message.
pub(super) fn write_header<W: std::io::Write + std::io::Seek>(
    mcap: &mut mcap::Writer<W>,
    rec: &Recording,
) -> mcap::McapResult<()> {
    mcap.write_metadata(&session_metadata(&rec.meta))?;
    let reports: BTreeMap<String, String> = rec
        .reports
        .iter()
        .map(|(k, r)| {
            (
                k.clone(),
                serde_json::to_string(r).expect("reports serialize"),
            )
        })
        .collect();
    mcap.write_metadata(&Metadata {
        name: "cleaning".into(),
        metadata: reports,
    })?;
    let attachments = rec
        .plans
        .iter()
        .enumerate()
        .map(|(k, p)| (plan_attachment(k), p.to_json().into_bytes()))
        .chain(rec.attachments.iter().map(|(k, v)| (k.clone(), v.clone())));
    for (name, data) in attachments {
        let kept = rec.foreign.attachments.get(&name);
        let media_type = match kept {
            Some(header) => header.media_type.clone(),
            None if name.ends_with(".json") => "application/json".into(),
            None => "application/octet-stream".into(),
        };
        mcap.attach(&Attachment {
            log_time: kept.map_or(0, |h| h.log_time),
            create_time: kept.map_or(0, |h| h.create_time),
            name,
            media_type,
            data: Cow::Owned(data),
        })?;
    }
    for (name, metadata) in &rec.foreign.metadata {
        mcap.write_metadata(&Metadata {
            name: name.clone(),
            metadata: metadata.clone(),
        })?;
    }
    Ok(())
}

/// The `session` metadata record of `meta`.
pub(super) fn session_metadata(meta: &SessionMeta) -> Metadata {
    Metadata {
        name: "session".into(),
        metadata: meta_map(meta),
    }
}

/// Attachment name of the stroke plan of straight `k`: `stroke-plan-<k>.json`.
fn plan_attachment(k: usize) -> String {
    format!("stroke-plan-{k}.json")
}

fn meta_map(meta: &SessionMeta) -> BTreeMap<String, String> {
    [
        ("skater", meta.skater.clone()),
        ("mass", meta.mass.to_string()),
        ("date", meta.date.clone()),
        ("rink", meta.rink.clone()),
        ("setup", meta.setup.clone()),
        ("notes", meta.notes.clone()),
        ("synthetic", meta.synthetic.to_string()),
        ("max_gap", meta.max_gap.to_string()),
    ]
    .into_iter()
    .chain((meta.leg_length > 0.0).then(|| ("leg_length", meta.leg_length.to_string())))
    .chain((meta.placement.as_ref()).map(|f| {
        (
            "placement",
            serde_json::to_string(f).expect("a frame serializes"),
        )
    }))
    .map(|(k, v)| (k.to_owned(), v))
    .chain((meta.body_points.iter()).map(|(path, point)| (body_point_key(path), point.clone())))
    .collect()
}

/// The session record's key for what body stream `path` follows: `body_point:<path>`.
fn body_point_key(path: &str) -> String {
    format!("{BODY_POINT}{path}")
}

const BODY_POINT: &str = "body_point:";

/// The range of a speed skater's mass that a recording may state [kg] (0: not known).
pub const MASS_RANGE: std::ops::RangeInclusive<f64> = 20.0..=250.0;

/// The session metadata of `map`; a mass outside [`MASS_RANGE`] is taken as not known, with
/// the reason.
fn meta_from_map(map: &BTreeMap<String, String>) -> (SessionMeta, Option<String>) {
    let text = |k: &str| map.get(k).cloned().unwrap_or_default();
    let number = |k: &str| map.get(k).and_then(|v| v.parse().ok()).unwrap_or(0.0);
    let stated: f64 = number("mass");
    let (mass, warning) = if stated == 0.0 || MASS_RANGE.contains(&stated) {
        (stated, None)
    } else {
        let text = map.get("mass").map_or("", String::as_str);
        let warning = format!(
            "the session's mass `{}` kg is not a skater's ({}–{} kg); taken as not known",
            crate::files::excerpt(text),
            MASS_RANGE.start(),
            MASS_RANGE.end()
        );
        (0.0, Some(warning))
    };
    let meta = SessionMeta {
        skater: text("skater"),
        mass,
        date: text("date"),
        rink: text("rink"),
        setup: text("setup"),
        notes: text("notes"),
        synthetic: map.get("synthetic").is_some_and(|v| v == "true"),
        max_gap: number("max_gap"),
        leg_length: number("leg_length"),
        placement: map
            .get("placement")
            .and_then(|v| serde_json::from_str(v).ok()),
        body_points: (map.iter())
            .filter_map(|(k, v)| Some((k.strip_prefix(BODY_POINT)?.to_owned(), v.clone())))
            .collect(),
    };
    (meta, warning)
}

/// Takes a metadata record into `rec`: the session's, or the cleaning reports; what was
/// wrong with it, if anything.
pub(super) fn apply_metadata(rec: &mut Recording, m: &Metadata) -> Option<String> {
    match m.name.as_str() {
        "session" => {
            let (meta, warning) = meta_from_map(&m.metadata);
            rec.meta = meta;
            return warning;
        }
        "cleaning" => {
            for (k, v) in &m.metadata {
                if let Ok(r) = serde_json::from_str::<CleaningReport>(v) {
                    rec.reports.insert(k.clone(), r);
                }
            }
        }
        // Another writer's record: kept as it is, and written back.
        _ => (rec.foreign.metadata).push((m.name.clone(), m.metadata.clone())),
    }
    None
}

/// Why an attachment was not taken as what its name says.
#[derive(Debug, thiserror::Error)]
pub(super) enum AttachmentError {
    #[error("{name}: no plan for straight {missing} before it; kept as an attachment")]
    NoStraight { name: String, missing: usize },
    #[error("{name}: {problem}")]
    Text {
        name: String,
        problem: std::str::Utf8Error,
    },
    #[error("{name}: {problem}")]
    Plan { name: String, problem: PlanError },
}

/// Takes an attachment into `rec`: a stroke plan by its name, else kept as it is with its
/// media type and times.
pub(super) fn apply_attachment(
    rec: &mut Recording,
    header: &AttachmentHeader,
    data: &[u8],
) -> Result<(), AttachmentError> {
    let name = header.name.as_str();
    let index = name
        .strip_prefix("stroke-plan-")
        .and_then(|n| n.strip_suffix(".json"))
        .and_then(|k| k.parse::<usize>().ok());
    if let Some(k) = index {
        // Plans belong to straights 0, 1, 2, … in order: a plan whose predecessors are
        // missing has no straight to belong to, and is kept as a plain attachment.
        if k > rec.plans.len() {
            keep_attachment(rec, header, data);
            return Err(AttachmentError::NoStraight {
                name: name.into(),
                missing: rec.plans.len(),
            });
        }
        let text = std::str::from_utf8(data).map_err(|e| AttachmentError::Text {
            name: name.into(),
            problem: e,
        })?;
        let plan = StrokePlan::from_json(text).map_err(|e| AttachmentError::Plan {
            name: name.into(),
            problem: e,
        })?;
        if k == rec.plans.len() {
            rec.plans.push(plan);
        } else {
            rec.plans[k] = plan;
        }
    } else {
        keep_attachment(rec, header, data);
    }
    Ok(())
}

/// Keeps an attachment that is no stroke plan as it is: its bytes, media type and times.
fn keep_attachment(rec: &mut Recording, header: &AttachmentHeader, data: &[u8]) {
    let kept = foreign::AttachmentHeader {
        media_type: header.media_type.clone(),
        log_time: header.log_time,
        create_time: header.create_time,
    };
    rec.foreign.attachments.insert(header.name.clone(), kept);
    rec.attachments.insert(header.name.clone(), data.to_vec());
}
