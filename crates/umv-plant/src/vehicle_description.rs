//! A 6-DOF vehicle as plain data: what a scenario or a `vehicles/*.toml` file says, checked
//! by [`VehicleDescription::validate`] and turned into the ROV model (Eq. 63), its allocator
//! and its thruster actuators.
//!
//! The description holds the terms of Eq. 63 in SNAME notation (Fossen 2011):
//!
//! ```text
//! M_RB   = [m I₃, −m S(r_G); m S(r_G), I_g − m S(r_G)²]   from mass, r_G and inertia I_g about CG,
//!          or given directly (then its m S(r_G) block must agree with r_G)
//! M_A    = diag(…) or a full symmetric 6×6;  M = M_RB + M_A must be positive definite
//! D(ν_r) = D_l + diag(d_q)|ν_r|   (coefficients ≥ 0: −X_u, −X_u|u|, …)
//! g(η)   = −[(W − B) k; (W r_G − B r_B) × k]
//! τ      = Σ_i [d_i f_i; r_i × d_i f_i] = T f,   d_i the unit thrust direction at r_i (BODY)
//! ```
//!
//! Each thruster is given by its position and direction (T's column computed as above; the
//! direction normalised) or, where a source publishes T rather than the geometry (Table 2 of
//! the paper), by its column of T directly. Each has force limits, an allocation weight, and
//! optionally a first-order lag and a thrust curve ([`crate::actuator`]). The DOFs the
//! allocator must meet are listed; the selected rows of T must have full rank.

use nalgebra::{DMatrix, Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::actuator::{ActuatorParams, ThrustCurve, ThrusterActuators};
use crate::damping::Damping;
use crate::error::{
    check_all_finite, check_non_negative, check_positive, check_substeps, in_field,
};
use crate::restoring::Restoring;
use crate::rigid_body::{
    SYMMETRY_TOLERANCE, check_symmetric, check_symmetric_positive_definite, rigid_body_mass_matrix,
};
use crate::rov::{Rov, RovParams};
use crate::thrusters::{Allocator, DofSelection, RANK_TOLERANCE, singular_value_range};
use crate::{PlantError, kinematics::skew};

/// A complete 6-DOF vehicle (see module docs). Units are SI throughout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleDescription {
    /// A name for reports.
    pub name: String,
    /// M_RB and the centre of gravity r_G.
    pub rigid_body: RigidBodyDescription,
    /// M_A (zero if absent).
    #[serde(default)]
    pub added_mass: Option<Matrix6Description>,
    /// Linear and quadratic damping.
    pub damping: DampingDescription,
    /// W, weight (N), ≥ 0.
    pub weight_n: f64,
    /// B, buoyancy (N), ≥ 0.
    pub buoyancy_n: f64,
    /// r_B, centre of buoyancy in BODY (m).
    pub centre_of_buoyancy_m: [f64; 3],
    /// A constant ocean current in NED (m/s); zero if absent.
    #[serde(default)]
    pub current_ned_mps: [f64; 3],
    /// The thrusters, in input order.
    pub thrusters: Vec<ThrusterDescription>,
    /// The DOFs the allocator must meet.
    pub allocated_dofs: Vec<Dof>,
    /// RK4 substeps per sample (≥ 1; 1 if absent).
    #[serde(default = "one")]
    pub substeps: usize,
}

fn one() -> usize {
    1
}

/// The rigid body: r_G and either mass with inertia or M_RB itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBodyDescription {
    /// r_G, centre of gravity in BODY (m).
    pub centre_of_gravity_m: [f64; 3],
    /// m (kg), > 0; with `inertia_kgm2`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// I_g, inertia about CG (kg·m²), symmetric positive definite; with `mass_kg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_kgm2: Option<Matrix3Description>,
    /// M_RB about the body origin given directly (rows), instead of mass and inertia.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[[f64; 6]; 6]>,
}

/// A symmetric 3×3 matrix: its diagonal, or all of it (rows).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Matrix3Description {
    /// diag(a, b, c).
    Diagonal([f64; 3]),
    /// The full matrix, by rows.
    Full([[f64; 3]; 3]),
}

