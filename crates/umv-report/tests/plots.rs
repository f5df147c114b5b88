//! The figures of `umv_report::plots`: each writes a well-formed SVG with its title, a legend
//! naming every controller and a line per run and panel in that controller's colour; the
//! same controller has the same colour in every figure; NaN-filled, empty, early-ended and
//! diverging runs still give valid files; long runs are decimated without losing spikes.

use std::path::Path;

use umv_report::ReportError;
use umv_report::plots::{self, MAX_POINTS};
use umv_scenario::Scenario;
use umv_sim::{
    Observer, Record, Reference, RunOptions, RunResult, RunShape, Vehicle, evaluate, run_one,
};

const PID3: &str = "channels = [
    { kp = 200.0, kd = 250.0, derivative_filter_s = 0.05 },
    { kp = 200.0, kd = 250.0, derivative_filter_s = 0.05 },
    { kp = 200.0, kd = 250.0, derivative_filter_s = 0.05 },
]";

const PID2: &str = "channels = [
    { kp = 3.0, kd = 2.0, derivative_filter_s = 0.05 },
    { kp = 1.0, ki = 1.0 },
]";

/// The paper's ROV waypoints, compressed into 4 s; controllers alpha, beta, gamma.
fn rov() -> Scenario {
    let text = format!(
        r#"
name = "rov_check"
sample_period_s = 0.01
duration_s = 4.0

[plant]
kind = "rov"

[reference]
channels = [
    {{ times_s = [0.0, 2.0], values = [5.0, 10.0] }},
    {{ times_s = [0.0, 2.0], values = [5.0, 10.0] }},
    {{ times_s = [0.0, 2.0], values = [1.0, 2.0] }},
]

[[controllers]]
kind = "pid"
name = "alpha"
{PID3}

[[controllers]]
kind = "pid"
name = "beta"
{PID3}

[[controllers]]
kind = "pid"
name = "gamma"
{PID3}
"#
    );
    Scenario::from_toml(&text, "<rov>").expect("the test scenario is valid")
}

/// The paper's USV schedule (240 s, 24,000 samples); controllers alpha, beta, gamma.
fn usv() -> Scenario {
    let text = format!(
        r#"
name = "usv_check"
sample_period_s = 0.01
duration_s = 240.0

[plant]
kind = "usv_paper"

[reference]
channels = [
    {{ times_s = [0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0, 210.0], values = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 25.0, 20.0], unit = "degrees" }},
    {{ times_s = [0.0, 60.0, 180.0], values = [0.2, 0.4, 0.8] }},
]

[[controllers]]
kind = "pid"
name = "alpha"
{PID2}

[[controllers]]
kind = "pid"
name = "beta"
{PID2}

[[controllers]]
kind = "pid"
name = "gamma"
{PID2}
"#
    );
    Scenario::from_toml(&text, "<usv>").expect("the test scenario is valid")
}

fn bilinear() -> Scenario {
    let text = format!(
        r#"
name = "bilinear_check"
sample_period_s = 1.0
duration_s = 50.0

[plant]
kind = "bilinear"

[reference]
channels = [
    {{ times_s = [0.0], values = [0.5] }},
    {{ times_s = [0.0], values = [-0.5] }},
]

[[controllers]]
kind = "pid"
name = "alpha"
{PID2}
"#
    );
    Scenario::from_toml(&text, "<bilinear>").expect("the test scenario is valid")
}

