//! A discrete controller flown on the nonlinear model as a sampled control
//! law, with its sensors and delays: at each sample each sensor due reads
//! its entries of the reduced error coordinates (the nominal state of the
//! truth parameters is its reference) with its noise and holds the reading;
//! the controller takes each measurement `delay` samples late, steps its
//! state and commands; each command is saturated at its actuator's limit
//! and applied `computation_delay` samples late. The linear model of the
//! same loop is [`super::loop_model`].

use std::collections::VecDeque;

use dfacs_core::inputs::ControlLaw;
use dfacs_core::shaped_noise::ShapedNoise;
use dfacs_core::state::{NU, NX};
use nalgebra::DVector;

use super::loop_model::{LoopError, input_measurements, output_entries};
use super::sensors::Sensors;
use super::state_space::StateSpace;
use crate::linear::{Reduction, Signal};

/// One measurement as flown.
struct Channel {
    /// Its reduced-state entry.
    state: usize,
    /// Read every `every` samples and held.
    every: u64,
    noise: Option<ShapedNoise>,
    held: f64,
    /// The readings not yet used, oldest first; `delay` of them.
    in_transit: VecDeque<f64>,
}

/// Per-entry seeds of a sensor's noise (splitmix64 of the seed and the entry).
fn entry_seed(seed: u64, entry: usize) -> u64 {
    let mut z = seed ^ (entry as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The layout of [`Flight::telemetry`]: the measurements as the controller
/// took them, its commands before saturation, its state, and how many
/// samples each command has been saturated since the start.
#[derive(Clone, Debug, PartialEq)]
pub struct TelemetryLayout {
    /// The measurements as the controller took them, in its input order.
    pub measurements: Vec<Signal>,
    /// The commands before saturation, in its output order.
    pub commands: Vec<Signal>,
    /// The controller's states ([`StateSpace::state_names`]).
    pub states: Vec<Signal>,
}

impl TelemetryLayout {
    /// Values per row.
    pub fn width(&self) -> usize {
        self.measurements.len() + 2 * self.commands.len() + self.states.len()
    }

    /// The samples each command has been saturated since the start, the
    /// end of a telemetry row.
    pub fn saturated_totals<'a>(&self, row: &'a [f64]) -> &'a [f64] {
        row.get(row.len().saturating_sub(self.commands.len())..)
            .unwrap_or(&[])
    }
}

/// A controller flying with its sensors.
pub struct Flight {
    controller: StateSpace,
    reduction: Reduction,
    channels: Vec<Channel>,
    /// The measurement each controller input reads.
    input_of: Vec<usize>,
    /// The entry of u each output commands.
    output_to: Vec<usize>,
    /// Each output's limit (infinite where none).
    limits: Vec<f64>,
    /// Commands computed, not yet applied (`computation_delay` of them).
    pending: VecDeque<DVector<f64>>,
    xc: DVector<f64>,
    samples: u64,
    layout: TelemetryLayout,
    telemetry: Vec<f64>,
}

