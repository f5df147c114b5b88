//! The figures of the paper's experiments (Figs. 6–11) and of Monte Carlo sweeps, as SVG.
//!
//! Every function renders one figure into a string with plotters' SVG backend (its own text
//! elements: no system font is read) and writes it with [`write_atomic`]. Every figure has a
//! title, a legend strip under it naming each controller, and axis labels with units.
//!
//! - Colours: the i-th controller of the scenario has the i-th colour of a ten-colour
//!   palette (Tableau 10) in every figure, whichever runs a figure shows; the reference is
//!   black and dashed.
//! - Focus: the linear axes of the tracking panels, the x–y track and the 3-D trajectory
//!   span the data, but no more than two spans of the reference and the runs' start points
//!   beyond them, so that one diverging run does not flatten the others; what leaves that
//!   view is cut at its edge, and the caption or title says so.
//! - Robustness: non-finite samples (and magnitudes beyond 10¹⁰⁰, which would overflow the
//!   axis arithmetic) are skipped, as are samples below 10⁻¹⁰⁰ (zero included) on log axes;
//!   empty runs and runs that ended early draw what they have; an axis whose data are empty
//!   or constant is padded to a non-empty range.
//! - Speed: series longer than [`MAX_POINTS`] are decimated: time series keep the minimum
//!   and the maximum of each bucket of samples (in time order), so spikes and chattering
//!   survive; tracks keep the first and last sample of each bucket.

use std::error::Error;
use std::ops::Range;
use std::path::Path;

use plotters::coord::{CoordTranslate, Shift};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use umv_scenario::{PlantSpec, Scenario};
use umv_sim::energy::{EnergyCase, EnergyPoint, EnergyStudy};
use umv_sim::{Record, Reference, RunResult, metrics};

use crate::ReportError;
use crate::output::write_atomic;

/// Largest number of points drawn per series (longer series are decimated).
pub const MAX_POINTS: usize = 2000;

/// Samples of the reference drawn over a run's duration (before decimation).
const REFERENCE_GRID: usize = 4 * MAX_POINTS;

/// Magnitudes beyond this are not drawn (they would overflow the range arithmetic).
const PLOT_LIMIT: f64 = 1e100;

/// How far the focused view reaches beyond the reference and the start points, in spans of
/// those: a run has to leave that neighbourhood by twice the reference's span to be cut.
const FOCUS_SPANS: f64 = 2.0;

/// Tableau 10, then six more of Tableau 20: distinguishable, and readable by most
/// colour-blind readers; 16 colours, so that every controller of a shipped scenario (at most
/// 14) keeps a colour of its own.
const PALETTE: [RGBColor; 16] = [
    RGBColor(0x4e, 0x79, 0xa7),
    RGBColor(0xf2, 0x8e, 0x2b),
    RGBColor(0xe1, 0x57, 0x59),
    RGBColor(0x76, 0xb7, 0xb2),
    RGBColor(0x59, 0xa1, 0x4f),
    RGBColor(0xed, 0xc9, 0x48),
    RGBColor(0xb0, 0x7a, 0xa1),
    RGBColor(0xff, 0x9d, 0xa7),
    RGBColor(0x9c, 0x75, 0x5f),
    RGBColor(0xba, 0xb0, 0xac),
    RGBColor(0xa0, 0xcb, 0xe8),
    RGBColor(0xff, 0xbe, 0x7d),
    RGBColor(0x8c, 0xd1, 0x7d),
    RGBColor(0x49, 0x98, 0x94),
    RGBColor(0xd3, 0x72, 0x95),
    RGBColor(0x79, 0x70, 0x6e),
];

/// A run's command is drawn clipped when its peak exceeds this multiple of the median run's.
const RUNAWAY_FACTOR: f64 = 10.0;

/// Panel size of the multi-panel figures, px.
const PANEL: (u32, u32) = (460, 330);
/// Size of the single-panel figures, px.
const SINGLE: (u32, u32) = (820, 680);
/// Margin around a panel's chart, px.
const MARGIN: u32 = 10;
/// Height of the x-axis label area, px.
const X_LABEL_AREA: u32 = 45;
/// Width of the y-axis label area, px.
const Y_LABEL_AREA: u32 = 80;
/// Height of the title, px.
const TITLE_HEIGHT: u32 = 40;
/// Height of one legend row, px.
const LEGEND_ROW: u32 = 24;

const FONT: &str = "sans-serif";

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type Drawn = Result<(), Box<dyn Error>>;

/// Who a series belongs to, which sets how it is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ink {
    /// The reference: black, dashed.
    Reference,
    /// A controller, by its palette index.
    Controller(usize),
    /// A controller's colour, dashed: a second quantity of the same case.
    Dashed(usize),
}

impl Ink {
    fn style(self) -> ShapeStyle {
        match self {
            Self::Reference => BLACK.stroke_width(2),
            Self::Controller(i) | Self::Dashed(i) => PALETTE[i % PALETTE.len()].stroke_width(2),
        }
    }

    /// Whether the line is dashed.
    fn dashed(self) -> bool {
        matches!(self, Self::Reference | Self::Dashed(_))
    }
}

/// A polyline to draw, in chart coordinates.
struct Series<const N: usize> {
    ink: Ink,
    points: Vec<[f64; N]>,
}

impl<const N: usize> Series<N> {
    /// The series, decimated with `key` (see [`decimate`]).
    fn new(ink: Ink, points: Vec<[f64; N]>, key: fn(usize, &[f64; N]) -> f64) -> Self {
        Self {
            ink,
            points: decimate(points, key),
        }
    }
}

/// Decimation key of time series: the value (keeps each bucket's extremes).
fn by_value(_: usize, p: &[f64; 2]) -> f64 {
    p[1]
}

/// Decimation key of tracks: the sample index (keeps each bucket's first and last sample).
fn by_index<const N: usize>(k: usize, _: &[f64; N]) -> f64 {
    k as f64
}

/// One 2-D chart.
struct Panel<'a> {
    /// Empty for none.
    caption: String,
    x_label: String,
    y_label: String,
    x_range: Range<f64>,
    /// Values, or decade exponents on a log axis.
    y_range: Range<f64>,
    y_log: bool,
    series: &'a [Series<2>],
    /// Points drawn as markers over the series (the paper's cells), in chart values.
    markers: Vec<([f64; 2], Mark)>,
}

/// How a marker is drawn: one shape per paper controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mark {
    /// The paper's U-model: an open circle.
    Circle,
    /// The paper's FLC: a triangle.
    Triangle,
    /// The paper's SMC: a cross.
    Cross,
}

impl Mark {
    /// The mark of a paper role (`u-model`, `flc`, `smc`).
    fn of_role(role: &str) -> Option<Self> {
        match role {
            "u-model" => Some(Self::Circle),
            "flc" => Some(Self::Triangle),
            "smc" => Some(Self::Cross),
            _ => None,
        }
    }
}

/// The paper's cells of tracked channel `channel` as markers on its running-MSE panel: each
/// printed value at its window's end (the running reading of a cell), scaled by `scale²`.
fn paper_markers(scenario: &Scenario, channel: usize, scale: f64) -> Vec<([f64; 2], Mark)> {
    let mut markers = Vec::new();
    for table in &scenario.tables {
        let Some(c) = table.channels.iter().position(|&ch| ch == channel) else {
            continue;
        };
        for (role, cells) in &table.paper {
            let Some(mark) = Mark::of_role(role) else {
                continue;
            };
            for (window, row) in table.windows_s.iter().zip(cells) {
                if let Some(value) = row.get(c) {
                    markers.push(([window[1], value * scale * scale], mark));
                }
            }
        }
    }
    markers
}