/// A hand-made run of `samples` samples: tracked output i at sample k, time t, with
/// reference r is `output(i, k, t, r)`; the learning rate of row i is `mu(i, t)`. The
/// auxiliary signals follow: the ROV's heading stays 0, the USV's x and y are the dead
/// reckoning of its ψ and u.
fn synthetic(
    scenario: &Scenario,
    name: &str,
    samples: usize,
    output: impl Fn(usize, usize, f64, &[f64]) -> f64,
    mu: impl Fn(usize, f64) -> f64,
) -> RunResult {
    let vehicle = Vehicle::new(&scenario.plant, None).expect("the scenario\'s vehicle builds");
    let (tracked, names) = (scenario.tracked(), vehicle.signal_names());
    let commands = vehicle.command_names();
    let h = scenario.sample_period_s;
    let mut record = Record::default();
    record.observe_start(&RunShape {
        samples,
        tracked,
        signal_names: names,
        command_names: commands,
        sample_period_s: h,
    });
    let reference = Reference::new(&scenario.reference);
    let mut r = vec![0.0; tracked];
    let mut position = [0.0, 0.0];
    for k in 0..samples {
        let t = k as f64 * h;
        reference.at(t, &mut r);
        record.time_s.push(t);
        record.reference.extend_from_slice(&r);
        let mut y: Vec<f64> = (0..tracked).map(|i| output(i, k, t, &r)).collect();
        match names {
            ["psi_rad", "u_mps", "x_m", "y_m"] => {
                y.extend(position);
                position[0] += h * y[1] * y[0].cos();
                position[1] += h * y[1] * y[0].sin();
            }
            _ => y.resize(names.len(), 0.0),
        }
        record.output.extend_from_slice(&y);
        record.measurement.extend_from_slice(&y[..tracked]);
        record
            .command
            .extend(std::iter::repeat_n(0.0, commands.len()));
        record
            .model_output
            .extend(std::iter::repeat_n(f64::NAN, tracked));
        record.learning_rate.extend((0..tracked).map(|i| mu(i, t)));
        // ‖Φ‖² = 1: the figure's μ‖Φ‖² is μ.
        record
            .regressor_norm_sq
            .extend(std::iter::repeat_n(1.0, tracked));
        record.solver_iterations.push(0);
        record.solver_residual.push(0.0);
        record.flags.push(Default::default());
        record.actuator_saturated.push(false);
    }
    evaluate(scenario, name, record)
}

/// Outputs that approach the reference with time constant `tau_s` from 0.
fn first_order(tau_s: f64) -> impl Fn(usize, usize, f64, &[f64]) -> f64 {
    move |i, _, t, r| r[i] * (1.0 - (-t / tau_s).exp())
}

fn no_adaptation(_: usize, _: f64) -> f64 {
    0.0
}

fn adapting(i: usize, t: f64) -> f64 {
    0.3 / (1.0 + t + i as f64)
}

/// The three hand-made runs alpha (μ = 0), beta (adapts), gamma (μ = 0).
fn three_runs(scenario: &Scenario) -> Vec<RunResult> {
    let samples = scenario.samples();
    vec![
        synthetic(scenario, "alpha", samples, first_order(0.3), no_adaptation),
        synthetic(scenario, "beta", samples, first_order(0.6), adapting),
        synthetic(scenario, "gamma", samples, first_order(1.2), no_adaptation),
    ]
}

/// One `<polyline>` of an SVG.
#[derive(Debug)]
struct Polyline {
    stroke: String,
    points: Vec<(f64, f64)>,
}

impl Polyline {
    fn height_px(&self) -> f64 {
        let ys = self.points.iter().map(|p| p.1);
        ys.clone().fold(f64::NEG_INFINITY, f64::max) - ys.fold(f64::INFINITY, f64::min)
    }
}

/// An SVG file as written, with just enough parsing to check it.
struct Svg {
    text: String,
}

