//! The ablation of the paper's U-model structure against ours ([`umv_sim::ablation`]) as
//! Markdown: a matrix of the paper's structure with one part (diagonal) or two parts of
//! ours, the first change that makes it track, and what each part of our design is worth.

use std::fmt::Write as _;

use umv_sim::ablation::{Ablation, Part, TRACKING_FACTOR, Variant};

use crate::format::format_mse;

/// The ablation as Markdown (no heading: the caller places it); `floor`, when every cell of
/// the scenario's tables has one, is their sum, and each variant is also read against it.
pub fn ablation_markdown(ablation: &Ablation, floor: Option<f64>) -> String {
    let mut out = String::new();
    let (baseline, bar) = (&ablation.baseline.0, TRACKING_FACTOR * ablation.baseline.1);
    let base = &ablation.forward[0];
    let _ = writeln!(
        out,
        "Summed table MSE of `{paper}` with one part of `{ours}` (diagonal) or two (row + \
         column); a variant **tracks** (bold) when it completes with at most {TRACKING_FACTOR} \
         × the summed MSE of the better paper baseline, `{baseline}` ({}), i.e. at most {}. \
         `{paper}` itself: {}.\n",
        format_mse(ablation.baseline.1),
        format_mse(bar),
        format_mse(base.objective),
        paper = ablation.paper,
        ours = ablation.ours,
    );
    let cell = |variant: Option<&Variant>| match variant {
        None => String::new(),
        Some(v) if ablation.tracks(v) => format!("**{}**", format_mse(v.objective)),
        Some(v) => format_mse(v.objective),
    };
    let find = |parts: &[Part]| {
        ablation
            .forward
            .iter()
            .find(|v| v.parts.len() == parts.len() && parts.iter().all(|p| v.parts.contains(p)))
    };
    let mut header = vec!["with".to_string()];
    header.extend(Part::ALL.iter().map(|p| p.name().to_string()));
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
    for (i, a) in Part::ALL.iter().enumerate() {
        let mut row = vec![a.name().to_string()];
        row.extend(Part::ALL.iter().enumerate().map(|(j, b)| match j.cmp(&i) {
            std::cmp::Ordering::Less => String::new(),
            std::cmp::Ordering::Equal => cell(find(&[*a])),
            std::cmp::Ordering::Greater => cell(find(&[*a, *b])),
        }));
        let _ = writeln!(out, "| {} |", row.join(" | "));
    }
    let _ = writeln!(out);
    let against_floor = |objective: f64| match floor {
        Some(f) if f > 0.0 && objective.is_finite() => {
            format!(
                ", {:.2} × the summed floor {}",
                objective / f,
                format_mse(f)
            )
        }
        _ => String::new(),
    };
    match ablation.first_tracking() {
        Some(v) => {
            let _ = writeln!(
                out,
                "The smallest change that makes the paper's structure track: **{}** (summed \
                 MSE {}{}).\n",
                v.label(),
                format_mse(v.objective),
                against_floor(v.objective)
            );
        }
        None => {
            let _ = writeln!(
                out,
                "No change of one or two parts makes the paper's structure track.\n"
            );
        }
    }
    let _ = writeln!(
        out,
        "A cell far above the bound is a run that does not track, and such runs of the paper's \
         structure are sensitive to round-off (as the tables' sensitive runs above): \
         reordering one sum in the learner moved some of these cells by more than ten times. \
         Whether a variant tracks is what these cells reproduce, not their size.\n"
    );
    let ours = &ablation.reverse[0];
    let _ = writeln!(
        out,
        "What each part of `{}` is worth: its summed MSE ({}{}) with that part taken back from \
         `{}`, summed and per channel (each against the same channel of ours):\n",
        ablation.ours,
        format_mse(ours.objective),
        against_floor(ours.objective),
        ablation.paper
    );
    let ratio = |value: f64, of: f64| {
        let ratio = value / of;
        if ratio.is_finite() {
            format_mse(ratio)
        } else {
            "—".to_string()
        }
    };
    let mut header = vec![
        "part taken back".to_string(),
        "summed MSE".to_string(),
        format!("× `{}`", ablation.ours),
    ];
    header.extend(
        (ablation.channel_names.iter())
            .map(|name| format!("{name}: × `{}`'s {name}", ablation.ours)),
    );
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
    for variant in &ablation.reverse[1..] {
        let mut row = vec![
            variant.label(),
            cell(Some(variant)),
            ratio(variant.objective, ours.objective),
        ];
        row.extend(
            (variant.per_channel.iter())
                .zip(&ours.per_channel)
                .map(|(value, of)| ratio(*value, *of)),
        );
        let _ = writeln!(out, "| {} |", row.join(" | "));
    }
    let _ = writeln!(out);
    out
}