/// Fig. 6 (ROV) / Fig. 8 (USV): the top row has one panel per tracked channel with the
/// reference r(t) of the scenario and every run's output y(t); the second row has one panel
/// per tracked channel with every run's running MSE ([`metrics::running_mse`]) on a log axis,
/// and the paper's printed cells as markers at their windows' ends (○ U-model, △ FLC,
/// × SMC: a cell read as the running MSE at the window's end);
/// the bottom row has one panel per command channel with every run's command u(t) (runaway
/// commands clipped, and the caption says so).
/// Panels are lettered row by row as in the paper ((a)–(c) tracking and (d)–(f) MSE for the
/// ROV; (a)–(b) and (c)–(d) for the USV).
///
/// # Errors
///
/// [`ReportError::Output`] if the figure
/// cannot be drawn, [`ReportError::Io`] if it cannot be written.
pub fn tracking_and_mse(
    scenario: &Scenario,
    runs: &[RunResult],
    path: &Path,
) -> Result<(), ReportError> {
    let tracked = scenario.tracked();
    let names = signal_names(runs);
    let grid = reference_grid(scenario);
    let inks = controller_inks(scenario, runs);
    let mut tracking = Vec::with_capacity(tracked);
    let mut mse = Vec::with_capacity(tracked);
    for channel in 0..tracked {
        let scale = display_scale(names.get(channel).copied().unwrap_or_default());
        let reference = Record::channel(&grid.values, tracked, channel).map(|v| v * scale);
        let mut outputs = vec![time_series(
            Ink::Reference,
            &grid.times_s,
            reference,
            plottable,
        )];
        let mut errors = Vec::with_capacity(runs.len());
        for (run, &ink) in runs.iter().zip(&inks) {
            let record = &run.record;
            if channel < record.tracked {
                let output =
                    Record::channel(&record.output, record.measured, channel).map(|v| v * scale);
                outputs.push(time_series(ink, &record.time_s, output, plottable));
                let running = metrics::running_mse(record, channel)
                    .into_iter()
                    .map(|v| v * scale * scale);
                errors.push(time_series(ink, &record.time_s, running, log_plottable));
            }
        }
        tracking.push(outputs);
        mse.push(errors);
    }
    let commands = command_series(runs, &inks);
    let cols = tracked.max(commands.len());
    let mut panels = Vec::with_capacity(3 * cols);
    for (row, data) in [&tracking, &mse].into_iter().enumerate() {
        for (channel, series) in data.iter().enumerate() {
            let name = names.get(channel).copied().unwrap_or_default();
            let (symbol, unit) = symbol_and_unit(name, channel);
            let letter = panel_letter(row * tracked + channel);
            let values = series.iter().flat_map(|s| s.points.iter().map(|p| p[1]));
            let panel = if row == 0 {
                // The reference and the first sample of every run.
                let core = series.iter().flat_map(|s| {
                    let all = s.ink == Ink::Reference;
                    let take = if all { s.points.len() } else { 1 };
                    s.points.iter().take(take).map(|p| p[1])
                });
                let (y_range, clipped) = focused_range(values, core);
                Panel {
                    caption: format!(
                        "({letter}) {symbol}: reference and output{}",
                        clip_note(clipped)
                    ),
                    y_label: with_unit(&symbol, unit.as_deref()),
                    y_range,
                    y_log: false,
                    ..time_panel(scenario, series)
                }
            } else {
                let scale = display_scale(name);
                let markers = paper_markers(scenario, channel, scale);
                let note = if markers.is_empty() {
                    ""
                } else {
                    "; ○ △ × the paper's U-model, FLC, SMC"
                };
                let values = values.chain(markers.iter().map(|(p, _)| p[1]));
                Panel {
                    caption: format!("({letter}) {symbol}: running MSE{note}"),
                    y_label: with_unit(&format!("MSE of {symbol}"), squared(unit).as_deref()),
                    y_range: log_range(values),
                    y_log: true,
                    markers,
                    ..time_panel(scenario, series)
                }
            };
            panels.push(panel);
        }
        // Rows are `cols` wide: an empty panel pads a row with fewer channels.
        panels.extend((data.len()..cols).map(|_| time_panel(scenario, &[])));
    }
    let command_names = command_names(runs);
    for (c, (series, core)) in commands.iter().enumerate() {
        let name = command_names.get(c).copied().unwrap_or_default();
        let (symbol, unit) = symbol_and_unit(name, c);
        let values = series.iter().flat_map(|s| s.points.iter().map(|p| p[1]));
        let (y_range, clipped) = focused_range(values, core.iter().copied());
        panels.push(Panel {
            caption: format!(
                "({}) {symbol}: command{}",
                panel_letter(2 * cols + c),
                clip_note(clipped)
            ),
            y_label: with_unit(&symbol, unit.as_deref()),
            y_range,
            y_log: false,
            ..time_panel(scenario, series)
        });
    }
    let title = format!(
        "{}: tracking, running MSE and commands{}",
        scenario.name,
        paper_figure(scenario, "Fig. 6", "Fig. 8")
    );
    let legend = legend(Some("reference"), runs.iter().zip(inks));
    let rows = if commands.is_empty() { 2 } else { 3 };
    let size = grid_size(rows, cols, &legend);
    render(path, size, &title, &legend, |area| {
        draw_panels(area, rows, cols, &panels)
    })
}

/// The command channels of a set of runs, each name once, in the order the runs first give
/// them: controllers that command different things on one vehicle (the body demand, the
/// yaw moment too, the thruster forces) share the channels they have in common.
pub fn command_names(runs: &[RunResult]) -> Vec<&'static str> {
    let mut names: Vec<&'static str> = Vec::new();
    for run in runs {
        for name in run.record.command_names {
            if !names.contains(name) {
                names.push(*name);
            }
        }
    }
    names
}

/// The index of command channel `name` in `run`'s record, if it has one.
pub fn command_index(run: &RunResult, name: &str) -> Option<usize> {
    run.record.command_names.iter().position(|n| *n == name)
}

/// Per command channel ([`command_names`]): the command u(t) of every run that has it, and
/// the values the panel's range focuses on — those of the runs whose peak |u| is at most
/// [`RUNAWAY_FACTOR`] times the median run's, so that a runaway command does not set the
/// scale of the others (it is clipped, and the caption says so).
fn command_series(runs: &[RunResult], inks: &[Ink]) -> Vec<(Vec<Series<2>>, Vec<f64>)> {
    command_names(runs)
        .into_iter()
        .map(|name| {
            let scale = display_scale(name);
            let channel = |run: &RunResult| {
                command_index(run, name).map_or_else(Vec::new, |c| {
                    Record::channel(&run.record.command, run.record.commands, c)
                        .map(|u| u * scale)
                        .collect::<Vec<_>>()
                })
            };
            let series: Vec<Series<2>> = runs
                .iter()
                .zip(inks)
                .filter(|(run, _)| command_index(run, name).is_some())
                .map(|(run, &ink)| {
                    time_series(ink, &run.record.time_s, channel(run).into_iter(), plottable)
                })
                .collect();
            let peak = |run: &RunResult| {
                channel(run)
                    .iter()
                    .filter(|u| u.is_finite())
                    .fold(0.0_f64, |m, u| m.max(u.abs()))
            };
            let mut peaks: Vec<f64> = runs
                .iter()
                .filter(|run| command_index(run, name).is_some())
                .map(peak)
                .collect();
            peaks.sort_by(f64::total_cmp);
            let median = peaks.get(peaks.len() / 2).copied().unwrap_or(0.0);
            let core = runs
                .iter()
                .filter(|run| peak(run) <= RUNAWAY_FACTOR * median)
                .flat_map(channel)
                .collect();
            (series, core)
        })
        .collect()
}

