//! A floor for the ROV step, not the plant: the arithmetic of `steps` steps of `rov_steps`
//! (the paper ROV of Table 2 from a moving, tilted state in a current, thruster forces
//! [20, 15, −10, 5] N, h = 0.01 s: one RK4 step, then a reset) as a bare kernel in fixed-size
//! arrays, with nothing else: no nalgebra, no input or divergence checks, no thruster faults,
//! no substep-rate estimate (this state takes one substep) and no added-mass branch
//! (M_A = 0). It keeps the sparsity the plant exploits for this vehicle (block-diagonal M_RB
//! and M⁻¹, diagonal D_l) and nothing more, in the plant's order of operations. The constants
//! come from the real `Rov` once at start-up, and before timing the kernel runs beside the
//! plant and must reproduce its states. A measurement of how much of the plant's step is
//! arithmetic (docs/PERFORMANCE.md). Instructions per step = the difference of two runs'
//! counts over the difference of their step counts (docs/PERFORMANCE.md, "Instruction
//! counts"):
//!
//! ```text
//! cargo build --profile bench -p umv-plant --example rov_floor
//! valgrind --tool=callgrind target/release/examples/rov_floor 10000
//! valgrind --tool=callgrind target/release/examples/rov_floor 20000
//! ```

use std::hint::black_box;

use nalgebra::{Matrix6, Vector3, Vector6};
use umv_plant::rk4::substeps_for_rate;
use umv_plant::{Plant, PlantError, ROV_STATE_DIM, Rov};

/// The state [u, v, w, p, q, r, q₀, q₁, q₂, q₃, x, y, z], as the plant's.
const N: usize = ROV_STATE_DIM;
/// The paper ROV's thrusters.
const THRUSTERS: usize = 4;
/// Steps of the side-by-side check before timing.
const CHECK_STEPS: usize = 2_000;
/// Largest allowed difference between plant and kernel state entries, relative to
/// max(|plant|, |kernel|, [`NEAR_ZERO`]).
const TOLERANCE: f64 = 1e-12;
/// Below this magnitude an entry is compared absolutely (scaled by this value).
const NEAR_ZERO: f64 = 1e-3;

/// A 3 × 3 block by columns (as nalgebra stores it).
type Block = [[f64; 3]; 3];

/// The ROV step as a kernel: the plant's constants, its state and the state a reset returns to.
struct Floor {
    /// T diag(g ∘ e), by columns.
    thrust_map: [[f64; 6]; THRUSTERS],
    /// τ_d.
    disturbance: [f64; 6],
    /// The diagonal blocks of M_RB (its off-diagonal blocks are zero: r_G = 0).
    rigid_body_mass: [Block; 2],
    /// The diagonal blocks of M⁻¹ (its off-diagonal blocks are zero).
    mass_inverse: [Block; 2],
    /// The diagonal of D_l (its off-diagonal entries are zero).
    linear_damping: [f64; 6],
    /// d_q.
    quadratic_damping: [f64; 6],
    /// −(W − B).
    negative_net_weight: f64,
    /// W r_G − B r_B.
    moment_arm: [f64; 3],
    /// v_c in NED.
    current: [f64; 3],
    state: [f64; N],
    initial_state: [f64; N],
}

/// Block (`i0`, `i0`) of a 6 × 6 matrix, by columns.
fn block(m: &Matrix6<f64>, i0: usize) -> Block {
    core::array::from_fn(|j| core::array::from_fn(|i| m[(i0 + i, i0 + j)]))
}

/// Whether every entry of `m` off the pattern `keep` is exactly zero.
fn zero_outside(m: &Matrix6<f64>, keep: fn(usize, usize) -> bool) -> bool {
    (0..6).all(|i| (0..6).all(|j| keep(i, j) || m[(i, j)] == 0.0))
}

fn same_block(i: usize, j: usize) -> bool {
    (i < 3) == (j < 3)
}

