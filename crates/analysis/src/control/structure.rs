//! The loops' structure, found in the generated layout: which entries of u
//! the loops drive and which reduced coordinates they hold. The design, the
//! sampled loop model and the sensors all read it.

use dfacs_core::blocks::{self, Block};
use dfacs_core::layout::names;
use dfacs_core::params::Params;

use crate::linear::reduction::reduced_block;

/// What a loop input is, which fixes its limit and the mass or inertia it
/// acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actuator {
    /// The thrusters' force on the spacecraft (`F_T`).
    ThrustForce,
    /// The thrusters' torque on the spacecraft (`M_T`).
    ThrustTorque,
    /// The electrostatic force on a suspended test mass (`F_E`).
    ElectrostaticForce,
    /// The electrostatic torque on a test mass (`M_E`).
    ElectrostaticTorque,
    /// An optical assembly's drive torque (`tau`).
    OaTorque,
}

/// What loop a measured coordinate closes, which fixes its bandwidth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loop {
    /// The spacecraft following the drag-free test mass.
    DragFree,
    /// The spacecraft's attitude.
    SpacecraftAttitude,
    /// A test mass other than the drag-free one, held in its housing.
    Suspension,
    /// A test mass's attitude.
    TmAttitude,
    /// An optical assembly's rotation angle.
    Oa,
}

/// One entry of u the loops drive.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopInput {
    /// Its index in u.
    pub index: usize,
    /// What drives it.
    pub actuator: Actuator,
    /// The mass or inertia it acts on [kg or kg m^2]: it scales the input to
    /// an acceleration.
    pub inertia: f64,
}

/// One measured coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// Its index in the design state.
    pub index: usize,
    /// The loop it closes.
    pub closes: Loop,
}

/// The design's structure, found in the generated layout: the design
/// states, the loop inputs and the measured coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Structure {
    /// The reduced states of the design model, in order: all but the
    /// spacecraft orbit (r_s, v_s).
    pub states: Vec<usize>,
    /// The entries of u the loops drive, in u order (all but TM_1's
    /// electrostatic force: TM_1 flies free in translation).
    pub inputs: Vec<LoopInput>,
    /// The measured coordinates, in design-state order: the spacecraft
    /// attitude in FRF, each test mass's position and attitude in its
    /// housing, each OA angle.
    pub measured: Vec<Measured>,
}

/// A block's member key and instance, or its name and no instance.
fn role(block: &Block) -> (&'static str, Option<usize>) {
    (blocks::key(block), block.member.map(|m| m.instance))
}

impl Structure {
    /// The structure of the loops for the parameters `p` (the inertias).
    pub fn of(p: &Params<f64>) -> Self {
        let diagonal = |m: &[[f64; 3]; 3], k: usize| m[k % 3][k % 3];
        let mut inputs = Vec::new();
        for block in &blocks::U {
            let loop_input = |k: usize| -> Option<(Actuator, f64)> {
                Some(match role(block) {
                    ("F_T", None) => (Actuator::ThrustForce, p.m_s),
                    ("M_T", None) => (Actuator::ThrustTorque, diagonal(&p.j_s, k)),
                    ("F_E", Some(i)) if i > 1 => (Actuator::ElectrostaticForce, p.m_m),
                    ("M_E", Some(_)) => (Actuator::ElectrostaticTorque, diagonal(&p.j_m, k)),
                    ("tau", Some(i)) => (Actuator::OaTorque, p.assemblies.get(i - 1)?.j_oa[2][2]),
                    _ => return None,
                })
            };
            for k in 0..block.len {
                if let Some((actuator, inertia)) = loop_input(k) {
                    inputs.push(LoopInput {
                        index: block.start + k,
                        actuator,
                        inertia,
                    });
                }
            }
        }
        let mut states = Vec::new();
        let mut measured = Vec::new();
        for block in &blocks::X {
            let Some(reduced) = reduced_block(block) else {
                continue;
            };
            let closes = match role(block) {
                ("r_s" | "v_s", None) => continue,
                ("q_s", None) => Some(Loop::SpacecraftAttitude),
                ("r_M", Some(1)) => Some(Loop::DragFree),
                ("r_M", Some(_)) => Some(Loop::Suspension),
                ("q_M", Some(_)) => Some(Loop::TmAttitude),
                ("zeta", Some(_)) => Some(Loop::Oa),
                _ => None,
            };
            for r in reduced.range {
                if let Some(closes) = closes {
                    measured.push(Measured {
                        index: states.len(),
                        closes,
                    });
                }
                states.push(r);
            }
        }
        Self {
            states,
            inputs,
            measured,
        }
    }

    /// The names of the loop inputs, in order.
    pub fn input_names(&self) -> Vec<String> {
        self.inputs
            .iter()
            .map(|i| blocks::entry_name(&names::U, i.index))
            .collect()
    }
}