/// Fig. 7: the ROV's 3-D trajectory (x north, y east, z down: NED) of every run, with the
/// reference path from the first run's start through the waypoints (the reference at each
/// time of the schedules, marked ●). The vertical axis shows z increasing downwards, so the
/// vehicle dives down the page.
///
/// # Errors
///
/// [`ReportError::Output`] if the plant has
/// no x, y and z signals or the figure cannot be drawn, [`ReportError::Io`] if it cannot be
/// written.
pub fn trajectory_3d(
    scenario: &Scenario,
    runs: &[RunResult],
    path: &Path,
) -> Result<(), ReportError> {
    let names = signal_names(runs);
    let index = |name: &str| names.iter().position(|n| *n == name);
    let (Some(x), Some(y), Some(z)) = (index("x_m"), index("y_m"), index("z_m")) else {
        return Err(output_error(path, "the plant has no x, y and z signals"));
    };
    // Chart coordinates (x, −z, y): the chart's vertical axis points up, so z points down.
    let to_chart = |p: [f64; 3]| [p[0], -p[2], p[1]];
    let inks = controller_inks(scenario, runs);
    let tracks: Vec<Series<3>> = runs
        .iter()
        .zip(&inks)
        .map(|(run, &ink)| {
            let points = measured_points(&run.record, [x, y, z])
                .map(to_chart)
                .collect();
            Series::new(ink, points, by_index)
        })
        .collect();
    let start = tracks.iter().find_map(|s| s.points.first().copied());
    let tracked = scenario.tracked();
    let mut waypoints: Vec<[f64; 3]> = start.into_iter().collect();
    if x.max(y).max(z) < tracked {
        let reference = Reference::new(&scenario.reference);
        let mut times: Vec<f64> = [x, y, z]
            .iter()
            .filter_map(|&i| scenario.reference.channels.get(i))
            .flat_map(|schedule| schedule.times_s.iter().copied())
            .collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        let mut r = vec![0.0; tracked];
        for t in times {
            reference.at(t, &mut r);
            let point = to_chart([r[x], r[y], r[z]]);
            if point.iter().all(|v| plottable(*v)) && waypoints.last() != Some(&point) {
                waypoints.push(point);
            }
        }
    }
    let mut series = vec![Series::new(Ink::Reference, waypoints.clone(), by_index)];
    series.extend(tracks);
    let mut clipped = false;
    let ranges = [0, 1, 2].map(|axis| {
        let values = series.iter().flat_map(|s| s.points.iter().map(|p| p[axis]));
        let (range, cut) = focused_range(values, waypoints.iter().map(|p| p[axis]));
        clipped |= cut;
        range
    });
    let title = format!(
        "{}: 3-D trajectory{}{}",
        scenario.name,
        paper_figure(scenario, "Fig. 7", ""),
        clip_note(clipped)
    );
    let legend = legend(Some("reference (waypoints ●)"), runs.iter().zip(inks));
    render(path, SINGLE, &title, &legend, |area| {
        draw_trajectory(area, ranges, &series, &waypoints)
    })
}

/// Fig. 9: the x–y track of every run as a plan view, north up (y east across the page, x
/// north up it; equal scales on both axes), with the reference track: the reference (x, y)
/// for a plant that tracks them (the ROV), or the
/// dead reckoning of the reference heading and surge speed (ẋ = u_r cos ψ_r,
/// ẏ = u_r sin ψ_r, no sway) from the first run's start for the USVs.
///
/// # Errors
///
/// [`ReportError::Output`] if the plant has
/// no x and y signals or the figure cannot be drawn, [`ReportError::Io`] if it cannot be
/// written.
pub fn track_xy(scenario: &Scenario, runs: &[RunResult], path: &Path) -> Result<(), ReportError> {
    let names = signal_names(runs);
    let index = |name: &str| names.iter().position(|n| *n == name);
    let (Some(x), Some(y)) = (index("x_m"), index("y_m")) else {
        return Err(output_error(path, "the plant has no x and y signals"));
    };
    let inks = controller_inks(scenario, runs);
    let tracks: Vec<Series<2>> = runs
        .iter()
        .zip(&inks)
        .map(|(run, &ink)| {
            // Plan view, north up: east across, north up the page.
            let points = measured_points(&run.record, [y, x]).collect();
            Series::new(ink, points, by_index)
        })
        .collect();
    let starts: Vec<[f64; 2]> = tracks
        .iter()
        .filter_map(|s| s.points.first().copied())
        .collect();
    let tracked = scenario.tracked();
    let grid = reference_grid(scenario);
    let rows = grid.values.chunks_exact(tracked);
    let heading_and_speed = index("psi_rad")
        .zip(index("u_mps"))
        .filter(|(psi, u)| (*psi).max(*u) < tracked);
    let reference: Vec<[f64; 2]> = if x.max(y) < tracked {
        rows.map(|r| [r[y], r[x]]).collect()
    } else if let Some((psi, u)) = heading_and_speed {
        let mut position = starts.first().copied().unwrap_or([0.0; 2]);
        let mut previous_t = 0.0;
        grid.times_s
            .iter()
            .zip(rows)
            .map(|(&t, r)| {
                let dt = t - previous_t;
                previous_t = t;
                position[0] += dt * r[u] * r[psi].sin();
                position[1] += dt * r[u] * r[psi].cos();
                position
            })
            .collect()
    } else {
        Vec::new()
    };
    let reference = reference
        .into_iter()
        .filter(|p| p.iter().all(|v| plottable(*v)))
        .collect();
    let mut series = vec![Series::new(Ink::Reference, reference, by_index)];
    series.extend(tracks);
    let legend = legend(Some("reference track"), runs.iter().zip(inks));
    // The plotting area as `render` and `draw_panel` lay it out: below the title and the
    // legend, inside the margins and the label areas.
    let header = TITLE_HEIGHT + legend_height(legend_rows(&legend, SINGLE.0).len());
    let plot_px = (
        f64::from(SINGLE.0.saturating_sub(4 * MARGIN + Y_LABEL_AREA).max(1)),
        f64::from(
            SINGLE
                .1
                .saturating_sub(header + 2 * MARGIN + X_LABEL_AREA)
                .max(1),
        ),
    );
    let [(x_range, x_clipped), (y_range, y_clipped)] = [0, 1].map(|axis| {
        let values = series.iter().flat_map(|s| s.points.iter().map(|p| p[axis]));
        let core = series[0].points.iter().chain(&starts).map(|p| p[axis]);
        focused_range(values, core)
    });
    let (x_range, y_range) = equal_aspect(x_range, y_range, plot_px);
    let title = format!(
        "{}: x–y track{}{}",
        scenario.name,
        paper_figure(scenario, "", "Fig. 9"),
        clip_note(x_clipped || y_clipped)
    );
    let panel = Panel {
        caption: String::new(),
        x_label: "y, east (m)".into(),
        y_label: "x, north (m)".into(),
        x_range,
        y_range,
        y_log: false,
        series: &series,
        markers: Vec::new(),
    };
    render(path, SINGLE, &title, &legend, |area| {
        draw_panel(area, &panel)
    })
}