impl Floor {
    /// The kernel of `rov`'s vehicle and state, with the current `current` (there is no getter
    /// for it; the caller set it on `rov`). Panics unless `rov` has the structure the kernel
    /// assumes.
    fn of(rov: &Rov, current: &Vector3<f64>) -> Self {
        let params = rov.params();
        assert!(
            params.added_mass.iter().all(|v| *v == 0.0),
            "the kernel has no added mass"
        );
        assert!(
            rov.thruster_faults().stuck().iter().all(Option::is_none),
            "the kernel has no stuck thrusters"
        );
        // M = M_RB + M_A = M_RB (M_A = 0), after payload changes (none here).
        let mass = rov.mass_matrix();
        // M⁻¹ is not public: the plant's `invert_mass`, a Cholesky inverse.
        let mass_inverse = mass.cholesky().expect("positive definite mass").inverse();
        let linear = &params.damping.linear;
        assert!(zero_outside(&mass, same_block), "M_RB block diagonal");
        assert!(
            zero_outside(&mass_inverse, same_block),
            "M⁻¹ block diagonal"
        );
        assert!(zero_outside(linear, |i, j| i == j), "D_l diagonal");
        // `Restoring::negative_net_weight` and `moment_arm` are crate-private: the same
        // expressions.
        let restoring = rov.restoring();
        let arm = restoring.centre_of_gravity_m * restoring.weight_n
            - restoring.centre_of_buoyancy_m * restoring.buoyancy_n;
        let efficiency = rov.thruster_efficiency();
        let state: [f64; N] = core::array::from_fn(|i| rov.state()[i]);
        Self {
            // The plant's `update_thrust_map`: column j scaled by g_j e_j.
            thrust_map: core::array::from_fn(|j| {
                let g = params.thruster_gains[j] * efficiency[j];
                core::array::from_fn(|i| params.thruster_configuration[(i, j)] * g)
            }),
            // τ_d has no getter; the example never sets it, so it is the plant's initial zero.
            disturbance: [0.0; 6],
            rigid_body_mass: [block(&mass, 0), block(&mass, 3)],
            mass_inverse: [block(&mass_inverse, 0), block(&mass_inverse, 3)],
            linear_damping: core::array::from_fn(|i| linear[(i, i)]),
            quadratic_damping: core::array::from_fn(|i| params.damping.quadratic[i]),
            negative_net_weight: -(restoring.weight_n - restoring.buoyancy_n),
            moment_arm: [arm.x, arm.y, arm.z],
            current: [current.x, current.y, current.z],
            state,
            initial_state: state,
        }
    }

    /// τ = T diag(g ∘ e) f + τ_d, each row summed over the columns in order (nalgebra's gemv).
    #[inline]
    fn thrust(&self, forces: &[f64; THRUSTERS]) -> [f64; 6] {
        let t = &self.thrust_map;
        core::array::from_fn(|i| {
            t[0][i] * forces[0]
                + t[1][i] * forces[1]
                + t[2][i] * forces[2]
                + t[3][i] * forces[3]
                + self.disturbance[i]
        })
    }