impl Flight {
    /// `controller` read by `sensors` of the state's error coordinates
    /// about `reduction`'s operating state, its outputs saturating at
    /// `limits` (one per output), at period `controller.ts`. Noise is
    /// realised at each sensor's own rate.
    pub fn new(
        controller: StateSpace,
        sensors: &Sensors,
        reduction: Reduction,
        limits: Vec<f64>,
        computation_delay: usize,
    ) -> Result<Self, LoopError> {
        let outputs = sensors.outputs();
        let input_of = input_measurements(&controller, &outputs)?;
        let output_to = output_entries(&controller)?;
        let mut channels = Vec::with_capacity(sensors.len());
        for m in sensors.measurements() {
            let every = u64::from(m.sensor.every);
            #[allow(clippy::cast_precision_loss)]
            let rate = 1.0 / (controller.ts * every as f64);
            let noise = match &m.sensor.noise.get(m.entry) {
                Some(Some(table)) => Some(
                    if table.is_white() {
                        ShapedNoise::white(table.asd(1.0), rate, entry_seed(m.sensor.seed, m.entry))
                    } else {
                        ShapedNoise::new(table, rate, entry_seed(m.sensor.seed, m.entry))
                    }
                    .map_err(|e| LoopError::Noise {
                        sensor: m.sensor.label.clone(),
                        message: e.to_string(),
                    })?,
                ),
                _ => None,
            };
            channels.push(Channel {
                state: m.state,
                every,
                noise,
                held: 0.0,
                in_transit: std::iter::repeat_n(0.0, m.sensor.delay).collect(),
            });
        }
        let p = controller.outputs.len();
        let commands = output_to
            .iter()
            .map(|&i| {
                crate::linear::inputs()
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| Signal::new("?", ""))
            })
            .collect();
        let layout = TelemetryLayout {
            measurements: input_of
                .iter()
                .map(|&j| {
                    outputs
                        .get(j)
                        .cloned()
                        .unwrap_or_else(|| Signal::new("?", ""))
                })
                .collect(),
            commands,
            states: controller
                .state_names()
                .into_iter()
                .map(|s| Signal::new(s, ""))
                .collect(),
        };
        let width = layout.width();
        Ok(Self {
            xc: DVector::zeros(controller.a.nrows()),
            pending: std::iter::repeat_n(DVector::zeros(p), computation_delay).collect(),
            controller,
            reduction,
            channels,
            input_of,
            output_to,
            limits,
            samples: 0,
            layout,
            telemetry: vec![0.0; width],
        })
    }

    /// What [`ControlLaw::telemetry`] holds.
    pub fn layout(&self) -> &TelemetryLayout {
        &self.layout
    }

    /// The controller flown.
    pub fn controller(&self) -> &StateSpace {
        &self.controller
    }
}

impl ControlLaw for Flight {
    fn control(&mut self, _t: f64, x: &[f64; NX]) -> [f64; NU] {
        let errors = self.reduction.error_coordinates(x);
        let k = self.samples;
        self.samples += 1;
        let mut available = Vec::with_capacity(self.channels.len());
        for ch in &mut self.channels {
            if k.is_multiple_of(ch.every) {
                let noise = ch.noise.as_mut().map_or(0.0, ShapedNoise::sample);
                ch.held = errors.get(ch.state).copied().unwrap_or(f64::NAN) + noise;
            }
            let seen = match ch.in_transit.pop_front() {
                Some(oldest) => {
                    ch.in_transit.push_back(ch.held);
                    oldest
                }
                None => ch.held,
            };
            available.push(seen);
        }
        let y = DVector::from_iterator(
            self.input_of.len(),
            self.input_of
                .iter()
                .map(|&j| available.get(j).copied().unwrap_or(f64::NAN)),
        );
        let ss = &self.controller;
        let command = &ss.c * &self.xc + &ss.d * &y;
        self.xc = &ss.a * &self.xc + &ss.b * &y + &ss.affine;
        let applied = match self.pending.pop_front() {
            Some(oldest) => {
                self.pending.push_back(command.clone());
                oldest
            }
            None => command.clone(),
        };
        let (m, p, n) = (y.len(), command.len(), self.xc.len());
        let t = &mut self.telemetry;
        t[..m].copy_from_slice(y.as_slice());
        t[m..m + p].copy_from_slice(command.as_slice());
        t[m + p..m + p + n].copy_from_slice(self.xc.as_slice());
        let mut u = [0.0; NU];
        for (j, (&index, &limit)) in self.output_to.iter().zip(&self.limits).enumerate() {
            let v = applied[j];
            // A NaN command stays NaN (the plant reports it), uncounted.
            let clamped = v.clamp(-limit, limit);
            if v.abs() > limit {
                t[m + p + n + j] += 1.0;
            }
            if let Some(slot) = u.get_mut(index) {
                *slot = clamped;
            }
        }
        u
    }

    fn telemetry(&self) -> &[f64] {
        &self.telemetry
    }
}
