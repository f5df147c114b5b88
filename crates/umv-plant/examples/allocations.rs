//! `allocations` excess-demand thrust allocations of `benches/allocation.rs`
//! (`paper_allocate_excess_demand` of the paper ROV, or with `bluerov2`
//! `bluerov2_allocate_excess_demand`): a fixed workload for counting instructions.
//! Instructions per allocation = the difference of two runs' counts over the difference of
//! their allocation counts (docs/PERFORMANCE.md):
//!
//! ```text
//! cargo build --profile bench -p umv-plant --example allocations
//! valgrind --tool=callgrind target/release/examples/allocations paper 10000
//! ```

use std::hint::black_box;

use nalgebra::Vector6;
use umv_plant::{Allocator, PlantError, VehicleDescription};

fn main() -> Result<(), PlantError> {
    let mut args = std::env::args().skip(1);
    let bluerov2_only = args.next().is_some_and(|vehicle| vehicle == "bluerov2");
    let allocations: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let paper = Allocator::paper_rov(50.0)?;
    let bluerov2 = VehicleDescription::bluerov2_heavy().allocator::<8>()?;
    let beyond = Vector6::new(90.0, 0.0, 0.0, 0.0, 0.0, 5.0);
    let saturating = Vector6::new(120.0, 30.0, -5.0, 0.0, 0.0, 5.0);
    let mut sum = 0.0;
    for _ in 0..allocations {
        sum += if bluerov2_only {
            bluerov2.allocate(black_box(&saturating))?.forces_n.sum()
        } else {
            paper.allocate(black_box(&beyond))?.forces_n.sum()
        };
    }
    println!("{sum}");
    Ok(())
}
