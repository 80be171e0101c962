//! The virtual potential field of formulas (25)-(27): the attraction toward
//! the destination and the repulsion of the sensed hazards, in the local
//! east-north plane.

use super::*;

/// The forces at the UAV (formulas 25-27), in the local east-north plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    pub attraction: Vec2,
    pub repulsion: Vec2,
    pub resultant: Vec2,
}

impl Forces {
    /// The paper's rule for asking a replan while dodging: repulsion and
    /// attraction less than 90 degrees apart (the hazard is behind the UAV,
    /// on its way to the destination).
    pub fn replan_requested(&self) -> bool {
        self.repulsion.dot(&self.attraction) > 0.0
    }
}

/// The forces of the potential field at `here` (lat, lon), in the local
/// east-north plane: the attraction (27) k_att d toward the destination,
/// and the sum over the hazards' centres of the repulsion (25) k_rep / d^2
/// pointing away from each.
pub fn forces(params: &FlightParams, here: (f64, f64), dest: (f64, f64), centres: &[(f64, f64)]) -> Forces {
    let (lat, lon) = here;
    let attraction = plane::offset_km(lat, lon, dest.0, dest.1) * params.k_att;
    let mut repulsion = Vec2::zeros();
    for &(hl, ho) in centres {
        let away = plane::offset_km(hl, ho, lat, lon);
        let d = away.norm().max(MIN_REPULSION_DISTANCE_KM);
        let mag = params.k_rep / (d * d);
        repulsion += away * mag / d;
    }
    Forces {
        attraction,
        repulsion,
        resultant: attraction + repulsion,
    }
}
