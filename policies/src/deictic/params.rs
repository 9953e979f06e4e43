//! The model parameters of thesis table 4.3 and the cone half-angles of 4.4.2.

use std::f64::consts::PI;

use hri_shared::deictic::{ParamOverrides, Pointing};

use super::DeicticError;

/// Calibrated parameters; [`Params::default`] is table 4.3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Search effort per second of visual search.
    pub w1: f64,
    /// Reaction time per distraction for a known referent named (s).
    pub t_k: f64,
    /// ... for an unknown referent with a descriptive term (s).
    pub t_ud: f64,
    /// ... for an unknown referent without a descriptive term (s).
    pub t_u: f64,
    /// Environmental distraction per radian of cone.
    pub tau: f64,
    /// Social cost C_social in an open conversation.
    pub beta_open: f64,
    /// Social cost C_social in a closed conversation (much larger).
    pub beta_closed: f64,
    /// Width of a referent (m), for the angle it occupies.
    pub w_ref: f64,
    /// Listening effort with a descriptive term.
    pub c_desc: f64,
    /// Listening effort without a descriptive term.
    pub c_nodesc: f64,
    /// Cone half-angles (rad).
    pub theta_gaze: f64,
    /// Casual pointing cone half-angle (rad).
    pub theta_casual: f64,
    /// Precise pointing cone half-angle (rad).
    pub theta_precise: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            w1: 0.013,
            t_k: 0.03,
            t_ud: 0.07,
            t_u: 0.3,
            tau: 8.5,
            beta_open: 0.273,
            beta_closed: 30.0,
            w_ref: 0.25,
            c_desc: 0.011,
            c_nodesc: 0.0,
            theta_gaze: PI / 2.0,
            theta_casual: PI / 3.0,
            theta_precise: PI / 12.0,
        }
    }
}

impl Params {
    /// The defaults with the scene file's overrides applied, validated.
    pub fn with_overrides(overrides: &ParamOverrides) -> Result<Self, DeicticError> {
        let d = Self::default();
        let p = Self {
            w1: overrides.w1.unwrap_or(d.w1),
            t_k: overrides.t_k.unwrap_or(d.t_k),
            t_ud: overrides.t_ud.unwrap_or(d.t_ud),
            t_u: overrides.t_u.unwrap_or(d.t_u),
            tau: overrides.tau.unwrap_or(d.tau),
            beta_open: overrides.beta_open.unwrap_or(d.beta_open),
            beta_closed: overrides.beta_closed.unwrap_or(d.beta_closed),
            w_ref: overrides.w_ref.unwrap_or(d.w_ref),
            c_desc: overrides.c_desc.unwrap_or(d.c_desc),
            c_nodesc: overrides.c_nodesc.unwrap_or(d.c_nodesc),
            theta_gaze: overrides.theta_gaze.unwrap_or(d.theta_gaze),
            theta_casual: overrides.theta_casual.unwrap_or(d.theta_casual),
            theta_precise: overrides.theta_precise.unwrap_or(d.theta_precise),
        };
        p.validate()?;
        Ok(p)
    }

    /// Every parameter finite and non-negative; half-angles in (0, pi].
    /// Negative values would turn efforts into rewards and make D_T able
    /// to reach zero, where the awareness risk is undefined.
    pub fn validate(&self) -> Result<(), DeicticError> {
        let named = [
            ("w1", self.w1),
            ("t_k", self.t_k),
            ("t_ud", self.t_ud),
            ("t_u", self.t_u),
            ("tau", self.tau),
            ("beta_open", self.beta_open),
            ("beta_closed", self.beta_closed),
            ("w_ref", self.w_ref),
            ("c_desc", self.c_desc),
            ("c_nodesc", self.c_nodesc),
        ];
        for (name, value) in named {
            if !value.is_finite() || value < 0.0 {
                return Err(DeicticError::BadParam {
                    name,
                    value,
                    expected: "a finite number >= 0",
                });
            }
        }
        let angles = [
            ("theta_gaze", self.theta_gaze),
            ("theta_casual", self.theta_casual),
            ("theta_precise", self.theta_precise),
        ];
        for (name, value) in angles {
            if !(value > 0.0 && value <= PI) {
                return Err(DeicticError::BadParam {
                    name,
                    value,
                    expected: "a half-angle in (0, pi] radians",
                });
            }
        }
        Ok(())
    }

    /// The cone half-angle of a pointing gesture.
    pub fn half_angle(&self, pointing: Pointing) -> f64 {
        match pointing {
            Pointing::Gaze => self.theta_gaze,
            Pointing::Casual => self.theta_casual,
            Pointing::Precise => self.theta_precise,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_replace_only_named_values() {
        let o = ParamOverrides {
            tau: Some(4.0),
            ..ParamOverrides::default()
        };
        let p = Params::with_overrides(&o).expect("valid");
        assert_eq!(p.tau, 4.0);
        assert_eq!(p.w1, Params::default().w1);
    }

    #[test]
    fn nan_and_negative_params_are_errors() {
        for o in [
            ParamOverrides {
                w1: Some(f64::NAN),
                ..ParamOverrides::default()
            },
            ParamOverrides {
                beta_open: Some(-1.0),
                ..ParamOverrides::default()
            },
            ParamOverrides {
                theta_precise: Some(0.0),
                ..ParamOverrides::default()
            },
        ] {
            assert!(matches!(
                Params::with_overrides(&o),
                Err(DeicticError::BadParam { .. })
            ));
        }
    }
}
