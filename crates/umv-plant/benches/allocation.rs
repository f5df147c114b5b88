//! Criterion benchmarks of one thrust allocation: the paper ROV's square selection, and the
//! BlueROV2 Heavy's eight thrusters with and without saturation (redistribution) and with a
//! declared dead thruster.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector6;
use umv_plant::{Allocator, VehicleDescription};

fn allocation(c: &mut Criterion) {
    let paper = Allocator::paper_rov(50.0).expect("valid allocator");
    let within = Vector6::new(40.0, 20.0, -15.0, 0.0, 0.0, 0.0);
    let beyond = Vector6::new(90.0, 0.0, 0.0, 0.0, 0.0, 5.0);
    let bluerov2 = VehicleDescription::bluerov2_heavy()
        .allocator::<8>()
        .expect("valid allocator");
    let mut dead = bluerov2.clone();
    dead.set_thruster_efficiency(2, 0.0).expect("valid");
    let met = Vector6::new(40.0, 10.0, -5.0, 0.0, 0.0, 2.0);
    let saturating = Vector6::new(120.0, 30.0, -5.0, 0.0, 0.0, 5.0);
    one(c, "paper_allocate_moderate_demand", &paper, &within);
    one(c, "paper_allocate_excess_demand", &paper, &beyond);
    one(c, "bluerov2_allocate_moderate_demand", &bluerov2, &met);
    one(c, "bluerov2_allocate_excess_demand", &bluerov2, &saturating);
    one(
        c,
        "bluerov2_dead_thruster_allocate_moderate_demand",
        &dead,
        &met,
    );
    one(
        c,
        "bluerov2_dead_thruster_allocate_excess_demand",
        &dead,
        &saturating,
    );
}

fn one<const M: usize>(
    c: &mut Criterion,
    name: &str,
    allocator: &Allocator<M>,
    demand: &Vector6<f64>,
) {
    c.bench_function(name, |b| {
        b.iter(|| allocator.allocate(black_box(demand)).expect("finite"));
    });
}

criterion_group!(benches, allocation);
criterion_main!(benches);
