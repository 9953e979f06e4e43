//! Behaviour utility of the six behaviours against the distraction of the
//! gaze cone, for one scenario (the curves of thesis figs. 4.10/4.11).

use super::DeicticError;
use super::geometry::{self, MIN_REFERENT_DISTANCE};
use super::model::{self, Behaviour, UtilityTerms};
use super::params::Params;
use super::scenario::Scenario;

/// One behaviour's terms along the x axis, D_T of the gaze cone.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// The behaviour this curve is of.
    pub behaviour: Behaviour,
    /// (D_T of the gaze cone, terms of this behaviour).
    pub points: Vec<(f64, UtilityTerms)>,
}

/// Curves for 0..=`max_others` people besides the referent in the gaze
/// cone, spread evenly over its angle, so a narrower cone holds the
/// proportional (fractional, expected) share of them. The referent is at
/// `distance` and counted in every cone.
pub fn utility_curves(
    scenario: Scenario,
    distance: f64,
    max_others: u32,
    params: &Params,
) -> Result<Vec<Curve>, DeicticError> {
    params.validate()?;
    if !distance.is_finite() {
        return Err(DeicticError::NonFinite {
            what: "referent distance".into(),
        });
    }
    if distance < MIN_REFERENT_DISTANCE {
        return Err(DeicticError::ReferentAtRobot { distance });
    }
    let identity = scenario.identity("referent");
    let cost = model::social_cost(&identity, scenario.conversation(), params);
    let theta_ref = geometry::referent_angle(params.w_ref, distance);
    let gaze_de = geometry::environmental_distraction(params.tau, params.theta_gaze, theta_ref);
    let curves = Behaviour::ALL
        .iter()
        .map(|&behaviour| {
            let half = params.half_angle(behaviour.pointing);
            let fraction = (half / params.theta_gaze).min(1.0);
            let d_e = geometry::environmental_distraction(params.tau, half, theta_ref);
            let t_reaction = model::reaction_time(&identity, behaviour.descriptive, params);
            let listening = if behaviour.descriptive {
                params.c_desc
            } else {
                params.c_nodesc
            };
            let points = (0..=max_others)
                .map(|n| {
                    let n = f64::from(n);
                    let x = 1.0 + n + gaze_de;
                    let d_h = 1.0 + n * fraction;
                    let u = model::utility_terms(d_h, d_e, t_reaction, listening, cost, params.w1);
                    (x, u)
                })
                .collect();
            Curve { behaviour, points }
        })
        .collect();
    Ok(curves)
}

#[cfg(test)]
mod tests {
    use super::*;
    use hri_shared::deictic::Pointing;

    #[test]
    fn open_known_crosses_from_gaze_to_casual() {
        let curves =
            utility_curves(Scenario::OpenKnown, 5.0, 60, &Params::default()).expect("valid");
        let utility = |b: Behaviour, i: usize| {
            let c = curves.iter().find(|c| c.behaviour == b).expect("all six");
            c.points[i].1.utility
        };
        let gaze = Behaviour::new(Pointing::Gaze, false);
        let casual = Behaviour::new(Pointing::Casual, false);
        assert!(utility(gaze, 0) > utility(casual, 0));
        assert!(utility(gaze, 60) < utility(casual, 60));
        // Understandability falls linearly with D_T (fig. 4.10 a).
        let c = &curves[0].points;
        let slope = |i: usize| {
            (c[i + 1].1.understandability - c[i].1.understandability) / (c[i + 1].0 - c[i].0)
        };
        assert!((slope(0) - slope(40)).abs() < 1e-12 && slope(0) < 0.0);
    }

    #[test]
    fn degenerate_distance_is_an_error() {
        let p = Params::default();
        assert!(utility_curves(Scenario::Object, 0.0, 3, &p).is_err());
        assert!(utility_curves(Scenario::Object, f64::NAN, 3, &p).is_err());
    }
}
