//! The inertial view of a run (docs/model.md section 7): the virtual centre
//! on its circle and the spacecraft relative to it in IRF, from the
//! relative states through the absolute path's transform.

use dfacs_physics::absolute::to_absolute;
use dfacs_physics::frames::Inertial;
use dfacs_physics::params::Params;
use dfacs_physics::state::{State, vector};
use nalgebra::{Vector3, Vector4};

use crate::simulate::History;

/// Per row of a history, in IRF.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InertialTrack {
    /// The virtual centre's position `T_L^I (a, 0, 0)` [m] and velocity [m/s].
    pub r_o: Vec<Vector3<f64>>,
    pub v_o: Vec<Vector3<f64>>,
    /// The spacecraft from the centre, `r_S^I - r_O^I` [m], and its velocity
    /// relative to the centre's [m/s].
    pub r_so: Vec<Vector3<f64>>,
    pub v_so: Vec<Vector3<f64>>,
    /// The spacecraft's attitude `q_SI` and rate `w_SI` (SRF) [rad/s].
    pub q_si: Vec<Vector4<f64>>,
    pub w_si: Vec<Vector3<f64>>,
}

/// The inertial track of `history` at `params`.
pub fn track(history: &History, params: &Params<f64>) -> InertialTrack {
    let mut out = InertialTrack::default();
    for (&t, x) in history.t.iter().zip(&history.x) {
        let frame = Inertial::<f64>::at(t, params);
        let abs = State::from_flat(&to_absolute(t, x, params));
        out.r_so.push(vector(abs.r_s) - frame.r_o);
        out.v_so.push(vector(abs.v_s) - frame.v_o);
        out.q_si.push(Vector4::from(abs.q_s));
        out.w_si.push(vector(abs.w_s));
        out.r_o.push(frame.r_o);
        out.v_o.push(frame.v_o);
    }
    out
}