/// A 6×6 matrix: its diagonal, or all of it (rows).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
// Plain data read once at construction: 288 bytes inline are simpler than a box.
#[allow(clippy::large_enum_variant)]
pub enum Matrix6Description {
    /// diag(…) over [surge, sway, heave, roll, pitch, yaw].
    Diagonal([f64; 6]),
    /// The full matrix, by rows.
    Full([[f64; 6]; 6]),
}

impl Matrix3Description {
    /// The matrix.
    #[must_use]
    pub fn matrix(&self) -> Matrix3<f64> {
        match self {
            Self::Diagonal(d) => Matrix3::from_diagonal(&Vector3::from(*d)),
            Self::Full(rows) => Matrix3::from_fn(|i, j| rows[i][j]),
        }
    }
}

impl Matrix6Description {
    /// The matrix.
    #[must_use]
    pub fn matrix(&self) -> Matrix6<f64> {
        match self {
            Self::Diagonal(d) => Matrix6::from_diagonal(&Vector6::from(*d)),
            Self::Full(rows) => Matrix6::from_fn(|i, j| rows[i][j]),
        }
    }
}

/// Damping coefficients, the negatives of the hydrodynamic derivatives (all ≥ 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingDescription {
    /// D_l: −X_u, −Y_v, … (N·s/m, N·m·s/rad); a full matrix needs a positive semidefinite
    /// symmetric part.
    pub linear: Matrix6Description,
    /// d_q: −X_u|u|, −Y_v|v|, … (N·s²/m², N·m·s²/rad²), each ≥ 0.
    pub quadratic: [f64; 6],
}

/// One thruster (see module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterDescription {
    /// r_i, where the thrust acts, in BODY (m); with `direction`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_m: Option<[f64; 3]>,
    /// d_i, the direction of positive thrust in BODY (normalised; not zero); with
    /// `position_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    /// The thruster's column of T, [X, Y, Z, K, M, N] per newton, instead of position and
    /// direction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub configuration_column: Option<[f64; 6]>,
    /// f_min (N), ≤ 0; may be `-inf`.
    pub min_force_n: f64,
    /// f_max (N), ≥ 0; may be `inf`.
    pub max_force_n: f64,
    /// Allocation weight (> 0; 1 if absent): a larger weight makes the thruster work less.
    #[serde(default = "unit_weight")]
    pub allocation_weight: f64,
    /// τ_lag (s) of a first-order lag; none if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_constant_s: Option<f64>,
    /// Thrust curve F(V) = c₀ + c₁V + … (N) of the normalised command V ∈ [−1, 1],
    /// coefficients in ascending powers; the input is the force itself if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust_curve_n: Option<Vec<f64>>,
}

fn unit_weight() -> f64 {
    1.0
}

/// A degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dof {
    /// x, force X.
    Surge,
    /// y, force Y.
    Sway,
    /// z, force Z.
    Heave,
    /// φ, moment K.
    Roll,
    /// θ, moment M.
    Pitch,
    /// ψ, moment N.
    Yaw,
}

/// The names of the six DOFs, in order.
const DOF_NAMES: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];

impl Dof {
    /// Index 0 (surge) … 5 (yaw).
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }
}

impl ThrusterDescription {
    /// The thruster's column of T: [d; r × d] with d normalised, or the given column.
    ///
    /// # Errors
    /// [`PlantError::ExclusiveFields`] unless exactly one of position-and-direction or
    /// `configuration_column` is given; [`PlantError::NonFinite`]; [`PlantError::OutOfRange`]
    /// for a zero direction. Field paths are relative to the thruster.
    pub fn configuration_column(&self) -> Result<Vector6<f64>, PlantError> {
        match (self.position_m, self.direction, self.configuration_column) {
            (Some(r), Some(d), None) => {
                let r = Vector3::from(r);
                let d = Vector3::from(d);
                check_all_finite(r.iter(), "thruster position").map_err(in_field("position_m"))?;
                check_all_finite(d.iter(), "thruster direction").map_err(in_field("direction"))?;
                let norm = d.norm();
                if norm <= f64::MIN_POSITIVE {
                    return Err(in_field("direction")(PlantError::OutOfRange {
                        what: "thruster direction norm",
                        value: norm,
                        min: f64::MIN_POSITIVE,
                        max: f64::INFINITY,
                    }));
                }
                let d = d / norm;
                let moment = r.cross(&d);
                Ok(Vector6::new(d.x, d.y, d.z, moment.x, moment.y, moment.z))
            }
            (None, None, Some(column)) => {
                check_all_finite(column.iter(), "thruster configuration column")
                    .map_err(in_field("configuration_column"))?;
                Ok(Vector6::from(column))
            }
            _ => Err(PlantError::ExclusiveFields {
                alternatives: "`position_m` with `direction`, or `configuration_column`",
            }),
        }
    }