impl Svg {
    /// Reads a figure and checks that it is a complete, balanced SVG document.
    fn read(path: &Path) -> Self {
        let text = std::fs::read_to_string(path).expect("the figure was written");
        assert!(text.starts_with("<svg"), "{}", &text[..text.len().min(80)]);
        assert!(text.trim_end().ends_with("</svg>"));
        let mut open: Vec<String> = Vec::new();
        for tag in text.split('<').skip(1) {
            let tag = &tag[..tag.find('>').expect("unterminated tag")];
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(open.pop().as_deref(), Some(name), "unbalanced </{name}>");
            } else if !tag.ends_with('/') {
                open.push(
                    tag.split_whitespace()
                        .next()
                        .expect("a tag name")
                        .to_string(),
                );
            }
        }
        assert!(open.is_empty(), "unclosed tags {open:?}");
        for bad in ["NaN", "inf"] {
            assert!(!text.contains(bad), "the SVG contains {bad}");
        }
        Self { text }
    }

    /// The content of every `<text>` element, unescaped, in document order.
    fn texts(&self) -> Vec<String> {
        self.text
            .split("<text")
            .skip(1)
            .filter_map(|s| {
                let content = &s[s.find('>')? + 1..s.find("</text>")?];
                Some(
                    content
                        .trim()
                        .replace("&apos;", "'")
                        .replace("&quot;", "\"")
                        .replace("&lt;", "<")
                        .replace("&gt;", ">")
                        .replace("&amp;", "&"),
                )
            })
            .collect()
    }

    fn has_text(&self, wanted: &str) -> bool {
        self.texts().iter().any(|t| t == wanted)
    }

    fn has_text_containing(&self, wanted: &str) -> bool {
        self.texts().iter().any(|t| t.contains(wanted))
    }

    fn polylines(&self) -> Vec<Polyline> {
        self.text
            .split("<polyline")
            .skip(1)
            .map(|s| {
                let tag = &s[..s.find("/>").expect("a closed element")];
                let attribute = |name: &str| {
                    let start =
                        tag.find(&format!(" {name}=\"")).expect("the attribute") + name.len() + 3;
                    tag[start..start + tag[start..].find('"').expect("a closing quote")].to_string()
                };
                let points = attribute("points")
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').expect("a point x,y");
                        (x.parse().expect("a number"), y.parse().expect("a number"))
                    })
                    .collect();
                Polyline {
                    stroke: attribute("stroke"),
                    points,
                }
            })
            .collect()
    }

    /// The colour of the legend's line sample before the text `name`.
    fn legend_colour(&self, name: &str) -> String {
        let label = self
            .text
            .find(&format!(">\n{name}\n</text>"))
            .unwrap_or_else(|| panic!("no legend entry {name}"));
        let sample = Svg {
            text: self.text[..label].to_string(),
        };
        sample.polylines().pop().expect("a line sample").stroke
    }

    /// The polylines drawn in `colour`, the legend sample first.
    fn lines_in(&self, colour: &str) -> Vec<Polyline> {
        self.polylines()
            .into_iter()
            .filter(|p| p.stroke == colour)
            .collect()
    }
}

#[test]
fn tracking_and_mse_draws_the_reference_and_every_run_in_every_panel() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("tracking.svg");
    for (scenario, symbols) in [(rov(), vec!["x", "y", "z"]), (usv(), vec!["ψ", "u"])] {
        let runs = three_runs(&scenario);
        plots::tracking_and_mse(&scenario, &runs, &path).expect("the figure renders");
        let svg = Svg::read(&path);
        assert!(svg.has_text_containing(&format!(
            "{}: tracking, running MSE and commands",
            scenario.name
        )));
        assert!(svg.has_text("reference"));
        let commands = runs[0].record.command_names;
        assert_eq!(
            commands.len(),
            symbols.len(),
            "one command per tracked channel here"
        );
        let panels = 2 * symbols.len() + commands.len();
        for (c, name) in commands.iter().enumerate() {
            let letter = (b'a' + (2 * symbols.len() + c) as u8) as char;
            let symbol = name.split('_').next().unwrap_or(name);
            assert!(
                svg.has_text_containing(&format!("({letter}) {symbol}: command")),
                "command panel of {name}"
            );
        }
        for (i, symbol) in symbols.iter().enumerate() {
            let letters = (b'a' + i as u8) as char;
            let mse_letter = (b'a' + (symbols.len() + i) as u8) as char;
            assert!(svg.has_text(&format!("({letters}) {symbol}: reference and output")));
            assert!(svg.has_text(&format!("({mse_letter}) {symbol}: running MSE")));
        }
        assert!(svg.has_text("t (s)"));
        assert!(svg.has_text("x (m)") || svg.has_text("ψ (deg)"));
        assert!(svg.has_text("MSE of z (m²)") || svg.has_text("MSE of u ((m/s)²)"));
        let mut colours = Vec::new();
        for run in &runs {
            let colour = svg.legend_colour(&run.controller);
            let lines = svg.lines_in(&colour);
            // The legend sample and one unbroken line per panel.
            assert_eq!(lines.len(), 1 + panels, "{}", run.controller);
            assert!(lines[1..].iter().all(|l| l.points.len() > 10));
            colours.push(colour);
        }
        colours.sort();
        colours.dedup();
        assert_eq!(
            colours.len(),
            runs.len(),
            "each controller has its own colour"
        );
        // The reference is dashed black: many short black segments in the tracking panels.
        let dashes = svg
            .lines_in("#000000")
            .iter()
            .filter(|l| l.points.len() <= 3)
            .count();
        assert!(dashes > 20 * symbols.len(), "{dashes} dashes");
    }
}