/// Figs. 10–11: the normalised nLMS step μ‖Φ‖² of each output row of the U-model over time
/// (one panel per tracked channel, linear axis), against the bound μ‖Φ‖² < 2 under which
/// a noise-free update never moves the parameters away from the true ones (Eq. 58) and the
/// robustness bound μ ≤ η = 1/‖Φ‖² of Eq. 42 (μ‖Φ‖² ≤ 1), for the runs that adapt (runs
/// whose learning rate is not all zero); the title says so when no run adapts. The paper
/// plots μ itself, whose size depends on the regressor's units.
///
/// # Errors
///
/// [`ReportError::Output`] if the figure
/// cannot be drawn, [`ReportError::Io`] if it cannot be written.
pub fn learning_rates(
    scenario: &Scenario,
    runs: &[RunResult],
    path: &Path,
) -> Result<(), ReportError> {
    let tracked = scenario.tracked();
    let names = signal_names(runs);
    let inks = controller_inks(scenario, runs);
    let adaptive: Vec<(&RunResult, Ink)> = runs
        .iter()
        .zip(inks)
        .filter(|(run, _)| {
            let mu = &run.record.learning_rate;
            mu.iter().any(|mu| mu.is_finite() && *mu != 0.0)
        })
        .collect();
    let bounds = |bound: f64| {
        Series::new(
            Ink::Reference,
            vec![[0.0, bound], [scenario.duration_s, bound]],
            by_index,
        )
    };
    let series: Vec<Vec<Series<2>>> = (0..tracked)
        .map(|row| {
            let mut series = vec![bounds(2.0), bounds(1.0)];
            series.extend(
                adaptive
                    .iter()
                    .filter(|(run, _)| row < run.record.tracked)
                    .map(|(run, ink)| {
                        let record = &run.record;
                        let step = Record::channel(&record.learning_rate, record.tracked, row)
                            .zip(Record::channel(
                                &record.regressor_norm_sq,
                                record.tracked,
                                row,
                            ))
                            .map(|(mu, norm_sq)| mu * norm_sq);
                        time_series(*ink, &record.time_s, step, plottable)
                    }),
            );
            series
        })
        .collect();
    let panels: Vec<Panel> = series
        .iter()
        .enumerate()
        .map(|(row, series)| {
            let name = names.get(row).copied().unwrap_or_default();
            let (symbol, _) = symbol_and_unit(name, row);
            let values = series.iter().flat_map(|s| s.points.iter().map(|p| p[1]));
            Panel {
                caption: format!("({}) row {} ({symbol})", panel_letter(row), row + 1),
                y_label: "μ‖Φ‖² (dimensionless)".into(),
                y_range: linear_range(values.chain([0.0]), 0.05),
                ..time_panel(scenario, series)
            }
        })
        .collect();
    let title = format!(
        "{}: normalised nLMS step μ‖Φ‖² per output row{}{}",
        scenario.name,
        paper_figure(scenario, "Fig. 10", "Fig. 11"),
        if adaptive.is_empty() {
            " — no run adapts"
        } else {
            ""
        }
    );
    let legend = legend(
        Some("bounds: 2 (Eq. 58), 1 (Eq. 42, μ = η)"),
        adaptive.iter().copied(),
    );
    let size = grid_size(1, tracked, &legend);
    render(path, size, &title, &legend, |area| {
        draw_panels(area, 1, tracked, &panels)
    })
}

/// The energy study of Section III (`umv_sim::energy`): per step rule, one panel with both
/// sides of Eq. 42 over the updates, LHS = ‖θ̃_{M+1}‖² + Σ μ e_a² (solid) and
/// RHS = ‖θ̃_0‖² + Σ μ d² (dashed), in the rule's colour; a last panel with every rule's
/// parameter-error energy ‖θ̃_k‖² on a log axis. Update 0 is the start, where both sides and
/// ‖θ̃‖² equal ‖θ̃_0‖².
///
/// # Errors
///
/// [`ReportError::Output`] if the figure cannot be drawn, [`ReportError::Io`] if it cannot be
/// written.
pub fn energy_eq42(study: &EnergyStudy, path: &Path) -> Result<(), ReportError> {
    let samples = |case: &EnergyCase| -> Vec<f64> {
        std::iter::once(0.0)
            .chain(case.points.iter().map(|p| p.sample as f64))
            .collect()
    };
    let with_start = |case: &EnergyCase, value: fn(&EnergyPoint) -> f64| -> Vec<f64> {
        std::iter::once(case.initial_error_energy)
            .chain(case.points.iter().map(value))
            .collect()
    };
    let sides: Vec<Vec<Series<2>>> = study
        .cases
        .iter()
        .enumerate()
        .map(|(i, case)| {
            let k = samples(case);
            vec![
                time_series(
                    Ink::Controller(i),
                    &k,
                    with_start(case, |p| p.lhs).into_iter(),
                    plottable,
                ),
                time_series(
                    Ink::Dashed(i),
                    &k,
                    with_start(case, |p| p.rhs).into_iter(),
                    plottable,
                ),
            ]
        })
        .collect();
    let errors: Vec<Series<2>> = study
        .cases
        .iter()
        .enumerate()
        .map(|(i, case)| {
            let k = samples(case);
            let values = with_start(case, |p| p.error_energy);
            time_series(Ink::Controller(i), &k, values.into_iter(), log_plottable)
        })
        .collect();
    let last = study
        .cases
        .iter()
        .filter_map(|case| case.last().map(|p| p.sample as f64))
        .fold(1.0, f64::max);
    let mut panels: Vec<Panel> = study
        .cases
        .iter()
        .zip(&sides)
        .enumerate()
        .map(|(i, (case, series))| {
            let values = series.iter().flat_map(|s| s.points.iter().map(|p| p[1]));
            // Where the two sides stay within 0.1 % of each other the dashed line hides
            // under the solid one: the caption says so.
            let coincide = case
                .points
                .iter()
                .all(|p| (p.lhs - p.rhs).abs() <= 1e-3 * p.rhs.abs());
            Panel {
                caption: format!(
                    "({}) {}{}",
                    panel_letter(i),
                    case.name,
                    if coincide { ": the sides coincide" } else { "" }
                ),
                x_label: "update k (samples)".into(),
                y_label: "LHS, RHS of Eq. 42 (dimensionless)".into(),
                x_range: linear_range([0.0, last], 0.0),
                y_range: linear_range(values.chain([0.0]), 0.05),
                y_log: false,
                series,
                markers: Vec::new(),
            }
        })
        .collect();
    let values = errors.iter().flat_map(|s| s.points.iter().map(|p| p[1]));
    panels.push(Panel {
        caption: format!(
            "({}) parameter error ‖θ̃_k‖²",
            panel_letter(study.cases.len())
        ),
        x_label: "update k (samples)".into(),
        y_label: "‖θ* − θ_k‖² (dimensionless)".into(),
        x_range: linear_range([0.0, last], 0.0),
        y_range: log_range(values),
        y_log: true,
        series: &errors,
        markers: Vec::new(),
    });
    let legend: Vec<(String, Ink)> = study
        .cases
        .iter()
        .enumerate()
        .flat_map(|(i, case)| {
            [
                (format!("{}: LHS", case.name), Ink::Controller(i)),
                (format!("{}: RHS", case.name), Ink::Dashed(i)),
            ]
        })
        .collect();
    let cols = 2;
    let rows = panels.len().div_ceil(cols);
    let title = "Eq. 42 on a known U-model: LHS ‖θ̃ₖ₊₁‖² + Σμeₐ² against RHS ‖θ̃₀‖² + Σμd²";
    let size = grid_size(rows, cols, &legend);
    render(path, size, title, &legend, |area| {
        draw_panels(area, rows, cols, &panels)
    })
}

/// One output of an identification's held-out part, for [`held_out_predictions`].
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOut<'a> {
    /// The output's log column name, e.g. `psi_rad` (symbol and unit are read from it).
    pub name: &'a str,
    /// The model's horizon for this output, s.
    pub horizon_s: f64,
    /// The times t_{k+H} of the predicted samples, s.
    pub times_s: &'a [f64],
    /// The logged y_{k+H}, in the column's units (an angle in rad is drawn in degrees).
    pub measured: Vec<f64>,
    /// The U-model's prediction of it, made at sample k.
    pub umodel: Vec<f64>,
    /// The ARX baseline's prediction of it.
    pub arx: Vec<f64>,
}