    /// The plant's `Rov::derivative` for M_A = 0, block-diagonal M_RB and M⁻¹ and diagonal D_l.
    /// Inlined into the step (in `rov_steps` the plant's is an outlined call); that takes
    /// about 50 instructions and 12 ns off a step here.
    #[inline(always)]
    fn derivative(&self, x: &[f64; N], tau: &[f64; 6]) -> [f64; N] {
        let [u, v, w, p, q, r, a, b, c, d, ..] = *x;
        // |q|² R(q/|q|) and 1/|q|² (`scaled_rotation_from_quaternion`).
        let (aa, bb, cc, dd) = (a * a, b * b, c * c, d * d);
        let (ab, ac, ad) = (a * b, a * c, a * d);
        let (bc, bd, cd) = (b * c, b * d, c * d);
        let (r00, r01, r02) = (aa + bb - cc - dd, 2.0 * (bc - ad), 2.0 * (bd + ac));
        let (r10, r11, r12) = (2.0 * (bc + ad), aa - bb + cc - dd, 2.0 * (cd - ab));
        let (r20, r21, r22) = (2.0 * (bd - ac), 2.0 * (cd + ab), aa - bb - cc + dd);
        let inv_norm2 = 1.0 / (aa + bb + cc + dd);

        // η̇₁ = R v (by columns, then scaled) and q̇ = T_q(q) ω (`quaternion_rate`).
        let position_rate = [
            (r00 * u + r01 * v + r02 * w) * inv_norm2,
            (r10 * u + r11 * v + r12 * w) * inv_norm2,
            (r20 * u + r21 * v + r22 * w) * inv_norm2,
        ];
        let quaternion_rate = [
            0.5 * (-b * p - c * q - d * r),
            0.5 * (a * p - d * q + c * r),
            0.5 * (d * p + a * q - b * r),
            0.5 * (-c * p + b * q + a * r),
        ];

        // g(η) from k = Rᵀe₃ (`force_from_constants`: f = k (−(W − B)), m = k × arm).
        let k = [r20 * inv_norm2, r21 * inv_norm2, r22 * inv_norm2];
        let arm = &self.moment_arm;
        let nnw = self.negative_net_weight;
        let restoring = [
            k[0] * nnw,
            k[1] * nnw,
            k[2] * nnw,
            k[1] * arm[2] - k[2] * arm[1],
            k[2] * arm[0] - k[0] * arm[2],
            k[0] * arm[1] - k[1] * arm[0],
        ];

        // v_c^b = Rᵀ v_c (column dot products) and ν_r = ν − [v_c^b; 0].
        let vc = &self.current;
        let current_body = [
            (r00 * vc[0] + r10 * vc[1] + r20 * vc[2]) * inv_norm2,
            (r01 * vc[0] + r11 * vc[1] + r21 * vc[2]) * inv_norm2,
            (r02 * vc[0] + r12 * vc[1] + r22 * vc[2]) * inv_norm2,
        ];
        let nu_r = [
            u - current_body[0],
            v - current_body[1],
            w - current_body[2],
            p,
            q,
            r,
        ];

        // M_RB ν as two 3 × 3 products and C_RB(ν)ν from the momenta (`coriolis_from_momenta`).
        let [m0, m1, m2] = mul3(&self.rigid_body_mass[0], [u, v, w]);
        let [m3, m4, m5] = mul3(&self.rigid_body_mass[1], [p, q, r]);
        let coriolis = [
            q * m2 - r * m1,
            r * m0 - p * m2,
            p * m1 - q * m0,
            v * m2 - w * m1 + q * m5 - r * m4,
            w * m0 - u * m2 + r * m3 - p * m5,
            u * m1 - v * m0 + p * m4 - q * m3,
        ];

        // D(ν_r)ν_r element-wise (`diagonal_damping`) and M ν̇ = τ − C ν − D ν_r − g.
        let rhs: [f64; 6] = core::array::from_fn(|i| {
            let vr = nu_r[i];
            let damping = self.linear_damping[i] * vr + self.quadratic_damping[i] * (vr.abs() * vr);
            tau[i] - coriolis[i] - damping - restoring[i]
        });
        let [du, dv, dw] = mul3(&self.mass_inverse[0], [rhs[0], rhs[1], rhs[2]]);
        let [dp, dq, dr] = mul3(&self.mass_inverse[1], [rhs[3], rhs[4], rhs[5]]);
        [
            du,
            dv,
            dw,
            dp,
            dq,
            dr,
            quaternion_rate[0],
            quaternion_rate[1],
            quaternion_rate[2],
            quaternion_rate[3],
            position_rate[0],
            position_rate[1],
            position_rate[2],
        ]
    }

    /// One sample: one RK4 step of h (`rk4_step` with one substep), then the quaternion
    /// renormalised. Not inlined, so that the work on the reset state cannot be hoisted out
    /// of the timed loop (the plant's derivative is an outlined call there, so nothing of its
    /// step is hoisted either).
    #[inline(never)]
    fn step(&mut self, h: f64, forces: &[f64; THRUSTERS]) {
        let tau = self.thrust(forces);
        let half = 0.5 * h;
        let sixth = h / 6.0;
        let x = self.state;
        let k1 = self.derivative(&x, &tau);
        let k2 = self.derivative(&core::array::from_fn(|i| x[i] + k1[i] * half), &tau);
        let k3 = self.derivative(&core::array::from_fn(|i| x[i] + k2[i] * half), &tau);
        let k4 = self.derivative(&core::array::from_fn(|i| x[i] + k3[i] * h), &tau);
        let mut y: [f64; N] =
            core::array::from_fn(|i| x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * sixth);
        // 1/|q| with nalgebra's four-entry dot product, (q₀² + q₂²) + (q₁² + q₃²).
        let [q0, q1, q2, q3] = [y[6], y[7], y[8], y[9]];
        let inverse_norm = 1.0 / ((q0 * q0 + q2 * q2) + (q1 * q1 + q3 * q3)).sqrt();
        for e in &mut y[6..10] {
            *e *= inverse_norm;
        }
        self.state = y;
    }

    fn reset(&mut self) {
        self.state = self.initial_state;
    }
}

/// M v for a 3 × 3 block by columns, each row summed over the columns in order.
#[inline(always)]
fn mul3(m: &Block, x: [f64; 3]) -> [f64; 3] {
    core::array::from_fn(|i| m[0][i] * x[0] + m[1][i] * x[1] + m[2][i] * x[2])
}

/// `rov_steps`' workload on the kernel: `steps` steps, each from the reset state.
fn run(floor: &mut Floor, forces: &[f64; THRUSTERS], steps: usize) -> f64 {
    let mut sum = 0.0;
    for _ in 0..steps {
        floor.step(black_box(0.01), black_box(forces));
        sum += floor.state[0];
        floor.reset();
    }
    sum
}