#[test]
fn a_controller_keeps_its_colour_whichever_runs_a_figure_shows() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scenario = rov();
    let runs = three_runs(&scenario);
    plots::tracking_and_mse(&scenario, &runs, &dir.path().join("all.svg"))
        .expect("the figure renders");
    // Only beta adapts, so the learning-rate figure shows beta alone.
    plots::learning_rates(&scenario, &runs, &dir.path().join("mu.svg"))
        .expect("the figure renders");
    // The runs in another order, without alpha.
    let reordered = [runs[2].clone(), runs[1].clone()];
    plots::track_xy(&scenario, &reordered, &dir.path().join("xy.svg")).expect("the figure renders");
    let all = Svg::read(&dir.path().join("all.svg"));
    let mu = Svg::read(&dir.path().join("mu.svg"));
    let xy = Svg::read(&dir.path().join("xy.svg"));
    assert_eq!(mu.legend_colour("beta"), all.legend_colour("beta"));
    assert_eq!(xy.legend_colour("beta"), all.legend_colour("beta"));
    assert_eq!(xy.legend_colour("gamma"), all.legend_colour("gamma"));
    assert!(!xy.has_text("alpha"));
}

#[test]
fn learning_rates_show_only_the_runs_that_adapt() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("mu.svg");
    let scenario = usv();
    let runs = three_runs(&scenario);
    plots::learning_rates(&scenario, &runs, &path).expect("the figure renders");
    let svg = Svg::read(&path);
    assert!(svg.has_text_containing("usv_check: normalised nLMS step μ‖Φ‖² per output row"));
    assert!(svg.has_text("bounds: 2 (Eq. 58), 1 (Eq. 42, μ = η)"));
    assert!(svg.has_text_containing("Fig. 11"));
    assert!(!svg.has_text_containing("no run adapts"));
    assert!(svg.has_text("beta"));
    assert!(!svg.has_text("alpha") && !svg.has_text("gamma"));
    assert!(svg.has_text("(a) row 1 (ψ)") && svg.has_text("(b) row 2 (u)"));
    assert_eq!(svg.lines_in(&svg.legend_colour("beta")).len(), 1 + 2);

    let still = [runs[0].clone(), runs[2].clone()];
    plots::learning_rates(&scenario, &still, &path).expect("the figure renders");
    let svg = Svg::read(&path);
    assert!(svg.has_text_containing("no run adapts"));
    assert!(!svg.has_text("alpha"));
}

#[test]
fn log_axes_keep_labelled_decades_far_below_machine_epsilon() {
    // A run whose error is 10⁻¹³ (about 50 ulp of the reference) has a running MSE near
    // 10⁻²⁶ (plotters' own log axis drops every tick under 10⁻¹⁶); beside one with a unit
    // error the axis spans 26 decades.
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("mse.svg");
    let scenario = rov();
    let samples = scenario.samples();
    let off_by = |error: f64| move |i: usize, _: usize, _: f64, r: &[f64]| r[i] - error;
    let runs = [
        synthetic(&scenario, "alpha", samples, off_by(1.0), |_, _| 0.0),
        synthetic(&scenario, "beta", samples, off_by(1e-13), |_, _| 0.0),
    ];
    plots::tracking_and_mse(&scenario, &runs, &path).expect("the figure renders");
    let svg = Svg::read(&path);
    let decades: Vec<String> = svg
        .texts()
        .into_iter()
        .filter(|t| t.starts_with("10⁻"))
        .collect();
    assert!(
        ["10⁻¹⁸", "10⁻²⁰", "10⁻²¹", "10⁻²⁴", "10⁻²⁵"]
            .iter()
            .any(|label| decades.iter().any(|d| d == label)),
        "{decades:?}"
    );
}