/// For `umv identify`: per output, the held-out part of the log (black) with the U-model's
/// and the ARX baseline's predictions of each sample from H samples earlier, over time.
///
/// # Errors
///
/// [`ReportError::Output`] if the figure cannot be drawn, [`ReportError::Io`] if it cannot be
/// written.
pub fn held_out_predictions(
    title: &str,
    outputs: &[HeldOut<'_>],
    path: &Path,
) -> Result<(), ReportError> {
    let series: Vec<Vec<Series<2>>> = outputs
        .iter()
        .map(|output| {
            [
                (Ink::Controller(1), &output.arx),
                (Ink::Controller(0), &output.umodel),
                (Ink::Reference, &output.measured),
            ]
            .into_iter()
            .map(|(ink, values)| {
                let scale = display_scale(output.name);
                time_series(
                    ink,
                    output.times_s,
                    values.iter().map(|v| v * scale),
                    plottable,
                )
            })
            .collect()
        })
        .collect();
    let panels: Vec<Panel> = outputs
        .iter()
        .zip(&series)
        .enumerate()
        .map(|(i, (output, series))| {
            let (symbol, unit) = symbol_and_unit(output.name, i);
            let values = series.iter().flat_map(|s| s.points.iter().map(|p| p[1]));
            let times = output.times_s.iter().copied();
            Panel {
                caption: format!(
                    "({}) {symbol}, predicted {} s ahead",
                    panel_letter(i),
                    crate::log::seconds(output.horizon_s)
                ),
                x_label: "t (s)".into(),
                y_label: with_unit(&symbol, unit.as_deref()),
                x_range: linear_range(times, 0.0),
                y_range: linear_range(values, 0.05),
                y_log: false,
                series,
                markers: Vec::new(),
            }
        })
        .collect();
    let legend = vec![
        ("measured (held out)".to_string(), Ink::Reference),
        ("U-model".to_string(), Ink::Controller(0)),
        ("ARX, same orders".to_string(), Ink::Controller(1)),
    ];
    let size = grid_size(1, outputs.len(), &legend);
    render(path, size, title, &legend, |area| {
        draw_panels(area, 1, outputs.len(), &panels)
    })
}

/// For Monte Carlo sweeps: a box plot of a metric per controller (box: quartiles; line:
/// median; whiskers: the most extreme samples within 1.5 interquartile ranges of the box;
/// circles: the samples beyond). The i-th entry of `samples` gets the i-th colour, as the
/// i-th controller of a scenario does in the other figures: pass them in the scenario's
/// order. Non-finite samples (failed runs) are not drawn and are counted under each box.
/// `metric_name` labels the y axis and should carry the unit, e.g. "MSE of x (m²)".
///
/// # Errors
///
/// [`ReportError::Output`] if the figure cannot be drawn, [`ReportError::Io`] if it cannot be
/// written.
pub fn distribution(
    title: &str,
    metric_name: &str,
    samples: &[(String, Vec<f64>)],
    path: &Path,
) -> Result<(), ReportError> {
    let legend: Vec<(String, Ink)> = samples
        .iter()
        .enumerate()
        .map(|(i, (name, _))| (name.clone(), Ink::Controller(i)))
        .collect();
    let boxes: Vec<BoxSummary> = samples.iter().map(|(_, v)| BoxSummary::new(v)).collect();
    let y_range = linear_range(boxes.iter().flat_map(|b| b.sorted.iter().copied()), 0.05);
    let labels = BoxLabels::new(samples, &boxes);
    let size = (SINGLE.0, SINGLE.1 + labels.area_height);
    render(path, size, title, &legend, |area| {
        draw_boxes(area, metric_name, &labels, &boxes, y_range)
    })
}

/// The names under the boxes of [`distribution`], written vertically so that a dozen
/// controllers do not overlap, and the height they need.
struct BoxLabels {
    /// One label per box: the name, with the sample count when the counts differ and the
    /// number of non-finite samples when there are any.
    names: Vec<String>,
    /// The axis description: the common sample count, when there is one.
    axis: String,
    /// Height of the label area, px.
    area_height: u32,
}

impl BoxLabels {
    /// Approximate width of one character of the label font, px.
    const CHAR_WIDTH: u32 = 7;

    fn new(samples: &[(String, Vec<f64>)], boxes: &[BoxSummary]) -> Self {
        let first = boxes.first().map_or(0, |b| b.sorted.len());
        let common = boxes.iter().all(|b| b.sorted.len() == first);
        let names: Vec<String> = samples
            .iter()
            .zip(boxes)
            .map(|((name, _), b)| {
                let mut notes = Vec::new();
                if !common {
                    notes.push(format!("n = {}", b.sorted.len()));
                }
                if b.non_finite > 0 {
                    notes.push(format!("{} non-finite", b.non_finite));
                }
                if notes.is_empty() {
                    name.clone()
                } else {
                    format!("{name} ({})", notes.join(", "))
                }
            })
            .collect();
        let axis = if common {
            format!("n = {first} finite samples per box")
        } else {
            String::new()
        };
        let longest = names.iter().map(|n| n.chars().count()).max().unwrap_or(0);
        let area_height = Self::CHAR_WIDTH * u32::try_from(longest).unwrap_or(u32::MAX / 16) + 36;
        Self {
            names,
            axis,
            area_height: area_height.min(SINGLE.1),
        }
    }
}

/// Renders a figure: white page, title, legend strip, then `draw` on the rest; writes the
/// SVG atomically.
fn render(
    path: &Path,
    size: (u32, u32),
    title: &str,
    legend: &[(String, Ink)],
    draw: impl FnOnce(&Area<'_>) -> Drawn,
) -> Result<(), ReportError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let drawn: Drawn = (|| {
            root.fill(&WHITE)?;
            let (heading, body) = root.split_vertically(TITLE_HEIGHT);
            let centred = TextStyle::from((FONT, 24)).pos(Pos::new(HPos::Center, VPos::Center));
            let middle = ((size.0 / 2) as i32, (TITLE_HEIGHT / 2) as i32);
            heading.draw(&Text::new(title, middle, centred))?;
            let rows = legend_rows(legend, size.0);
            let (strip, body) = body.split_vertically(legend_height(rows.len()));
            draw_legend(&strip, &rows)?;
            draw(&body)?;
            root.present()?;
            Ok(())
        })();
        drawn.map_err(|err| output_error(path, &err.to_string()))?;
    }
    write_atomic(path, svg.as_bytes())
}

fn output_error(path: &Path, reason: &str) -> ReportError {
    ReportError::Output {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// Width of a legend entry, px: the line sample, its label and a gap.
fn legend_entry_width(label: &str) -> u32 {
    // About 0.6 em per character of a sans-serif font at 13 px (size 16 in plotters' units).
    let label_px = (label.chars().count() as u32).saturating_mul(8);
    36 + label_px + 24
}

/// The legend entries in rows that fit `width` (an entry wider than the figure gets a row).
fn legend_rows(legend: &[(String, Ink)], width: u32) -> Vec<&[(String, Ink)]> {
    let mut rows = Vec::new();
    let (mut start, mut used) = (0, 0u32);
    for (i, (label, _)) in legend.iter().enumerate() {
        let entry = legend_entry_width(label);
        if i > start && used.saturating_add(entry) > width.saturating_sub(20) {
            rows.push(&legend[start..i]);
            (start, used) = (i, 0);
        }
        used = used.saturating_add(entry);
    }
    if start < legend.len() {
        rows.push(&legend[start..]);
    }
    rows
}

/// Height of a legend strip of `rows` rows (one row's height when empty, so that every
/// figure has the same header).
fn legend_height(rows: usize) -> u32 {
    rows.max(1) as u32 * LEGEND_ROW + 6
}

/// The legend strip: a line sample and a label per entry, each row centred.
fn draw_legend(strip: &Area<'_>, rows: &[&[(String, Ink)]]) -> Drawn {
    let width = strip.dim_in_pixel().0;
    let label_style = TextStyle::from((FONT, 16)).pos(Pos::new(HPos::Left, VPos::Center));
    for (row, entries) in rows.iter().enumerate() {
        let y = (row as u32 * LEGEND_ROW + LEGEND_ROW / 2) as i32;
        let total: u32 = entries.iter().map(|(l, _)| legend_entry_width(l)).sum();
        let mut x = (width.saturating_sub(total) / 2) as i32;
        for (label, ink) in entries.iter() {
            let sample = vec![(x, y), (x + 28, y)];
            if ink.dashed() {
                strip.draw(&DashedPathElement::new(sample, 6, 4, ink.style()))?;
            } else {
                strip.draw(&PathElement::new(sample, ink.style()))?;
            }
            strip.draw(&Text::new(label.as_str(), (x + 36, y), label_style.clone()))?;
            x = x.saturating_add(legend_entry_width(label) as i32);
        }
    }
    Ok(())
}

/// The legend entries: the reference (if drawn), then every run.
fn legend<'a>(
    reference: Option<&str>,
    runs: impl IntoIterator<Item = (&'a RunResult, Ink)>,
) -> Vec<(String, Ink)> {
    reference
        .map(|label| (label.to_string(), Ink::Reference))
        .into_iter()
        .chain(
            runs.into_iter()
                .map(|(run, ink)| (run.controller.clone(), ink)),
        )
        .collect()
}

/// Figure size for a grid of panels under the title and the legend.
fn grid_size(rows: usize, cols: usize, legend: &[(String, Ink)]) -> (u32, u32) {
    let width = PANEL.0 * cols.max(1) as u32;
    let header = TITLE_HEIGHT + legend_height(legend_rows(legend, width).len());
    (width, PANEL.1 * rows.max(1) as u32 + header)
}

/// A panel over the scenario's duration (every field but the y axis and caption set).
fn time_panel<'a>(scenario: &Scenario, series: &'a [Series<2>]) -> Panel<'a> {
    Panel {
        caption: String::new(),
        x_label: "t (s)".into(),
        y_label: String::new(),
        x_range: linear_range([0.0, scenario.duration_s], 0.0),
        y_range: 0.0..1.0,
        y_log: false,
        series,
        markers: Vec::new(),
    }
}