    /// The actuator parameters (limits, lag, thrust curve).
    ///
    /// # Errors
    /// [`ThrustCurve::new`]'s and [`ActuatorParams::validate`]'s errors, with the field.
    pub fn actuator(&self) -> Result<ActuatorParams, PlantError> {
        let thrust_curve = match &self.thrust_curve_n {
            Some(c) => Some(ThrustCurve::new(c).map_err(in_field("thrust_curve_n"))?),
            None => None,
        };
        let params = ActuatorParams {
            min_force_n: self.min_force_n,
            max_force_n: self.max_force_n,
            time_constant_s: self.time_constant_s,
            thrust_curve,
        };
        params.validate()?;
        Ok(params)
    }
}

impl VehicleDescription {
    /// M_RB about the body origin.
    ///
    /// # Errors
    /// [`PlantError::ExclusiveFields`] unless exactly one of mass-and-inertia or `matrix` is
    /// given; [`rigid_body_mass_matrix`]'s errors; for a given matrix, not symmetric positive
    /// definite or ([`PlantError::Inconsistent`]) a coupling block other than m S(r_G) with
    /// m = M_RB₁₁. Each error names its field.
    pub fn rigid_body_mass(&self) -> Result<Matrix6<f64>, PlantError> {
        let body = &self.rigid_body;
        let r_g = Vector3::from(body.centre_of_gravity_m);
        check_all_finite(r_g.iter(), "centre of gravity")
            .map_err(in_field("rigid_body.centre_of_gravity_m"))?;
        match (body.mass_kg, &body.inertia_kgm2, &body.matrix) {
            (Some(mass), Some(inertia), None) => {
                check_positive(mass, "mass (kg)").map_err(in_field("rigid_body.mass_kg"))?;
                rigid_body_mass_matrix(mass, &r_g, &inertia.matrix())
                    .map_err(in_field("rigid_body.inertia_kgm2"))
            }
            (None, None, Some(rows)) => {
                let m = Matrix6::from_fn(|i, j| rows[i][j]);
                check_symmetric_positive_definite(&m, "rigid-body mass matrix M_RB")
                    .map_err(in_field("rigid_body.matrix"))?;
                let coupling = m.fixed_view::<3, 3>(3, 0) - skew(&r_g) * m[(0, 0)];
                let mismatch = coupling.amax();
                if mismatch > SYMMETRY_TOLERANCE * m.amax() {
                    return Err(in_field("rigid_body.centre_of_gravity_m")(
                        PlantError::Inconsistent {
                            what: "r_G and the m S(r_G) block of rigid_body.matrix",
                            mismatch,
                        },
                    ));
                }
                Ok(m)
            }
            _ => Err(in_field("rigid_body")(PlantError::ExclusiveFields {
                alternatives: "`mass_kg` with `inertia_kgm2`, or `matrix`",
            })),
        }
    }

