//! The vehicle of a scenario and how controllers command it.

use serde::{Deserialize, Serialize};
use umv_plant::{Usv3DofParams, UsvPaperParams};

use crate::error::short;
use crate::field::{FieldError, non_negative, positive, refuse};

/// Largest RK4 substep count a scenario may ask for.
pub const MAX_SUBSTEPS: usize = 1000;

/// The vehicle and how controllers command it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantSpec {
    /// The 6-DOF ROV of Table 2 through its allocator: commands are the body-frame demand
    /// (X, Y, Z) in N, tracked outputs the NED position (x, y, z) in m; a shared auto-heading
    /// loop holds ψ = 0.
    Rov(RovSpec),
    /// The paper's USV experiment model: commands (rudder δ in rad, thruster command),
    /// tracked outputs (ψ in rad, surge speed u in m/s).
    UsvPaper(UsvPaperSpec),
    /// The 3-DOF surface vessel of Eqs. 74–76: commands (τ_r in N·m, τ_u in N), in the order
    /// of the tracked outputs they mainly drive (ψ, u).
    Usv3Dof(Usv3DofSpec),
    /// The MIMO bilinear check plant of Ali, Al-Sunni and Shafiq (2006)
    /// (`umv_plant::Bilinear`): discrete-time, two inputs, two outputs.
    Bilinear(BilinearSpec),
}

/// The ROV set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RovSpec {
    /// Per-thruster limit, N (`None`: unlimited, the paper's mode).
    #[serde(default)]
    pub thrust_limit_n: Option<f64>,
    /// The shared auto-heading loop.
    #[serde(default)]
    pub heading: HeadingHold,
    /// Diagonal of the added-mass matrix M_A (default zero, docs/DESIGN.md).
    #[serde(default)]
    pub added_mass_diagonal: Option<[f64; 6]>,
    /// Replaces Table 2's quadratic yaw damping 10.63 (for the sensitivity study).
    #[serde(default)]
    pub quadratic_yaw_damping: Option<f64>,
    /// RK4 substeps per sample.
    #[serde(default = "default_substeps")]
    pub substeps: usize,
}

fn default_substeps() -> usize {
    1
}

/// The auto-heading PD loop every ROV controller shares: N = −k_p ψ − k_d ψ̇ (ψ_ref = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HeadingHold {
    /// k_p, N·m/rad.
    pub kp: f64,
    /// k_d, N·m·s/rad.
    pub kd: f64,
}

impl Default for HeadingHold {
    /// k_p = 20 N·m/rad, k_d = 5 N·m·s/rad: with I_z = 9.59 kg·m² and Table 2's linear yaw
    /// damping 29.5 N·m·s/rad, a well-damped yaw loop of about 1.4 rad/s.
    fn default() -> Self {
        Self { kp: 20.0, kd: 5.0 }
    }
}

/// The paper's USV set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UsvPaperSpec {
    /// The model's parameters (Nomoto constants, sway speed, rudder and thruster limits).
    #[serde(default)]
    pub params: UsvPaperParams,
}

/// The 3-DOF surface-vessel set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Usv3DofSpec {
    /// The model's parameters (default CyberShip II).
    #[serde(default = "Usv3DofParams::cybership2")]
    pub params: Usv3DofParams,
    /// Limits on the commands (τ_r, τ_u), N·m and N (`None`: unlimited).
    #[serde(default)]
    pub force_limits: Option<[f64; 2]>,
}

/// The bilinear check plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BilinearSpec {
    /// |u_i| ≤ this (`None`: unlimited).
    #[serde(default)]
    pub input_limit: Option<f64>,
}

impl PlantSpec {
    /// Number of tracked outputs (= number of commands).
    pub fn tracked(&self) -> usize {
        match self {
            Self::Rov(_) => 3,
            Self::UsvPaper(_) | Self::Usv3Dof(_) | Self::Bilinear(_) => 2,
        }
    }

    /// Number of thrusters a fault event may name: the ROV's four, the paper USV's one.
    pub fn thrusters(&self) -> usize {
        match self {
            Self::Rov(_) => 4,
            Self::UsvPaper(_) => 1,
            Self::Usv3Dof(_) | Self::Bilinear(_) => 0,
        }
    }

    /// Length of an additive generalised force on this plant (ROV: 6, 3-DOF USV: 3), if
    /// it takes one.
    pub fn force_dim(&self) -> Option<usize> {
        match self {
            Self::Rov(_) => Some(6),
            Self::Usv3Dof(_) => Some(3),
            Self::UsvPaper(_) | Self::Bilinear(_) => None,
        }
    }

    /// Checks the set-up and the plant's own parameters; fields are relative to `plant`.
    ///
    /// # Errors
    ///
    /// The first refused field.
    pub fn validate(&self) -> Result<(), FieldError> {
        let limit = |field: &str, value: Option<f64>| match value {
            Some(v) if !positive(v) => refuse(
                field,
                format!("{} must be positive (omit it for no limit)", short(v)),
            ),
            _ => Ok(()),
        };
        match self {
            Self::Rov(rov) => {
                limit("thrust_limit_n", rov.thrust_limit_n)?;
                for (name, gain) in [("kp", rov.heading.kp), ("kd", rov.heading.kd)] {
                    if !non_negative(gain) {
                        return refuse(
                            format!("heading.{name}"),
                            format!("{} must be finite and ≥ 0", short(gain)),
                        );
                    }
                }
                check_substeps("substeps", rov.substeps)?;
                if let Some(d) = rov.quadratic_yaw_damping.filter(|d| !non_negative(*d)) {
                    return refuse(
                        "quadratic_yaw_damping",
                        format!("{} must be finite and ≥ 0", short(d)),
                    );
                }
                if let Some(diagonal) = rov.added_mass_diagonal
                    && let Some(m) = diagonal.iter().find(|m| !non_negative(**m))
                {
                    return refuse(
                        "added_mass_diagonal",
                        format!("{} must be finite and ≥ 0", short(*m)),
                    );
                }
            }
            Self::UsvPaper(usv) => {
                check_substeps("params.substeps", usv.params.substeps)?;
                usv.params
                    .validate()
                    .or_else(|err| refuse("params", err.to_string()))?;
            }
            Self::Usv3Dof(usv) => {
                if let Some(limits) = usv.force_limits {
                    for (i, l) in limits.iter().enumerate() {
                        limit(&format!("force_limits[{i}]"), Some(*l))?;
                    }
                }
                check_substeps("params.substeps", usv.params.substeps)?;
                usv.params
                    .validate()
                    .or_else(|err| refuse("params", err.to_string()))?;
            }
            Self::Bilinear(bilinear) => limit("input_limit", bilinear.input_limit)?,
        }
        Ok(())
    }
}

fn check_substeps(field: &str, substeps: usize) -> Result<(), FieldError> {
    if substeps == 0 || substeps > MAX_SUBSTEPS {
        return refuse(
            field,
            format!("{substeps} must be between 1 and {MAX_SUBSTEPS}"),
        );
    }
    Ok(())
}
