//! Criterion benchmarks of one plant step at h = 0.01 s (one RK4 step, no substeps).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Vector3, Vector6};
use umv_plant::{Allocator, Plant, Rov, UsvPaper, UsvPaperParams};

fn rov_step(c: &mut Criterion) {
    // A moving, tilted vehicle so that every term of Eq. 63 is non-trivial.
    let mut rov = Rov::paper()
        .and_then(|r| {
            r.with_initial_state(
                &Vector3::new(1.0, 2.0, 3.0),
                &Vector3::new(0.1, -0.05, 0.3),
                &Vector6::new(0.3, 0.1, -0.05, 0.02, 0.01, 0.05),
            )
        })
        .expect("valid paper ROV");
    rov.set_current_ned(&Vector3::new(0.2, -0.1, 0.0))
        .expect("finite current");
    let forces = [20.0, 15.0, -10.0, 5.0];
    c.bench_function("rov_rk4_step", |b| {
        b.iter(|| {
            rov.step(black_box(0.01), black_box(&forces))
                .expect("finite step");
            rov.reset();
        });
    });

    let allocator = Allocator::paper_rov(50.0).expect("valid allocator");
    let demand = Vector6::new(40.0, 20.0, -15.0, 0.0, 0.0, 0.0);
    c.bench_function("rov_allocate", |b| {
        b.iter(|| {
            allocator
                .allocate(black_box(&demand))
                .expect("finite demand")
        });
    });
}

fn usv_step(c: &mut Criterion) {
    let mut usv = UsvPaper::new(UsvPaperParams::default()).expect("valid USV");
    let input = [0.1, 0.5];
    c.bench_function("usv_paper_rk4_step", |b| {
        b.iter(|| {
            usv.step(black_box(0.01), black_box(&input))
                .expect("finite step");
            usv.reset();
        });
    });
}

criterion_group!(benches, rov_step, usv_step);
criterion_main!(benches);
