//! `steps` steady-state U-model IMC steps, replayed from a recorded closed loop exactly as
//! `benches/umodel.rs` times them (`paper`: 3×3, N = 3, K = 5, H = 1; `matched`: the same
//! structure on a plant it models exactly; `ours`: N = 1, H = 10, linear + bias, adapting): a fixed workload for counting instructions. Instructions per
//! step = the difference of two runs' counts over the difference of their step counts
//! (docs/PERFORMANCE.md):
//!
//! ```text
//! cargo build --release -p umv-control --example imc_steps
//! valgrind --tool=callgrind target/release/examples/imc_steps paper 7000
//! ```

use std::hint::black_box;

use umv_control::{ControlError, Controller};

use rov_axes::{MatchedPlant, Plant3, RovAxes};

#[path = "../tests/rov_axes.rs"]
#[allow(dead_code)]
mod rov_axes;

/// As in `benches/umodel.rs`.
const SAMPLES: usize = 4000;
const WARM_UP: usize = 500;

fn main() -> Result<(), ControlError> {
    let mut args = std::env::args().skip(1);
    let structure = args.next().unwrap_or_else(|| "paper".into());
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(7000);
    let (controller, plant): (_, fn() -> Box<dyn Plant3>) = match structure.as_str() {
        "ours" => (rov_axes::ours(), || Box::new(RovAxes::default())),
        "matched" => (rov_axes::matched(), || Box::new(MatchedPlant::new())),
        _ => (rov_axes::paper(), || Box::new(RovAxes::default())),
    };
    let mut snapshot = controller.clone();
    rov_axes::closed_loop(&mut snapshot, plant().as_mut(), WARM_UP);
    let mut recorder = controller;
    let trajectory = rov_axes::closed_loop(&mut recorder, plant().as_mut(), SAMPLES);
    let mut command = [0.0; 3];
    let mut left = steps;
    while left > 0 {
        let mut controller = snapshot.clone();
        let chunk = left.min(SAMPLES - WARM_UP);
        for k in WARM_UP..WARM_UP + chunk {
            controller.step(
                black_box(&trajectory.references[k]),
                black_box(&trajectory.measurements[k]),
                &mut command,
            )?;
        }
        left -= chunk;
    }
    println!("{command:?}");
    Ok(())
}