#[test]
fn trajectory_3d_draws_every_run_and_marks_the_waypoints() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("trajectory.svg");
    let scenario = rov();
    let runs = three_runs(&scenario);
    plots::trajectory_3d(&scenario, &runs, &path).expect("the figure renders");
    let svg = Svg::read(&path);
    assert!(svg.has_text("rov_check: 3-D trajectory (cf. the paper's Fig. 7)"));
    assert!(svg.has_text("reference (waypoints ●)"));
    for axis in ["x, north (m)", "y, east (m)", "z, down (m)"] {
        assert!(svg.has_text(axis), "{axis}");
    }
    for run in &runs {
        assert_eq!(svg.lines_in(&svg.legend_colour(&run.controller)).len(), 2);
    }
    // The start (0, 0, 0) and the two waypoints (5, 5, 1) and (10, 10, 2).
    assert_eq!(svg.text.matches("<circle").count(), 3);
    // The vertical axis reads z downwards: its tick labels include the depths 0 and 2.
    assert!(svg.has_text("0.0") && svg.has_text("2.0"));

    let err = plots::trajectory_3d(&usv(), &three_runs(&usv()), &path).expect_err("refused");
    assert!(matches!(err, ReportError::Output { .. }), "{err}");
}

#[test]
fn track_xy_draws_every_run_and_the_dead_reckoned_reference() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("track.svg");
    let scenario = usv();
    let runs = three_runs(&scenario);
    plots::track_xy(&scenario, &runs, &path).expect("the figure renders");
    let svg = Svg::read(&path);
    assert!(svg.has_text("usv_check: x–y track (cf. the paper's Fig. 9)"));
    assert!(svg.has_text("x, north (m)") && svg.has_text("y, east (m)"));
    assert!(svg.has_text("reference track"));
    for run in &runs {
        let lines = svg.lines_in(&svg.legend_colour(&run.controller));
        assert_eq!(lines.len(), 2, "{}", run.controller);
        assert!(lines[1].points.len() > 10);
    }
    // The dead-reckoned reference (heading 5° to 30°, 0.2 to 0.8 m/s) runs about 115 m north
    // and 45 m east: it is drawn, dashed, and in the plan view (north up, equal scales) it
    // ends well above where the runs start and less far to the right. The reference is drawn
    // last, so the last black line is its last dash.
    let black = svg.lines_in("#000000");
    assert!(black.len() > 50);
    let start = svg.lines_in(&svg.legend_colour(&runs[0].controller))[1].points[0];
    let end = *black
        .last()
        .and_then(|dash| dash.points.last())
        .expect("a dash");
    let (up, across) = (start.1 - end.1, (end.0 - start.0).abs());
    assert!(
        up > 1.5 * across,
        "north up: {up} px up, {across} px across"
    );

    let err = plots::track_xy(&bilinear(), &[], &path).expect_err("refused");
    assert!(matches!(err, ReportError::Output { .. }), "{err}");
}

/// With the same number of finite samples in every box, the names stand alone under the
/// boxes and the count is said once, on the axis.
#[test]
fn distribution_states_a_common_sample_count_once() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("spread.svg");
    let samples: Vec<(String, Vec<f64>)> = ["alpha", "beta"]
        .iter()
        .map(|name| (name.to_string(), vec![1.0, 2.0, 3.0, 4.0]))
        .collect();
    plots::distribution("spread", "MSE (m²)", &samples, &path).expect("the figure renders");
    let svg = Svg::read(&path);
    assert!(svg.has_text("n = 4 finite samples per box"));
    assert!(svg.has_text("alpha") && svg.has_text("beta"));
    assert!(!svg.has_text_containing("(n = "));
}

