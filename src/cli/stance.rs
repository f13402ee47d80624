//! The options every command that builds model input from measurement shares: where a
//! stroke ends (the switch rule) and whether both skates act around the changes (double
//! stance, `docs/model-double-stance.md`).

use super::Failure;
use anyhow::anyhow;
use clap::{Args, ValueEnum};
use skater::model::double_stance::{STIFFNESS, Variant};
use skater::model_input::{Stance, SwitchRule};

#[derive(Args, Clone)]
pub struct StanceArgs {
    /// Where a stroke ends: `crossover` (the normal forces cross, the thesis' rule),
    /// `touchdown` (the new skate lands), `lift-off` (the old one leaves) or `shift=SECONDS`
    /// (the crossover moved, within touchdown and lift-off); `skater fit` also takes
    /// `fitted` (the shift that gives the least J, from a scan over ±0.15 s).
    #[arg(long, default_value = "crossover")]
    pub switch: String,
    /// Both skates on the ice from touchdown to lift-off: `compliant` (a stiff lateral
    /// constraint for the second skate, from kinematics) or `measured-force` (its measured
    /// force and lean); default: single stance.
    #[arg(long, value_enum)]
    pub double_stance: Option<VariantArg>,
    /// The compliant second skate's lateral stiffness [N s/m].
    #[arg(long, default_value_t = STIFFNESS)]
    pub stiffness: f64,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum VariantArg {
    Compliant,
    MeasuredForce,
}

impl StanceArgs {
    /// [`StanceArgs::stance`] for a command that cannot fit the switch.
    pub fn fixed_stance(&self) -> Result<Stance, Failure> {
        if self.fitted() {
            return Err(Failure::input(anyhow!(
                "--switch fitted: only `skater fit` fits the switch; give touchdown, crossover, lift-off or shift=SECONDS"
            )));
        }
        self.stance()
    }

    /// Whether the switch is to be fitted (`--switch fitted`).
    pub fn fitted(&self) -> bool {
        self.switch.trim() == "fitted"
    }

    /// The stance asked for, or why the options make none; `--switch fitted` gives the
    /// crossover (the fit scans the shifts from there; other commands refuse it).
    pub fn stance(&self) -> Result<Stance, Failure> {
        let switch = match self.fitted() {
            true => SwitchRule::Crossover,
            false => SwitchRule::parse(&self.switch)
                .map_err(|e| Failure::input(anyhow!("--switch: {e}")))?,
        };
        if !(self.stiffness.is_finite() && self.stiffness > 0.0) {
            return Err(Failure::input(anyhow!(
                "--stiffness: must be a positive number of N s/m, got {}",
                self.stiffness
            )));
        }
        let double = self.double_stance.map(|v| {
            let variant = match v {
                VariantArg::Compliant => Variant::Compliant,
                VariantArg::MeasuredForce => Variant::MeasuredForce,
            };
            (variant, self.stiffness)
        });
        Ok(Stance { switch, double })
    }
}
