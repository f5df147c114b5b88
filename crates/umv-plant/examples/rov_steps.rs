//! `steps` ROV plant steps of `benches/rov_step.rs` (`rov_rk4_step`: one RK4 step from a
//! moving, tilted state in a current, then a reset): a fixed workload for counting
//! instructions. Instructions per step = the difference of two runs' counts over the
//! difference of their step counts (docs/PERFORMANCE.md):
//!
//! ```text
//! cargo build --profile bench -p umv-plant --example rov_steps
//! valgrind --tool=callgrind target/release/examples/rov_steps 10000
//! ```

use std::hint::black_box;

use nalgebra::{Vector3, Vector6};
use umv_plant::{Plant, PlantError, Rov};

fn main() -> Result<(), PlantError> {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let mut rov = Rov::paper()?.with_initial_state(
        &Vector3::new(1.0, 2.0, 3.0),
        &Vector3::new(0.1, -0.05, 0.3),
        &Vector6::new(0.3, 0.1, -0.05, 0.02, 0.01, 0.05),
    )?;
    rov.set_current_ned(&Vector3::new(0.2, -0.1, 0.0))?;
    let forces = [20.0, 15.0, -10.0, 5.0];
    let mut sum = 0.0;
    for _ in 0..steps {
        rov.step(black_box(0.01), black_box(&forces))?;
        sum += rov.state()[0];
        rov.reset();
    }
    println!("{sum}");
    Ok(())
}
