//! Warm-started solves, as the controller makes them every sample: the target moved a little
//! since the previous control, which is the warm start.
//!
//! Problems are seeded random well-conditioned models from the test suite's generator.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use umv_inverse::{InputModel, Limits, Solver, Vector, siso};

#[path = "../tests/common.rs"]
#[allow(dead_code)]
mod common;

use common::{naive_value, random_vector, rng, well_conditioned};

/// Benchmarks `Solver::solve` on an `r × n` degree-`N` model, warm-started 0.01 per input from
/// the solution.
fn bench_solve(c: &mut Criterion, name: &str, r: usize, n: usize, degree: usize, limits: &Limits) {
    let mut rng = rng(2024);
    let model = well_conditioned(&mut rng, r, n, degree);
    let u_star = random_vector(&mut rng, n, 0.8);
    let warm_start = u_star + random_vector(&mut rng, n, 0.01);
    let target = naive_value(&model, r, n, &u_star);
    let solver = Solver::default();
    let (_, report) = solver
        .solve(&model, &target, &warm_start, limits)
        .expect("finite problem");
    assert!(report.converged, "{name}: {report:?}");
    eprintln!(
        "{name}: {} iterations, residual {:e}",
        report.iterations, report.residual_norm
    );
    c.bench_function(name, |b| {
        b.iter(|| {
            solver
                .solve(
                    black_box(&model),
                    black_box(&target),
                    black_box(&warm_start),
                    black_box(limits),
                )
                .expect("finite problem")
        });
    });
}

fn solves(c: &mut Criterion) {
    let box3 = Limits::symmetric(3, 1.0).expect("valid");
    bench_solve(c, "newton 3x3 N=3 warm", 3, 3, 3, &box3);
    bench_solve(
        c,
        "newton 6x6 N=3 warm",
        6,
        6,
        3,
        &Limits::symmetric(6, 1.0).expect("valid"),
    );
    bench_solve(
        c,
        "gauss-newton 3x2 N=3 warm",
        3,
        2,
        3,
        &Limits::symmetric(2, 1.0).expect("valid"),
    );
    bench_solve(
        c,
        "min-norm 2x4 N=3 warm",
        2,
        4,
        3,
        &Limits::symmetric(4, 1.0).expect("valid"),
    );
}

fn model_evaluation(c: &mut Criterion) {
    let mut rng = rng(2024);
    let model = well_conditioned(&mut rng, 3, 3, 3);
    let u = random_vector(&mut rng, 3, 0.8);
    c.bench_function("polynomial 3x3 N=3 value_and_jacobian", |b| {
        b.iter(|| {
            let mut value = Vector::zeros();
            let mut jacobian = umv_inverse::Matrix::zeros();
            black_box(&model).value_and_jacobian(black_box(&u), &mut value, &mut jacobian);
            (value, jacobian)
        });
    });
}

fn siso_roots(c: &mut Criterion) {
    let model = {
        let mut model = umv_inverse::PolynomialModel::new(1, 1, 3).expect("valid");
        for (j, b) in [1.0, 0.2, -0.1].into_iter().enumerate() {
            model
                .set_coefficient(j + 1, &umv_inverse::Matrix::repeat(b))
                .expect("finite");
        }
        model
    };
    let limits = Limits::symmetric(1, 1.0).expect("valid");
    let target = naive_value(&model, 1, 1, &Vector::repeat(0.3))[0];
    c.bench_function("siso companion N=3", |b| {
        b.iter(|| {
            siso::solve(
                black_box(&model),
                black_box(target),
                black_box(0.29),
                black_box(&limits),
            )
            .expect("finite problem")
        });
    });
}

criterion_group!(benches, model_evaluation, solves, siso_roots);
criterion_main!(benches);