#[test]
fn distribution_draws_a_box_per_controller_and_counts_failed_runs() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("spread.svg");
    let samples = vec![
        ("alpha".to_string(), vec![1.0, 2.0, 3.0, 4.0, 100.0]),
        (
            "beta".to_string(),
            vec![2.0, f64::NAN, 2.5, f64::INFINITY, 3.0],
        ),
        ("gamma".to_string(), vec![f64::NAN; 3]),
        ("delta".to_string(), vec![]),
    ];
    plots::distribution("Monte Carlo: MSE of x", "MSE of x (m²)", &samples, &path)
        .expect("the figure renders");
    let svg = Svg::read(&path);
    assert!(svg.has_text("Monte Carlo: MSE of x"));
    assert!(svg.has_text("MSE of x (m²)"));
    assert!(svg.has_text("alpha (n = 5)"));
    assert!(svg.has_text("beta (n = 3, 2 non-finite)"));
    assert!(svg.has_text("gamma (n = 0, 3 non-finite)"));
    assert!(svg.has_text("delta (n = 0)"));
    let alpha = svg.legend_colour("alpha");
    // Quartiles of 1, 2, 3, 4, 100 are 2, 3, 4: 100 lies beyond 4 + 1.5·2 and is the only
    // outlier circle; beta has none.
    let circles = |colour: &str| {
        svg.text
            .split("<circle")
            .skip(1)
            .filter(|c| {
                c[..c.find("/>").expect("a closed element")]
                    .contains(&format!("stroke=\"{colour}\""))
            })
            .count()
    };
    assert_eq!(circles(&alpha), 1);
    assert_eq!(circles(&svg.legend_colour("beta")), 0);
    // Boxes (a filled and an outlined rectangle) for alpha and beta only.
    let boxes = |colour: &str| {
        svg.text
            .split("<rect")
            .skip(1)
            .filter(|r| {
                r[..r.find("/>").expect("a closed element")].contains(&format!("\"{colour}\""))
            })
            .count()
    };
    assert_eq!(boxes(&alpha), 2);
    assert_eq!(boxes(&svg.legend_colour("beta")), 2);
    assert_eq!(boxes(&svg.legend_colour("gamma")), 0);

    plots::distribution("nothing", "metric", &[], &path).expect("the figure renders");
    assert!(Svg::read(&path).has_text("nothing"));
}

#[test]
fn nan_empty_early_and_diverging_runs_still_give_valid_figures() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for scenario in [rov(), usv()] {
        let samples = scenario.samples();
        let runs = vec![
            synthetic(
                &scenario,
                "alpha",
                samples,
                |_, _, _, _| f64::NAN,
                |_, _| f64::NAN,
            ),
            synthetic(&scenario, "beta", 0, first_order(1.0), adapting),
            synthetic(&scenario, "gamma", samples / 3, first_order(1.0), adapting),
            // Exactly on the reference: a zero MSE, which a log axis cannot show.
            synthetic(
                &scenario,
                "on-reference",
                samples,
                |i, _, _, r| r[i],
                no_adaptation,
            ),
            synthetic(
                &scenario,
                "diverging",
                samples,
                |_, k, _, _| match k {
                    0 => 0.0,
                    k if k % 2 == 0 => 1e300 * k as f64,
                    _ => f64::NEG_INFINITY,
                },
                |_, _| f64::INFINITY,
            ),
        ];
        let mut figures = vec![
            (
                "tracking",
                plots::tracking_and_mse(&scenario, &runs, &dir.path().join("t.svg")),
            ),
            (
                "mu",
                plots::learning_rates(&scenario, &runs, &dir.path().join("mu.svg")),
            ),
            (
                "xy",
                plots::track_xy(&scenario, &runs, &dir.path().join("xy.svg")),
            ),
        ];
        if scenario.tracked() == 3 {
            let result = plots::trajectory_3d(&scenario, &runs, &dir.path().join("3d.svg"));
            figures.push(("3d", result));
        }
        for (figure, result) in figures {
            result.unwrap_or_else(|err| panic!("{figure}: {err}"));
            let file = match figure {
                "tracking" => "t.svg",
                "mu" => "mu.svg",
                "xy" => "xy.svg",
                _ => "3d.svg",
            };
            let svg = Svg::read(&dir.path().join(file));
            for run in &runs {
                // Of the runs, only gamma (cut short) adapts: beta has no sample at all.
                if figure != "mu" || run.controller == "gamma" {
                    assert!(
                        svg.has_text(&run.controller),
                        "{figure}: {}",
                        run.controller
                    );
                }
            }
        }
        // No run at all: the figures still have their axes.
        plots::tracking_and_mse(&scenario, &[], &dir.path().join("none.svg"))
            .expect("the figure renders");
        let svg = Svg::read(&dir.path().join("none.svg"));
        assert!(svg.has_text("reference") && svg.has_text_containing("(a)"));
    }
}

