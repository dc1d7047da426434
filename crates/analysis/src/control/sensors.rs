//! What the controller measures: sensors, each reading entries of the
//! reduced state that the loops hold (the spacecraft attitude in FRF, each
//! test mass's offset and attitude in its housing, the OA angles; docs/model.md
//! fixes each entry's frame), with its noise ASD, its sample period (an
//! integer number of controller periods) and its delay in controller
//! samples. A measurement is named with the linear model's output name of
//! the entry it reads (`r_M1_1`, `dth_s_2`), so one entry is read by one
//! sensor.

use core::fmt;

use dfacs_core::blocks::signal_name;
use dfacs_core::shaped_noise::AsdTable;
use nalgebra::DMatrix;

use super::structure::Structure;
use crate::linear::Signal;
use crate::linear::reduction::{reduced_blocks, reduced_states};

/// Most controller samples a measurement may be delayed by.
pub const MAX_DELAY: usize = 100;

/// Longest sensor period, in controller periods.
pub const MAX_EVERY: u32 = 10_000;

/// One sensor.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    /// Its name, for messages and logs (`interferometer`).
    pub label: String,
    /// The reduced-state entries it reads.
    pub reads: Vec<usize>,
    /// Each entry's noise ASD [entry unit/sqrt(Hz)]; `None`: exact.
    pub noise: Vec<Option<AsdTable>>,
    /// Its sample period in controller periods (1: every sample); a
    /// reading is held in between.
    pub every: u32,
    /// Controller samples between a reading and its use.
    pub delay: usize,
    /// Seed of its noise (each entry draws its own stream from it).
    pub seed: u64,
}

/// The sensors of a loop, in measurement order.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensors(pub Vec<Sensor>);

/// One measurement: an entry of one sensor.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement<'a> {
    /// The sensor it belongs to.
    pub sensor: &'a Sensor,
    /// The reduced-state entry.
    pub state: usize,
    /// Its position in the sensor.
    pub entry: usize,
}

/// Why a sensor is refused.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorError {
    /// The field of the sensor (`reads`, `delay`, ...).
    pub field: String,
    /// Why it is refused.
    pub message: String,
}

impl fmt::Display for SensorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for SensorError {}

/// The reduced entries a name reads: a reduced block (`r_M1`, `dth_s`)
/// gives all its entries, an entry (`r_M1_1`, or `r_M1.1` as earlier
/// releases spelt it) itself.
pub fn entries_named(name: &str) -> Option<Vec<usize>> {
    if let Some(block) = reduced_blocks().into_iter().find(|b| b.name == name) {
        return Some(block.range.collect());
    }
    let wanted = signal_name(name);
    reduced_states()
        .iter()
        .position(|s| s.name == wanted)
        .map(|i| vec![i])
}

/// The reduced entries a sensor may read: those the loops measure.
pub fn measurable(structure: &Structure) -> Vec<usize> {
    structure
        .measured
        .iter()
        .filter_map(|m| structure.states.get(m.index).copied())
        .collect()
}

impl Sensors {
    /// Every coordinate the loops measure, read exactly, every sample,
    /// without delay: the measurements when a scenario names no sensor.
    pub fn exact(structure: &Structure) -> Self {
        Sensors(vec![Sensor {
            label: "exact".to_owned(),
            reads: measurable(structure),
            noise: vec![None; measurable(structure).len()],
            every: 1,
            delay: 0,
            seed: 0,
        }])
    }

    /// The measurements in order.
    pub fn measurements(&self) -> impl Iterator<Item = Measurement<'_>> {
        self.0.iter().flat_map(|sensor| {
            sensor
                .reads
                .iter()
                .enumerate()
                .map(move |(entry, &state)| Measurement {
                    sensor,
                    state,
                    entry,
                })
        })
    }

    /// How many measurements.
    pub fn len(&self) -> usize {
        self.0.iter().map(|s| s.reads.len()).sum()
    }

    /// Whether there are no measurements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The measurements' names (the linear model's output names) and units.
    pub fn outputs(&self) -> Vec<Signal> {
        let states = reduced_states();
        self.measurements()
            .map(|m| {
                states
                    .get(m.state)
                    .map_or_else(|| Signal::new("?", ""), Signal::clone)
            })
            .collect()
    }

    /// Each measurement's delay [controller samples].
    pub fn delays(&self) -> Vec<usize> {
        self.measurements().map(|m| m.sensor.delay).collect()
    }

    /// `y = C dx` over the reduced-state entries `states` (the design
    /// states, or all).
    pub fn matrix(&self, states: &[usize]) -> DMatrix<f64> {
        let mut c = DMatrix::zeros(self.len(), states.len());
        for (row, m) in self.measurements().enumerate() {
            if let Some(col) = states.iter().position(|&s| s == m.state) {
                c[(row, col)] = 1.0;
            }
        }
        c
    }

    /// Checks each sensor against what the loops measure: entries the loops
    /// hold, read once; bounded periods and delays. An error names the
    /// sensor's index and field.
    pub fn check(&self, structure: &Structure) -> Result<(), (usize, SensorError)> {
        let allowed = measurable(structure);
        let states = reduced_states();
        let name = |i: usize| states.get(i).map_or("?".to_owned(), |s| s.name.clone());
        let mut seen: Vec<(usize, usize)> = Vec::new();
        for (k, sensor) in self.0.iter().enumerate() {
            let bad = |field: &str, message: String| {
                (
                    k,
                    SensorError {
                        field: field.to_owned(),
                        message,
                    },
                )
            };
            if sensor.reads.is_empty() {
                return Err(bad("reads", "a sensor reads at least one entry".into()));
            }
            for &state in &sensor.reads {
                if !allowed.contains(&state) {
                    let names: Vec<String> = allowed.iter().map(|&i| name(i)).collect();
                    return Err(bad(
                        "reads",
                        format!(
                            "{} is not a coordinate the loops hold; a sensor reads one of {}",
                            name(state),
                            names.join(", ")
                        ),
                    ));
                }
                if let Some((other, _)) = seen.iter().find(|(_, s)| *s == state) {
                    return Err(bad(
                        "reads",
                        format!(
                            "{} is read by sensor {other} already: each entry is one \
                             measurement, named after it",
                            name(state)
                        ),
                    ));
                }
                seen.push((k, state));
            }
            if sensor.noise.len() != sensor.reads.len() {
                return Err(bad(
                    "asd",
                    format!(
                        "gives {} noise entries for {} read",
                        sensor.noise.len(),
                        sensor.reads.len()
                    ),
                ));
            }
            if !(1..=MAX_EVERY).contains(&sensor.every) {
                return Err(bad(
                    "sample_period",
                    format!("must be 1 to {MAX_EVERY} controller periods"),
                ));
            }
            if sensor.delay > MAX_DELAY {
                return Err(bad(
                    "delay",
                    format!(
                        "{} samples, more than the {MAX_DELAY} a measurement may be delayed",
                        sensor.delay
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Whether every sensor samples at the controller's rate (the loop is
    /// then time-invariant at that rate).
    pub fn at_controller_rate(&self) -> bool {
        self.0.iter().all(|s| s.every == 1)
    }
}