fn draw_panels(area: &Area<'_>, rows: usize, cols: usize, panels: &[Panel<'_>]) -> Drawn {
    for (cell, panel) in area.split_evenly((rows, cols.max(1))).iter().zip(panels) {
        draw_panel(cell, panel)?;
    }
    Ok(())
}

/// Draws a 2-D panel. A log axis is drawn as a linear axis of log₁₀ values labelled 10ⁿ
/// (plotters' own log axis drops its ticks below 10⁻¹⁶, where learning rates go).
fn draw_panel(area: &Area<'_>, panel: &Panel<'_>) -> Drawn {
    let logarithms: Vec<Series<2>>;
    let (series, y_labels) = if panel.y_log {
        logarithms = panel
            .series
            .iter()
            .map(|s| Series {
                ink: s.ink,
                points: s.points.iter().map(|&[t, v]| [t, v.log10()]).collect(),
            })
            .collect();
        // One label per decade, at most 7: the ticks stay on whole exponents.
        let decades = (panel.y_range.end - panel.y_range.start).round() as usize;
        (&logarithms[..], decades.clamp(1, 6) + 1)
    } else {
        (panel.series, 6)
    };
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(MARGIN)
        .margin_right(3 * MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    if !panel.caption.is_empty() {
        builder.caption(&panel.caption, (FONT, 18));
    }
    let mut chart = builder.build_cartesian_2d(panel.x_range.clone(), panel.y_range.clone())?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(WHITE)
        .x_labels(6)
        .y_labels(y_labels);
    if panel.y_log {
        mesh.y_label_formatter(&power_of_ten);
    }
    mesh.draw()?;
    let bounds = [panel.x_range.clone(), panel.y_range.clone()];
    draw_lines(&mut chart, series, &bounds, |[x, y]| (x, y))?;
    let style = BLACK.stroke_width(2);
    for &([x, value], mark) in &panel.markers {
        let y = if panel.y_log { value.log10() } else { value };
        let inside = |v: f64, range: &Range<f64>| v >= range.start && v <= range.end;
        if !(inside(x, &bounds[0]) && inside(y, &bounds[1])) {
            continue;
        }
        match mark {
            Mark::Circle => chart.draw_series(std::iter::once(Circle::new((x, y), 5, style)))?,
            Mark::Triangle => {
                chart.draw_series(std::iter::once(TriangleMarker::new((x, y), 6, style)))?
            }
            Mark::Cross => chart.draw_series(std::iter::once(Cross::new((x, y), 5, style)))?,
        };
    }
    Ok(())
}

/// Draws every series clipped to `bounds` and thinned to whole pixels ([`thin`]): the runs
/// first, the reference on top. `coord` maps a point to the chart's coordinates.
fn draw_lines<CT, const N: usize>(
    chart: &mut ChartContext<'_, SVGBackend<'_>, CT>,
    series: &[Series<N>],
    bounds: &[Range<f64>; N],
    coord: fn([f64; N]) -> CT::From,
) -> Drawn
where
    CT: CoordTranslate,
    CT::From: Clone + 'static,
{
    let runs = series.iter().filter(|s| s.ink != Ink::Reference);
    let reference = series.iter().filter(|s| s.ink == Ink::Reference);
    for s in runs.chain(reference) {
        for piece in clip(&s.points, bounds) {
            let piece = thin(piece, |p| chart.as_coord_spec().translate(&coord(*p)));
            let points = piece.into_iter().map(coord);
            let style = s.ink.style();
            if s.ink.dashed() {
                chart.draw_series(DashedLineSeries::new(points, 6, 4, style))?;
            } else {
                chart.draw_series(LineSeries::new(points, style))?;
            }
        }
    }
    Ok(())
}

/// The 3-D chart: `series` and `waypoints` in chart coordinates (x, −z, y), within `ranges`.
fn draw_trajectory(
    area: &Area<'_>,
    ranges: [Range<f64>; 3],
    series: &[Series<3>],
    waypoints: &[[f64; 3]],
) -> Drawn {
    let [x, minus_z, y] = ranges.clone();
    let mut chart = ChartBuilder::on(area).margin(30).build_cartesian_3d(
        x.clone(),
        minus_z.clone(),
        y.clone(),
    )?;
    chart.with_projection(|mut projection| {
        projection.yaw = 1.1;
        projection.pitch = 0.35;
        projection.scale = 0.8;
        projection.into_matrix()
    });
    let format = |range: &Range<f64>, sign: f64| {
        let decimals = (1.0 - (range.end - range.start).log10().floor()).clamp(0.0, 6.0) as usize;
        move |v: &f64| format!("{:.*}", decimals, sign * v + 0.0)
    };
    let (x_format, depth_format, y_format) =
        (format(&x, 1.0), format(&minus_z, -1.0), format(&y, 1.0));
    chart
        .configure_axes()
        .label_style((FONT, 14))
        .x_formatter(&x_format)
        .y_formatter(&depth_format)
        .z_formatter(&y_format)
        .max_light_lines(0)
        .x_labels(6)
        .y_labels(5)
        .z_labels(6)
        .draw()?;
    // Axis titles beside the edges plotters puts the tick labels on for this projection
    // (seen from the north-east, the start (x, y) = (0, 0) at the back; the edges follow
    // from the yaw).
    let desc = TextStyle::from((FONT, 17)).pos(Pos::new(HPos::Center, VPos::Center));
    let at = |r: &Range<f64>, f: f64| r.start + f * (r.end - r.start);
    let labels = [
        (
            "x, north (m)",
            [at(&x, 0.5), at(&minus_z, 0.0), at(&y, 1.45)],
        ),
        (
            "y, east (m)",
            [at(&x, 1.45), at(&minus_z, 0.0), at(&y, 0.5)],
        ),
        (
            "z, down (m)",
            [at(&x, 1.0), at(&minus_z, 1.12), at(&y, 0.0)],
        ),
    ];
    for (text, [a, b, c]) in labels {
        chart.draw_series(std::iter::once(Text::new(text, (a, b, c), desc.clone())))?;
    }
    draw_lines(&mut chart, series, &ranges, |[a, b, c]| (a, b, c))?;
    let inside = |p: &&[f64; 3]| p.iter().zip(&ranges).all(|(v, r)| r.contains(v));
    chart.draw_series(
        waypoints
            .iter()
            .filter(inside)
            .map(|&[a, b, c]| Circle::new((a, b, c), 5, BLACK.filled())),
    )?;
    Ok(())
}

/// Order statistics of one controller's samples for a box plot.
struct BoxSummary {
    /// The drawable samples, ascending.
    sorted: Vec<f64>,
    /// How many samples were not drawable (non-finite).
    non_finite: usize,
}

impl BoxSummary {
    fn new(samples: &[f64]) -> Self {
        let mut sorted: Vec<f64> = samples.iter().copied().filter(|v| plottable(*v)).collect();
        sorted.sort_by(f64::total_cmp);
        Self {
            non_finite: samples.len() - sorted.len(),
            sorted,
        }
    }

    /// The `p`-quantile (0 ≤ p ≤ 1) of [`crate::quantile`]; `None` when empty.
    fn quantile(&self, p: f64) -> Option<f64> {
        (!self.sorted.is_empty()).then(|| crate::quantile::quantile(&self.sorted, p))
    }
}

/// The box plot: one box per controller at x = 0, 1, …, named underneath.
fn draw_boxes(
    area: &Area<'_>,
    metric_name: &str,
    labels: &BoxLabels,
    boxes: &[BoxSummary],
    y_range: Range<f64>,
) -> Drawn {
    let count = boxes.len().max(1);
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .margin_right(3 * MARGIN)
        .x_label_area_size(labels.area_height)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(-0.5..count as f64 - 0.5, y_range.clone())?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_desc(labels.axis.as_str())
        .y_desc(metric_name)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(WHITE)
        .draw()?;
    let name_style = TextStyle::from((FONT, 15))
        .transform(FontTransform::Rotate90)
        .pos(Pos::new(HPos::Left, VPos::Center));
    chart.draw_series(labels.names.iter().enumerate().map(|(i, label)| {
        EmptyElement::at((i as f64, y_range.start))
            + Text::new(label.clone(), (0, 8), name_style.clone())
    }))?;
    let half = 0.25;
    for (i, summary) in boxes.iter().enumerate() {
        let quartiles = [0.25, 0.5, 0.75].map(|p| summary.quantile(p));
        let [Some(q1), Some(median), Some(q3)] = quartiles else {
            continue;
        };
        let colour = PALETTE[i % PALETTE.len()];
        let (x, iqr) = (i as f64, q3 - q1);
        let within = |v: &&f64| **v >= q1 - 1.5 * iqr && **v <= q3 + 1.5 * iqr;
        let low = summary.sorted.iter().find(within).copied().unwrap_or(q1);
        let high = summary
            .sorted
            .iter()
            .rev()
            .find(within)
            .copied()
            .unwrap_or(q3);
        let line = colour.stroke_width(2);
        chart.draw_series([
            Rectangle::new([(x - half, q1), (x + half, q3)], colour.mix(0.25).filled()),
            Rectangle::new([(x - half, q1), (x + half, q3)], line),
        ])?;
        chart.draw_series([
            PathElement::new(
                vec![(x - half, median), (x + half, median)],
                BLACK.stroke_width(3),
            ),
            PathElement::new(vec![(x, q3), (x, high)], line),
            PathElement::new(vec![(x, q1), (x, low)], line),
            PathElement::new(vec![(x - half / 2.0, high), (x + half / 2.0, high)], line),
            PathElement::new(vec![(x - half / 2.0, low), (x + half / 2.0, low)], line),
        ])?;
        chart.draw_series(
            summary
                .sorted
                .iter()
                .filter(|v| !within(v))
                .map(|&v| Circle::new((x, v), 4, colour.stroke_width(2))),
        )?;
    }
    Ok(())
}

/// Whether a value can be drawn on a linear axis.
fn plottable(v: f64) -> bool {
    v.is_finite() && v.abs() <= PLOT_LIMIT
}

/// Whether a value can be drawn on a log axis.
fn log_plottable(v: f64) -> bool {
    plottable(v) && v >= 1.0 / PLOT_LIMIT
}

/// The drawable samples `(t, v)` of a time series, decimated.
fn time_series(
    ink: Ink,
    times_s: &[f64],
    values: impl Iterator<Item = f64>,
    keep: fn(f64) -> bool,
) -> Series<2> {
    let points = times_s
        .iter()
        .zip(values)
        .filter(|&(t, v)| plottable(*t) && keep(v))
        .map(|(t, v)| [*t, v])
        .collect();
    Series::new(ink, points, by_value)
}

/// The drawable samples of measured signals `signals` of a record, per sample.
fn measured_points<const N: usize>(
    record: &Record,
    signals: [usize; N],
) -> impl Iterator<Item = [f64; N]> + '_ {
    record
        .output
        .chunks_exact(record.measured.max(1))
        .filter_map(move |m| {
            let point = signals.map(|i| m.get(i).copied().unwrap_or(f64::NAN));
            point.iter().all(|v| plottable(*v)).then_some(point)
        })
}