    /// M_A (zero if absent).
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] / [`PlantError::NotSymmetric`] naming `added_mass`.
    pub fn added_mass(&self) -> Result<Matrix6<f64>, PlantError> {
        let m_a = self
            .added_mass
            .as_ref()
            .map_or_else(Matrix6::zeros, Matrix6Description::matrix);
        check_symmetric(&m_a, "added-mass matrix M_A").map_err(in_field("added_mass"))?;
        Ok(m_a)
    }

    /// The damping.
    ///
    /// # Errors
    /// [`Damping::validate`]'s errors (negative or non-dissipative damping), naming `damping`.
    pub fn damping(&self) -> Result<Damping, PlantError> {
        let damping = Damping {
            linear: self.damping.linear.matrix(),
            quadratic: Vector6::from(self.damping.quadratic),
        };
        damping.validate().map_err(in_field("damping"))?;
        Ok(damping)
    }

    /// Weight, buoyancy and where they act.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] / [`PlantError::OutOfRange`] (negative W or B), naming
    /// `weight_n`, `buoyancy_n` or `centre_of_buoyancy_m`.
    pub fn restoring(&self) -> Result<Restoring, PlantError> {
        check_non_negative(self.weight_n, "weight (N)").map_err(in_field("weight_n"))?;
        check_non_negative(self.buoyancy_n, "buoyancy (N)").map_err(in_field("buoyancy_n"))?;
        check_all_finite(self.centre_of_buoyancy_m.iter(), "centre of buoyancy")
            .map_err(in_field("centre_of_buoyancy_m"))?;
        Ok(Restoring {
            weight_n: self.weight_n,
            buoyancy_n: self.buoyancy_n,
            centre_of_gravity_m: Vector3::from(self.rigid_body.centre_of_gravity_m),
            centre_of_buoyancy_m: Vector3::from(self.centre_of_buoyancy_m),
        })
    }

    /// T (6×m), one column per thruster.
    ///
    /// # Errors
    /// [`ThrusterDescription::configuration_column`]'s errors, naming `thrusters[i]`.
    pub fn thruster_configuration(&self) -> Result<DMatrix<f64>, PlantError> {
        let mut t = DMatrix::zeros(6, self.thrusters.len());
        for (i, thruster) in self.thrusters.iter().enumerate() {
            let column = thruster
                .configuration_column()
                .map_err(in_field(format!("thrusters[{i}]")))?;
            t.set_column(i, &column);
        }
        Ok(t)
    }

    /// The allocator's DOF selection.
    #[must_use]
    pub fn dof_selection(&self) -> DofSelection {
        let mut dofs = [false; 6];
        for dof in &self.allocated_dofs {
            dofs[dof.index()] = true;
        }
        DofSelection { dofs }
    }

    /// Checks the whole description: every term above, M = M_RB + M_A positive definite,
    /// at least one thruster, each thruster valid, 1 ≤ selected DOFs ≤ thrusters, and the
    /// selected rows of T (weighted as the allocator weighs them) of full rank.
    ///
    /// # Errors
    /// The first problem, as [`PlantError::InField`] naming the field, around the typed
    /// error (e.g. [`PlantError::NotPositiveDefinite`] with the smallest eigenvalue,
    /// [`PlantError::UnreachableDof`] naming the DOF the thrusters cannot produce).
    pub fn validate(&self) -> Result<(), PlantError> {
        let m_rb = self.rigid_body_mass()?;
        let m_a = self.added_mass()?;
        check_symmetric_positive_definite(&(m_rb + m_a), "mass matrix M = M_RB + M_A")
            .map_err(in_field("added_mass"))?;
        self.damping()?;
        self.restoring()?;
        check_all_finite(self.current_ned_mps.iter(), "ocean current")
            .map_err(in_field("current_ned_mps"))?;
        check_substeps(self.substeps).map_err(in_field("substeps"))?;
        if self.thrusters.is_empty() {
            return Err(in_field("thrusters")(PlantError::Dimension {
                what: "thrusters (at least one)",
                expected: 1,
                got: 0,
            }));
        }
        let t = self.thruster_configuration()?;
        for (i, thruster) in self.thrusters.iter().enumerate() {
            let field = in_field(format!("thrusters[{i}]"));
            thruster.actuator().map_err(field)?;
            check_positive(thruster.allocation_weight, "allocation weight")
                .map_err(in_field(format!("thrusters[{i}].allocation_weight")))?;
        }
        self.check_rank(&t).map_err(in_field("allocated_dofs"))
    }

    /// The selected rows of T have full rank: adds them one by one and names the first that
    /// adds none.
    fn check_rank(&self, t: &DMatrix<f64>) -> Result<(), PlantError> {
        let selection = self.dof_selection();
        let selected = selection.count();
        if selected == 0 || selected > self.thrusters.len() {
            return Err(PlantError::Dimension {
                what: "selected DOFs (1 ..= number of thrusters)",
                expected: self.thrusters.len(),
                got: selected,
            });
        }
        let mut rows = Vec::with_capacity(selected);
        for dof in selection.indices() {
            rows.push(dof);
            let a = DMatrix::from_fn(rows.len(), t.ncols(), |i, j| {
                t[(rows[i], j)] / self.thrusters[j].allocation_weight.sqrt()
            });
            let (min, max) = singular_value_range(a);
            if min.is_nan() || min <= RANK_TOLERANCE * max {
                return Err(PlantError::UnreachableDof {
                    dof: DOF_NAMES[dof],
                    rank: rows.len() - 1,
                    selected,
                });
            }
        }
        Ok(())
    }

    /// The ROV model's parameters for a vehicle with `M` thrusters (unit thruster gains).
    ///
    /// # Errors
    /// [`VehicleDescription::validate`]'s errors; [`PlantError::Dimension`] if the
    /// description does not have `M` thrusters.
    pub fn rov_params<const M: usize>(&self) -> Result<RovParams<M>, PlantError> {
        self.validate()?;
        let t = self.configuration_matrix::<M>()?;
        Ok(RovParams {
            rigid_body_mass: self.rigid_body_mass()?,
            added_mass: self.added_mass()?,
            damping: self.damping()?,
            restoring: self.restoring()?,
            thruster_configuration: t,
            thruster_gains: SVector::repeat(1.0),
            substeps: self.substeps,
        })
    }

    /// The ROV model at rest at the origin, with the description's current set.
    ///
    /// # Errors
    /// As [`VehicleDescription::rov_params`].
    pub fn rov<const M: usize>(&self) -> Result<Rov<M>, PlantError> {
        let mut rov = Rov::new(self.rov_params::<M>()?)?;
        rov.set_current_ned(&Vector3::from(self.current_ned_mps))?;
        Ok(rov)
    }

    /// The allocator: T, the allocated DOFs, the weights and the force limits.
    ///
    /// # Errors
    /// As [`VehicleDescription::rov_params`].
    pub fn allocator<const M: usize>(&self) -> Result<Allocator<M>, PlantError> {
        self.validate()?;
        let t = self.configuration_matrix::<M>()?;
        let per_thruster = |f: fn(&ThrusterDescription) -> f64| {
            SVector::<f64, M>::from_fn(|j, _| f(&self.thrusters[j]))
        };
        Allocator::new(
            &t,
            self.dof_selection(),
            &per_thruster(|t| t.allocation_weight),
            &per_thruster(|t| t.min_force_n),
            &per_thruster(|t| t.max_force_n),
        )
    }

    /// The thruster actuators (limits, lags, thrust curves), at rest.
    ///
    /// # Errors
    /// As [`VehicleDescription::rov_params`].
    pub fn actuators<const M: usize>(&self) -> Result<ThrusterActuators<M>, PlantError> {
        self.validate()?;
        self.check_thruster_count::<M>()?;
        let mut params = [ActuatorParams::ideal(0.0); M];
        for (p, thruster) in params.iter_mut().zip(&self.thrusters) {
            *p = thruster.actuator()?;
        }
        ThrusterActuators::new(params)
    }

    fn check_thruster_count<const M: usize>(&self) -> Result<(), PlantError> {
        if self.thrusters.len() == M {
            Ok(())
        } else {
            Err(in_field("thrusters")(PlantError::Dimension {
                what: "thrusters (as many as the model is built for)",
                expected: M,
                got: self.thrusters.len(),
            }))
        }
    }

    fn configuration_matrix<const M: usize>(&self) -> Result<SMatrix<f64, 6, M>, PlantError> {
        self.check_thruster_count::<M>()?;
        let t = self.thruster_configuration()?;
        Ok(SMatrix::from_fn(|i, j| t[(i, j)]))
    }
}