#[test]
fn a_diverging_run_is_clipped_instead_of_flattening_the_others() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("tracking.svg");
    let scenario = rov();
    let samples = scenario.samples();
    let good = synthetic(&scenario, "alpha", samples, first_order(0.3), no_adaptation);
    let runaway = synthetic(
        &scenario,
        "beta",
        samples,
        |_, _, t, _| 1e6 * t,
        no_adaptation,
    );
    plots::tracking_and_mse(&scenario, std::slice::from_ref(&good), &path)
        .expect("the figure renders");
    let alone = Svg::read(&path).lines_in(&Svg::read(&path).legend_colour("alpha"))[1].height_px();
    plots::tracking_and_mse(&scenario, &[good, runaway], &path).expect("the figure renders");
    let svg = Svg::read(&path);
    assert!(svg.has_text("(a) x: reference and output, clipped"));
    let together = svg.lines_in(&svg.legend_colour("alpha"))[1].height_px();
    // With an axis up to 4·10⁶ m the good run would be flat; clipped, it keeps a fifth of
    // the height it has alone at least (the view reaches two spans of the reference and the
    // start (0 to 10 m) beyond them: −20 to 30 m, against −0.5 to 10.5 m alone).
    assert!(alone > 150.0, "{alone}");
    assert!(together > alone / 5.0, "{together} vs {alone}");
    // The runaway leaves the view through its top edge: its line ends there.
    let runaway = svg.lines_in(&svg.legend_colour("beta"));
    assert!(runaway[1].points.len() >= 2);
}

#[test]
fn long_runs_are_decimated_and_keep_their_spikes() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("tracking.svg");
    let scenario = usv();
    let samples = scenario.samples();
    assert_eq!(samples, 24_000);
    let smooth = first_order(2.0);
    let spiky = move |i: usize, k: usize, t: f64, r: &[f64]| {
        smooth(i, k, t, r) + if i == 0 && k == 12_345 { 0.3 } else { 0.0 }
    };
    let smooth = first_order(2.0);
    let chattering = move |i: usize, k: usize, t: f64, r: &[f64]| {
        smooth(i, k, t, r) + if k.is_multiple_of(2) { 0.05 } else { -0.05 }
    };
    let runs = [
        synthetic(&scenario, "alpha", samples, first_order(2.0), no_adaptation),
        synthetic(&scenario, "beta", samples, spiky, no_adaptation),
        synthetic(&scenario, "gamma", samples, chattering, no_adaptation),
    ];
    plots::tracking_and_mse(&scenario, &runs, &path).expect("the figure renders");
    let svg = Svg::read(&path);
    for line in svg.polylines() {
        assert!(line.points.len() <= MAX_POINTS + 2, "{}", line.points.len());
    }
    let plain = &svg.lines_in(&svg.legend_colour("alpha"))[1];
    let spike = &svg.lines_in(&svg.legend_colour("beta"))[1];
    // The 0.3 rad spike of one sample in 24,000 is ~40 % of the ψ axis: still drawn.
    assert!(spike.height_px() > plain.height_px() + 50.0);
    // A chattering run has a far point at every sample: decimated to its envelope, about
    // MAX_POINTS points, not 24,000 (nor a thin line through the middle).
    let chatter = &svg.lines_in(&svg.legend_colour("gamma"))[1];
    assert!(
        chatter.points.len() > MAX_POINTS / 2,
        "{}",
        chatter.points.len()
    );
    let (high, low) = chatter
        .points
        .iter()
        .take(50)
        .fold((f64::MAX, f64::MIN), |(h, l), p| (h.min(p.1), l.max(p.1)));
    assert!(low - high > 10.0, "chatter band {} px", low - high);
}