/// The difference of two state entries as the check counts it.
fn difference(plant: f64, kernel: f64) -> f64 {
    (plant - kernel).abs() / plant.abs().max(kernel.abs()).max(NEAR_ZERO)
}

/// The plant's `fastest_rate_per_s` (private) from its public parameters, for `state`.
fn fastest_rate_per_s(rov: &Rov, mass_inverse: &Matrix6<f64>, current_speed: f64) -> f64 {
    let damping = &rov.params().damping;
    let x = rov.state();
    let slope = |i: usize| {
        let speed = x[i].abs() + if i < 3 { current_speed } else { 0.0 };
        damping.linear.row(i).abs().sum() * mass_inverse[(i, i)]
            + 2.0 * damping.quadratic[i] * mass_inverse[(i, i)] * speed
    };
    let fastest = (0..6).map(slope).fold(0.0, f64::max);
    fastest + (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]).sqrt()
}

/// Runs the plant and the kernel side by side for [`CHECK_STEPS`] steps along one trajectory
/// (no reset) and over `rov_steps`' reset workload, and panics unless they agree.
fn check(rov: &mut Rov, floor: &mut Floor, forces: &[f64; THRUSTERS], current: &Vector3<f64>) {
    let h = 0.01;
    let mass_inverse = rov
        .mass_matrix()
        .cholesky()
        .expect("positive definite mass")
        .inverse();
    let configured = rov.params().substeps;
    let forces_vector = nalgebra::Vector4::from(*forces);

    // The derivative at the initial state against the plant's public one.
    let plant_rate = rov.state_derivative(&forces_vector);
    let kernel_rate = floor.derivative(&floor.state, &floor.thrust(forces));
    let worst_rate = (0..N)
        .map(|i| difference(plant_rate[i], kernel_rate[i]))
        .fold(0.0, f64::max);
    assert!(
        worst_rate <= TOLERANCE,
        "derivative differs by {worst_rate:e}"
    );

    let (mut worst, mut worst_at, mut identical) = (0.0_f64, (0, 0), 0_usize);
    let mut largest_rate_step = 0.0_f64;
    for step in 0..CHECK_STEPS {
        let rate = fastest_rate_per_s(rov, &mass_inverse, current.norm());
        largest_rate_step = largest_rate_step.max(h * rate);
        assert_eq!(
            substeps_for_rate(configured, h, rate),
            1,
            "step {step} would take more than one substep"
        );
        rov.step(h, forces).expect("finite plant step");
        floor.step(h, forces);
        for (i, (&a, &b)) in rov.state().iter().zip(&floor.state).enumerate() {
            let e = difference(a, b);
            identical += usize::from(a.to_bits() == b.to_bits());
            if e > worst {
                (worst, worst_at) = (e, (step, i));
            }
        }
    }
    println!(
        "check: {CHECK_STEPS} steps, worst difference {worst:e} (step {}, entry {}), \
         {identical} of {} entries bit-identical, derivative at the start {worst_rate:e}, \
         largest h·λ {largest_rate_step:.4} (one substep while ≤ 0.1)",
        worst_at.0,
        worst_at.1,
        CHECK_STEPS * N,
    );
    assert!(
        worst <= TOLERANCE,
        "kernel differs from the plant by {worst:e}"
    );

    // `rov_steps`' workload (a step from the reset state each time), both ways.
    rov.reset();
    floor.reset();
    let mut plant_sum = 0.0;
    for _ in 0..CHECK_STEPS {
        rov.step(black_box(h), black_box(forces))
            .expect("finite plant step");
        plant_sum += rov.state()[0];
        rov.reset();
    }
    let kernel_sum = run(floor, forces, CHECK_STEPS);
    assert!(
        difference(plant_sum, kernel_sum) <= TOLERANCE,
        "reset workload: plant {plant_sum}, kernel {kernel_sum}"
    );
}

fn main() -> Result<(), PlantError> {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    // As `rov_steps`.
    let current = Vector3::new(0.2, -0.1, 0.0);
    let mut rov = Rov::paper()?.with_initial_state(
        &Vector3::new(1.0, 2.0, 3.0),
        &Vector3::new(0.1, -0.05, 0.3),
        &Vector6::new(0.3, 0.1, -0.05, 0.02, 0.01, 0.05),
    )?;
    rov.set_current_ned(&current)?;
    let forces = [20.0, 15.0, -10.0, 5.0];
    let mut floor = Floor::of(&rov, &current);

    check(&mut rov, &mut floor, &forces, &current);
    floor.reset();

    let sum = run(&mut floor, &forces, steps);
    println!("{sum}");
    Ok(())
}