/// At most about [`MAX_POINTS`] of `points`, in order: per bucket of consecutive points, the
/// ones with the smallest and the largest `key(index, point)`; the first and last always.
fn decimate<P: Copy>(points: Vec<P>, key: fn(usize, &P) -> f64) -> Vec<P> {
    if points.len() <= MAX_POINTS {
        return points;
    }
    let bucket = points.len().div_ceil(MAX_POINTS / 2 - 1);
    let mut kept = Vec::with_capacity(MAX_POINTS + 2);
    for (b, chunk) in points.chunks(bucket).enumerate() {
        let keyed = |(i, p): (usize, &P)| (i, key(b * bucket + i, p));
        let by_key = |a: &(usize, f64), b: &(usize, f64)| a.1.total_cmp(&b.1);
        let min = chunk.iter().enumerate().map(keyed).min_by(by_key);
        let max = chunk.iter().enumerate().map(keyed).max_by(by_key);
        let mut picks = [min.map_or(0, |m| m.0), max.map_or(0, |m| m.0)];
        picks.sort_unstable();
        if b == 0 && picks[0] != 0 {
            kept.push(chunk[0]);
        }
        kept.push(chunk[picks[0]]);
        if picks[1] != picks[0] {
            kept.push(chunk[picks[1]]);
        }
    }
    if let Some(&last) = points.last() {
        kept.push(last);
    }
    kept
}

/// The points at least 2 px (in either direction) from the last one kept, and the last:
/// rounding sub-pixel steps to whole pixels would turn a smooth line into a staircase.
fn thin<const N: usize>(
    points: Vec<[f64; N]>,
    to_pixel: impl Fn(&[f64; N]) -> (i32, i32),
) -> Vec<[f64; N]> {
    let mut kept = Vec::with_capacity(points.len());
    let mut last: Option<(i32, i32)> = None;
    for (k, point) in points.iter().enumerate() {
        let pixel = to_pixel(point);
        let far = last.is_none_or(|(x, y)| pixel.0.abs_diff(x).max(pixel.1.abs_diff(y)) >= 2);
        if far || k + 1 == points.len() {
            kept.push(*point);
            last = Some(pixel);
        }
    }
    kept
}

/// The pieces of a polyline inside the box `bounds` (Liang–Barsky clipping of each segment;
/// a piece ends where the line leaves the box).
fn clip<const N: usize>(points: &[[f64; N]], bounds: &[Range<f64>; N]) -> Vec<Vec<[f64; N]>> {
    let mut pieces = Vec::new();
    let mut piece: Vec<[f64; N]> = Vec::new();
    for pair in points.windows(2) {
        match clip_segment(pair[0], pair[1], bounds) {
            Some((a, b)) => {
                if piece.last() != Some(&a) {
                    if piece.len() > 1 {
                        pieces.push(std::mem::take(&mut piece));
                    }
                    piece = vec![a];
                }
                piece.push(b);
            }
            None if piece.len() > 1 => pieces.push(std::mem::take(&mut piece)),
            None => piece.clear(),
        }
    }
    if piece.len() > 1 {
        pieces.push(piece);
    }
    pieces
}

