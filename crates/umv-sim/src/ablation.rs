//! Why the paper's U-model structure fails, isolated by ablation (`umv ablate`).
//!
//! Our U-model (`u-model`) and the paper's structure taken literally (`u-model-paper`)
//! differ in a handful of [`Part`]s: the prediction horizon, the free response, the signal
//! scaling, the degree, the initialisation, the IMC filter, online adaptation, and the
//! measurement guards. The ablation runs the paper's structure with each part, and each
//! pair of parts, taken from ours (*forward*: which change first makes it track), and ours
//! with each part taken back from the paper's (*reverse*: what each part of our design is
//! worth), on the same scenario, plant and integration as every other run.
//!
//! A variant **tracks** when its run completes and its summed table MSE is at most
//! [`TRACKING_FACTOR`] times that of the better of the paper's two baselines (`flc`, `smc`)
//! on the same scenario: the bar the paper sets its U-model against.

use rayon::prelude::*;
use umv_scenario::{ControllerSpec, Scenario, UModelSpec};

use crate::SimError;
use crate::compare::score;
use crate::harness::RunOptions;

/// A variant tracks when its summed table MSE is at most this multiple of the better paper
/// baseline's.
pub const TRACKING_FACTOR: f64 = 2.0;

/// The baselines the tracking bar is taken from: the paper's FLC and SMC.
pub const BASELINES: [&str; 2] = ["flc", "smc"];

/// A part in which our U-model departs from the paper's structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// The prediction horizon H (the paper: one sample).
    Horizon,
    /// The free response B_0 (the paper: an RBF network of the output alone; ours: linear in
    /// the output and its velocity, plus a bias).
    FreeResponse,
    /// The input and output scales (the paper: physical units, newtons and metres).
    Scaling,
    /// The polynomial degree N in the input (the paper: 3).
    Degree,
    /// Where θ starts (the paper: 0.1 everywhere; ours: a batch fit of an excitation run).
    Initialisation,
    /// The IMC filter F (the paper: none).
    Filter,
    /// Online adaptation (the paper: nLMS with μ̄ = 0.3; ours: frozen).
    Adaptation,
    /// The innovation gate and parameter projection (the paper: neither).
    Guards,
}

impl Part {
    /// Every part, in the order the tables list them.
    pub const ALL: [Part; 8] = [
        Part::Horizon,
        Part::FreeResponse,
        Part::Scaling,
        Part::Degree,
        Part::Initialisation,
        Part::Filter,
        Part::Adaptation,
        Part::Guards,
    ];

    /// The part's name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Part::Horizon => "horizon",
            Part::FreeResponse => "free response",
            Part::Scaling => "scaling",
            Part::Degree => "degree",
            Part::Initialisation => "initialisation",
            Part::Filter => "IMC filter",
            Part::Adaptation => "adaptation",
            Part::Guards => "guards",
        }
    }

    /// `to` with this part copied from `from`.
    fn copy(self, from: &UModelSpec, to: &mut UModelSpec) {
        let (source, target) = (&from.settings, &mut to.settings);
        match self {
            Part::Horizon => target.model.horizon = source.model.horizon.clone(),
            Part::FreeResponse => target.model.free_response = source.model.free_response.clone(),
            Part::Scaling => {
                target.model.input_scale = source.model.input_scale.clone();
                target.model.output_scale = source.model.output_scale.clone();
            }
            Part::Degree => target.model.degree = source.model.degree,
            Part::Initialisation => {
                to.initialisation = from.initialisation.clone();
                target.model.initial_parameter = source.model.initial_parameter;
            }
            Part::Filter => target.filter = source.filter.clone(),
            Part::Adaptation => {
                target.adaptive = source.adaptive;
                target.adaptation.learning_rate = source.adaptation.learning_rate;
            }
            Part::Guards => {
                target.gate = source.gate;
                target.adaptation.robust = source.adaptation.robust;
            }
        }
    }
}

/// One run of the ablation.
#[derive(Debug, Clone)]
pub struct Variant {
    /// The parts changed from the variant's base (the paper's structure going forward, ours
    /// in reverse).
    pub parts: Vec<Part>,
    /// Summed table MSE (+∞ when the run failed).
    pub objective: f64,
    /// The summed table MSE of each channel of [`Ablation::channel_names`] (+∞ when the run
    /// failed).
    pub per_channel: Vec<f64>,
    /// Why the run stopped early, if it did.
    pub failure: Option<String>,
}

impl Variant {
    /// The changed parts' names joined with " + " (`"none"` for the base itself).
    pub fn label(&self) -> String {
        if self.parts.is_empty() {
            return "none".to_string();
        }
        self.parts
            .iter()
            .map(|part| part.name())
            .collect::<Vec<_>>()
            .join(" + ")
    }
}

/// The ablation of one scenario.
#[derive(Debug, Clone)]
pub struct Ablation {
    /// The controller taken as the paper's structure.
    pub paper: String,
    /// The controller taken as ours.
    pub ours: String,
    /// The tracked channels the tables score, by their tables' names, in the order of
    /// [`Variant::per_channel`].
    pub channel_names: Vec<String>,
    /// The better paper baseline and its summed table MSE: the tracking bar is
    /// [`TRACKING_FACTOR`] times it.
    pub baseline: (String, f64),
    /// The paper's structure itself, then with every part alone, then with every pair.
    pub forward: Vec<Variant>,
    /// Ours itself, then with every part alone taken back from the paper's structure.
    pub reverse: Vec<Variant>,
}

