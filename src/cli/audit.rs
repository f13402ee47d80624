//! `skater audit`: where the model lacks propulsion. Per stroke and phase (single, double
//! stance) the energy the measured kinematics say was taken (Δ(E_kin + E_pot) plus air and
//! ice losses at the constants) against the model's leg work; as text or `skater-audit/1`.

use super::Failure;
use super::recording::open;
use super::stance::StanceArgs;
use super::whatif::apply;
use anyhow::{Context, anyhow};
use clap::Args;
use skater::strokes::audit::{Account, AuditFile, FORMAT, StraightAudit, audit_straights};
use std::path::PathBuf;

/// Audit the propulsion of each stroke: measured energy taken against the model's leg work.
#[derive(Args)]
pub struct AuditArgs {
    recording: PathBuf,
    /// Only this straight (numbered from 1, as `skater info` lists them); default: every
    /// straight.
    #[arg(long)]
    straight: Option<usize>,
    /// Constants for the losses and the model run, NAME=VALUE (mass, alpha, k1, mu; absolute
    /// or relative as in `skater whatif`); default: the recording's.
    #[arg(long = "set")]
    set: Vec<String>,
    #[command(flatten)]
    stance: StanceArgs,
    #[command(flatten)]
    body: super::body::BodyArgs,
    /// Write the audit as `skater-audit/1` JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
}

impl super::paths::Files for AuditArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        vec![self.recording.as_path()]
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        super::paths::given(&[&self.json])
    }
}

pub fn audit(args: AuditArgs) -> Result<(), Failure> {
    let (rec, _body) = args.body.apply(open(&args.recording)?)?;
    let mut params = rec.meta.params();
    for change in &args.set {
        apply(&mut params, change)?;
    }
    params
        .validate()
        .map_err(|e| Failure::input(anyhow!("--set: {e}")))?;
    let stance = args.stance.fixed_stance()?;
    let count = skater::model_input::straights(&rec).len();
    let indices: Vec<usize> = match args.straight {
        Some(n) => vec![super::straight_index("--straight", n, count)?],
        None => (0..count).collect(),
    };
    if indices.is_empty() {
        return Err(Failure::input(anyhow!(
            "{}: no straights found",
            args.recording.display()
        )));
    }
    let mut straights = Vec::new();
    for (k, audit) in indices
        .iter()
        .zip(audit_straights(&rec, &indices, stance, &params))
    {
        let audit = audit
            .with_context(|| {
                format!(
                    "{}: straight {}",
                    args.recording.display(),
                    skater::numbering::number(*k)
                )
            })
            .map_err(Failure::input)?;
        print_audit(&audit);
        straights.push(audit);
    }
    if let Some(path) = &args.json {
        let file = AuditFile {
            format: FORMAT,
            straights,
        };
        let written = skater::provenance::Written::new(
            &file,
            &args.recording,
            skater::provenance::AUDIT_UNITS,
        );
        let json = written.to_json().map_err(Failure::other)?;
        skater::files::write_atomic(path, |w| writeln!(w, "{json}"))
            .with_context(|| format!("cannot write {}", path.display()))
            .map_err(Failure::other)?;
        say!("wrote {}", path.display());
    }
    Ok(())
}

fn print_audit(a: &StraightAudit) {
    let p = &a.params;
    say!(
        "straight {} ({:.2}–{:.2} s) at k1 {}, mu {}, alpha {}, mass {} kg; energies in J: required = Δ(E_kin+E_pot) of the body and of the skates beyond the model's lumping + air + ice (measured), model = ∫P_h (+ ∫p_ext of the second skate, − the transition loss at the change ending a span), deficit = required − model",
        a.index,
        a.t0,
        a.t1,
        p.k1,
        p.mu,
        p.alpha,
        p.mass
    );
    let names: Vec<String> = (Account::default().columns().iter())
        .map(|(name, _)| format!("{name:>9}"))
        .collect();
    say!(
        "{:>3} {:<5} {:<6} {:>13}{}",
        "#",
        "side",
        "phase",
        "span s",
        names.join("")
    );
    for s in &a.strokes {
        for phase in &s.phases {
            let span = format!("{:.2}–{:.2}", phase.t0, phase.t1);
            let cells = match &phase.account {
                Some(x) => (x.columns().iter())
                    .map(|(_, v)| format!("{v:>9.1}"))
                    .collect::<Vec<_>>()
                    .join(""),
                None => "   (a gap in the body samples: not audited)".into(),
            };
            say!(
                "{:>3} {:<5} {:<6} {:>13}{cells}",
                s.index,
                s.side.name(),
                phase.phase.name(),
                span
            );
        }
    }
    for (name, x) in [("single stance", &a.single), ("double stance", &a.double)] {
        say!(
            "  {name}: {:.2} s, required {:.0} J, model {:.0} J (second skate {:+.0} J, switches {:+.0} J), deficit {:.0} J",
            x.duration,
            x.required,
            x.model_leg,
            x.model_second,
            -x.model_transition,
            x.deficit
        );
    }
    if let (Some(measured), model) = a.speed_end {
        say!(
            "  end speed: measured {measured:.2} m/s, model {model:.2} m/s ({:+.2} m/s)",
            model - measured
        );
    }
    if let (Some(f), Some(words)) = (a.missing_force, a.missing_force_words()) {
        say!(
            "  {words} ({:.0} W at the mean speed)",
            (f * a.distance / (a.t1 - a.t0).max(1e-9)).abs()
        );
    }
}