#[test]
fn real_runs_plot_and_bad_inputs_get_typed_errors() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scenario = rov();
    let runs: Vec<RunResult> = ["alpha", "gamma"]
        .iter()
        .map(|name| run_one(&scenario, name, &RunOptions::default()).expect("the run"))
        .collect();
    let path = dir.path().join("tracking.svg");
    plots::tracking_and_mse(&scenario, &runs, &path).expect("the figure renders");
    let svg = Svg::read(&path);
    // The legend sample and at least one line per panel (more where a view cuts it).
    assert!(svg.lines_in(&svg.legend_colour("alpha")).len() > 6);
    plots::trajectory_3d(&scenario, &runs, &dir.path().join("3d.svg")).expect("the figure renders");
    Svg::read(&dir.path().join("3d.svg"));

    // A folder that cannot be created: an I/O error naming the path.
    let file = dir.path().join("file");
    std::fs::write(&file, "not a folder").expect("a file");
    let err = plots::track_xy(&scenario, &runs, &file.join("xy.svg")).expect_err("refused");
    assert!(matches!(err, ReportError::Io { .. }), "{err}");
    // Figures take the scenario as validated (`Scenario::from_toml` validates it once): one
    // with a NaN duration still gives a well-formed figure without a NaN in it, or a typed
    // error, never a panic.
    let mut invalid = scenario.clone();
    invalid.duration_s = f64::NAN;
    match plots::tracking_and_mse(&invalid, &runs, &path) {
        Ok(()) => {
            Svg::read(&path);
        }
        Err(err) => assert!(matches!(err, ReportError::Output { .. }), "{err}"),
    }
}

/// Every controller of the shipped scenario with the most lines in one figure (the paper's
/// USV: twelve) keeps a colour of its own: the palette does not wrap around.
#[test]
fn every_controller_of_a_shipped_scenario_has_its_own_colour() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/usv_paper.toml"
    );
    let scenario = Scenario::from_file(std::path::Path::new(path)).expect("shipped");
    let runs: Vec<RunResult> = scenario
        .controllers
        .iter()
        .map(|spec| {
            synthetic(
                &scenario,
                spec.name(),
                scenario.samples(),
                first_order(0.5),
                no_adaptation,
            )
        })
        .collect();
    assert_eq!(runs.len(), 12);
    let dir = tempfile::tempdir().expect("a temporary folder");
    let figure = dir.path().join("tracking.svg");
    plots::tracking_and_mse(&scenario, &runs, &figure).expect("the figure renders");
    let svg = Svg::read(&figure);
    let mut colours: Vec<String> = runs
        .iter()
        .map(|run| svg.legend_colour(&run.controller))
        .collect();
    colours.sort();
    colours.dedup();
    assert_eq!(colours.len(), runs.len(), "a colour is shared: {colours:?}");
    // The paper's cells are markers at the window ends of the running-MSE panels: Table 7's
    // eight heading windows and Table 8's three surge windows, one open circle each for the
    // paper's U-model (and a triangle and a cross for its FLC and SMC).
    assert_eq!(svg.text.matches("<circle").count(), 8 + 3);
    assert!(svg.has_text_containing("running MSE; ○ △ × the paper's U-model, FLC, SMC"));
}