impl Ablation {
    /// Whether `variant` tracks (see the module docs).
    pub fn tracks(&self, variant: &Variant) -> bool {
        variant.failure.is_none() && variant.objective <= TRACKING_FACTOR * self.baseline.1
    }

    /// The smallest change to the paper's structure that makes it track: the best tracking
    /// single part, else the best tracking pair (`None` if no variant of at most two parts
    /// tracks).
    pub fn first_tracking(&self) -> Option<&Variant> {
        (1..=2).find_map(|size| {
            self.forward
                .iter()
                .filter(|v| v.parts.len() == size && self.tracks(v))
                .min_by(|a, b| a.objective.total_cmp(&b.objective))
        })
    }
}

/// Runs the ablation of `scenario` between its controllers `paper` and `ours`.
///
/// # Errors
///
/// [`SimError::Invalid`] when either is not a U-model or the scenario lacks a baseline;
/// [`SimError`] when a variant cannot be built (a variant that fails while running is
/// reported as such, not as an error).
pub fn ablate(
    scenario: &Scenario,
    paper: &str,
    ours: &str,
    options: &RunOptions,
) -> Result<Ablation, SimError> {
    let umodel = |name: &str| match scenario.controller(name)? {
        ControllerSpec::Umodel(spec) => Ok(spec.as_ref().clone()),
        _ => Err(SimError::Invalid {
            what: format!("ablating `{name}`"),
            reason: "the ablation compares two U-model controllers".to_string(),
        }),
    };
    let (paper_spec, ours_spec) = (umodel(paper)?, umodel(ours)?);
    let baseline = BASELINES
        .iter()
        .filter(|name| scenario.controller(name).is_ok())
        .map(|name| {
            let spec = scenario.controller(name)?;
            score(scenario, spec, options).map(|scores| (name.to_string(), scores.objective()))
        })
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| SimError::Invalid {
            what: format!("ablating `{paper}`"),
            reason: format!("the scenario has neither of {BASELINES:?} to set the bar"),
        })?;
    let mut forward_parts: Vec<Vec<Part>> = vec![vec![]];
    forward_parts.extend(Part::ALL.iter().map(|p| vec![*p]));
    for (i, a) in Part::ALL.iter().enumerate() {
        forward_parts.extend(Part::ALL[i + 1..].iter().map(|b| vec![*a, *b]));
    }
    let mut reverse_parts: Vec<Vec<Part>> = vec![vec![]];
    reverse_parts.extend(Part::ALL.iter().map(|p| vec![*p]));
    let channels = scored_channels(scenario);
    let run = |base: &UModelSpec, donor: &UModelSpec, parts: Vec<Part>| {
        let mut spec = base.clone();
        for part in &parts {
            part.copy(donor, &mut spec);
        }
        spec.name = format!("{} with {:?}", base.name, parts);
        let spec = ControllerSpec::Umodel(Box::new(spec));
        let scores = score(scenario, &spec, options)?;
        let objective = scores.objective();
        let per_channel = channels
            .iter()
            .map(|&(channel, _)| {
                if objective.is_finite() {
                    channel_sum(scenario, &scores.tables, channel)
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        Ok(Variant {
            parts,
            objective,
            per_channel,
            failure: scores.failure,
        })
    };
    let forward = forward_parts
        .into_par_iter()
        .map(|parts| run(&paper_spec, &ours_spec, parts))
        .collect::<Result<Vec<_>, SimError>>()?;
    let reverse = reverse_parts
        .into_par_iter()
        .map(|parts| run(&ours_spec, &paper_spec, parts))
        .collect::<Result<Vec<_>, SimError>>()?;
    Ok(Ablation {
        paper: paper.to_string(),
        ours: ours.to_string(),
        channel_names: channels.into_iter().map(|(_, name)| name).collect(),
        baseline,
        forward,
        reverse,
    })
}

/// The tracked channels some table scores, in ascending order, each with the name its first
/// table gives it.
fn scored_channels(scenario: &Scenario) -> Vec<(usize, String)> {
    let mut channels: Vec<(usize, String)> = Vec::new();
    for table in &scenario.tables {
        for (c, &channel) in table.channels.iter().enumerate() {
            if !channels.iter().any(|(known, _)| *known == channel) {
                let name = table
                    .channel_names
                    .get(c)
                    .cloned()
                    .unwrap_or_else(|| format!("channel {channel}"));
                channels.push((channel, name));
            }
        }
    }
    channels.sort_by_key(|(channel, _)| *channel);
    channels
}

/// The sum of every cell of tracked channel `channel` over the tables and their windows.
fn channel_sum(scenario: &Scenario, tables: &[umv_scenario::Cells], channel: usize) -> f64 {
    scenario
        .tables
        .iter()
        .zip(tables)
        .flat_map(|(table, cells)| {
            table
                .channels
                .iter()
                .position(|&c| c == channel)
                .into_iter()
                .flat_map(move |c| cells.iter().map(move |window| window[c]))
        })
        .sum()
}