/// The part of segment p→q inside `bounds`, if any.
fn clip_segment<const N: usize>(
    p: [f64; N],
    q: [f64; N],
    bounds: &[Range<f64>; N],
) -> Option<([f64; N], [f64; N])> {
    let (mut enter, mut exit) = (0.0f64, 1.0f64);
    for ((&a, &b), range) in p.iter().zip(&q).zip(bounds) {
        let delta = b - a;
        if delta == 0.0 {
            if a < range.start || a > range.end {
                return None;
            }
            continue;
        }
        let (t0, t1) = ((range.start - a) / delta, (range.end - a) / delta);
        enter = enter.max(t0.min(t1));
        exit = exit.min(t0.max(t1));
        if enter > exit {
            return None;
        }
    }
    let at = |t: f64| std::array::from_fn(|d| p[d] + t * (q[d] - p[d]));
    let start = if enter == 0.0 { p } else { at(enter) };
    let end = if exit == 1.0 { q } else { at(exit) };
    Some((start, end))
}

/// The smallest and largest drawable value.
fn extent(values: impl IntoIterator<Item = f64>, keep: fn(f64) -> bool) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| keep(*v))
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((v.min(lo), v.max(hi))),
        })
}

/// The range of the drawable `values`, widened by `margin` of its span on each side; a
/// constant or empty set gets a padded non-empty range.
fn linear_range(values: impl IntoIterator<Item = f64>, margin: f64) -> Range<f64> {
    let Some((lo, hi)) = extent(values, plottable) else {
        return 0.0..1.0;
    };
    let span = hi - lo;
    if span <= 1e-9 * lo.abs().max(hi.abs()) {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return lo - pad..hi + pad;
    }
    lo - margin * span..hi + margin * span
}

/// The linear range of `values`, but at most [`FOCUS_SPANS`] spans of the `core` values
/// beyond them; and whether that cut some values off.
fn focused_range(
    values: impl IntoIterator<Item = f64>,
    core: impl IntoIterator<Item = f64>,
) -> (Range<f64>, bool) {
    let data = linear_range(values, 0.05);
    let Some((lo, hi)) = extent(core, plottable) else {
        return (data, false);
    };
    let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    let band = lo - FOCUS_SPANS * span..hi + FOCUS_SPANS * span;
    let focused = data.start.max(band.start)..data.end.min(band.end);
    if focused.end > focused.start && focused != data {
        (focused, true)
    } else {
        (data, false)
    }
}

/// The decade exponents spanning the positive drawable `values` (whole numbers, at least
/// one decade apart, so the axis has labelled ticks); 10⁻³..1 when there is none.
fn log_range(values: impl IntoIterator<Item = f64>) -> Range<f64> {
    let Some((lo, hi)) = extent(values, log_plottable) else {
        return -3.0..0.0;
    };
    let low = lo.log10().floor();
    low..hi.log10().ceil().max(low + 1.0)
}

/// The label of decade exponent `n` on a log axis: 0.01 … 1000 as decimals, other decades
/// as 10ⁿ.
fn power_of_ten(n: &f64) -> String {
    let n = n.round();
    if (-2.0..=3.0).contains(&n) {
        return format!("{}", 10f64.powf(n));
    }
    const SUPERSCRIPTS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let digits = format!("{}", n.abs());
    let power: String = digits
        .chars()
        .filter_map(|d| d.to_digit(10).map(|d| SUPERSCRIPTS[d as usize]))
        .collect();
    let sign = if n < 0.0 { "⁻" } else { "" };
    format!("10{sign}{power}")
}

/// ", clipped" when a view cut some data off.
fn clip_note(clipped: bool) -> &'static str {
    if clipped { ", clipped" } else { "" }
}

/// Widens the shorter of two ranges so that one unit spans as many pixels on both axes.
fn equal_aspect(
    x: Range<f64>,
    y: Range<f64>,
    (width_px, height_px): (f64, f64),
) -> (Range<f64>, Range<f64>) {
    let scale = ((x.end - x.start) / width_px).max((y.end - y.start) / height_px);
    let around = |r: &Range<f64>, pixels: f64| {
        let (centre, half) = (0.5 * (r.start + r.end), 0.5 * scale * pixels);
        centre - half..centre + half
    };
    (around(&x, width_px), around(&y, height_px))
}

/// The reference r(t) of the scenario on a uniform grid over its duration (row-major).
struct ReferenceGrid {
    times_s: Vec<f64>,
    values: Vec<f64>,
}

fn reference_grid(scenario: &Scenario) -> ReferenceGrid {
    let reference = Reference::new(&scenario.reference);
    let channels = reference.channels().max(1);
    let times_s: Vec<f64> = (0..=REFERENCE_GRID)
        .map(|k| scenario.duration_s * k as f64 / REFERENCE_GRID as f64)
        .collect();
    let mut values = vec![0.0; times_s.len() * channels];
    for (&t, row) in times_s.iter().zip(values.chunks_exact_mut(channels)) {
        reference.at(t, row);
    }
    ReferenceGrid { times_s, values }
}

/// The palette index of every run: its controller's position in the scenario (runs of
/// controllers the scenario does not list come after).
fn controller_inks(scenario: &Scenario, runs: &[RunResult]) -> Vec<Ink> {
    let listed = scenario.controllers.len();
    runs.iter()
        .enumerate()
        .map(|(k, run)| {
            let position = scenario
                .controllers
                .iter()
                .position(|spec| spec.name() == run.controller);
            Ink::Controller(position.unwrap_or(listed + k))
        })
        .collect()
}

/// The names of the measured signals, from the runs' records (none without a run).
fn signal_names(runs: &[RunResult]) -> &'static [&'static str] {
    runs.first().map_or(&[], |run| run.record.signal_names)
}

/// The symbol and unit of a signal name like `psi_rad` (ψ, deg: drawn in degrees) or
/// `u_mps` (u, m/s); a
/// name without a unit suffix is dimensionless; a missing name is "output i".
fn symbol_and_unit(name: &str, index: usize) -> (String, Option<String>) {
    if name.is_empty() {
        return (format!("output {}", index + 1), None);
    }
    let (base, unit) = match name.split_once('_') {
        Some((base, unit)) => (base, Some(unit)),
        None => (name, None),
    };
    let symbol = if base == "psi" { "ψ" } else { base };
    let unit = unit.map(|unit| match unit {
        "mps" => "m/s".to_string(),
        // Angles are drawn in degrees (values scaled by [`display_scale`]).
        "rad" => "deg".to_string(),
        "n" => "N".to_string(),
        "nm" => "N·m".to_string(),
        other => other.to_string(),
    });
    (symbol.to_string(), unit)
}

/// The factor a signal is multiplied by for drawing: angles (`…_rad`) in degrees.
fn display_scale(name: &str) -> f64 {
    if name.ends_with("_rad") {
        180.0 / std::f64::consts::PI
    } else {
        1.0
    }
}

fn with_unit(text: &str, unit: Option<&str>) -> String {
    match unit {
        Some(unit) => format!("{text} ({unit})"),
        None => text.to_string(),
    }
}

/// The unit of a squared quantity: m², (m/s)².
fn squared(unit: Option<String>) -> Option<String> {
    unit.map(|unit| {
        if unit.contains('/') {
            format!("({unit})²")
        } else {
            format!("{unit}²")
        }
    })
}

/// "a", "b", … for panel `index`.
fn panel_letter(index: usize) -> char {
    char::from(b'a' + (index % 26) as u8)
}

/// " (cf. the paper's Fig. N)" for the ROV or the USVs, when the paper has such a figure.
fn paper_figure(scenario: &Scenario, rov: &str, usv: &str) -> String {
    let figure = match scenario.plant {
        PlantSpec::Rov(_) => rov,
        PlantSpec::Vehicle(_) => "",
        PlantSpec::UsvPaper(_) | PlantSpec::Usv3Dof(_) => usv,
        PlantSpec::Bilinear(_) => "",
    };
    if figure.is_empty() {
        String::new()
    } else {
        format!(" (cf. the paper's {figure})")
    }
}
