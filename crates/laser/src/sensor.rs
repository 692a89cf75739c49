//! Laser range finder models for simulation: beam geometry, range, and the two kinds of
//! error real sensors make — Gaussian range noise and beams that return nothing.
//!
//! Presets:
//! - **Hokuyo URG-04LX**, the Domestic Rooms robot's sensor (Uršič et al. 2013, Sec. 5:
//!   "field of view of 240 degrees, a range of 5.6 m"): 683 beams 360/1024 degrees apart
//!   (the sensor's 1024-step encoder; 682 steps span 239.77 degrees), 0.02 m minimum range,
//!   range noise 0.01 m (the data sheet's ±10 mm up to 1 m, ±1 % beyond, as one sigma);
//! - **SICK LMS**, Mozos et al.'s (2005, Sec. V: 180 degrees; the CARMEN logs of Freiburg
//!   079 and 101 hold 360 or 361 beams): 181 beams 1 degree apart or 361 beams 0.5 degree
//!   apart, 80 m range, noise 0.01 m;
//! - **360 degrees**: 360 beams 1 degree apart, 30 m, noise 0.01 m (Mozos' two SICKs back to
//!   back, as their features assume a full scan).
//!
//! Ranges are rounded to the sensor's reporting step (1 mm).
//!
//! Random no-returns: each beam, independently, returns nothing with probability `dropout`
//! (default 0.002; dark or glossy surfaces). Noise is drawn from a seeded generator, so the
//! same seed gives the same scans.

use placekit_core::{Error, Result, SplitMix64};
use serde::{Deserialize, Serialize};

use crate::scan::ScanGeometry;

/// A simulated laser range finder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorModel {
    /// A short name (`hokuyo`, `sick`, `sick-0.5`, `360`).
    pub name: String,
    /// Beam layout and maximum range.
    pub geometry: ScanGeometry,
    /// Readings below this are no-returns (metres).
    pub min_range: f32,
    /// Standard deviation of the Gaussian range noise (metres).
    pub noise_sd: f32,
    /// Probability that a beam returns nothing.
    pub dropout: f64,
    /// Ranges are reported in steps of this many metres (the URG-04LX and the SICK LMS in mm
    /// mode report millimetres). By default, 0.001.
    pub range_step: f32,
}

/// Hokuyo URG-04LX encoder step: 360 / 1024 degrees.
const URG_STEP_DEG: f32 = 360.0 / 1024.0;
/// URG-04LX beams over its 240 degree field of view.
const URG_BEAMS: usize = 683;

impl SensorModel {
    /// The Hokuyo URG-04LX (the Domestic Rooms dataset's sensor).
    pub fn hokuyo_urg04lx() -> SensorModel {
        let step = URG_STEP_DEG.to_radians();
        SensorModel {
            name: "hokuyo".into(),
            geometry: ScanGeometry {
                beams: URG_BEAMS,
                start_angle: -step * (URG_BEAMS - 1) as f32 / 2.0,
                angle_step: step,
                max_range: 5.6,
            },
            min_range: 0.02,
            noise_sd: 0.01,
            dropout: 0.002,
            range_step: 0.001,
        }
    }

    /// A SICK LMS over 180 degrees, 1 degree (181 beams) or 0.5 degree (361 beams) apart.
    pub fn sick_lms(half_degree: bool) -> SensorModel {
        let (beams, step) = if half_degree {
            (361, 0.5f32)
        } else {
            (181, 1.0)
        };
        SensorModel {
            name: if half_degree { "sick-0.5" } else { "sick" }.into(),
            geometry: ScanGeometry {
                beams,
                start_angle: -std::f32::consts::FRAC_PI_2,
                angle_step: step.to_radians(),
                max_range: 80.0,
            },
            min_range: 0.02,
            noise_sd: 0.01,
            dropout: 0.002,
            range_step: 0.001,
        }
    }

    /// A full-circle scanner, 360 beams 1 degree apart, 30 m.
    pub fn full_circle() -> SensorModel {
        SensorModel {
            name: "360".into(),
            geometry: ScanGeometry {
                beams: 360,
                start_angle: -std::f32::consts::PI,
                angle_step: 1f32.to_radians(),
                max_range: 30.0,
            },
            min_range: 0.02,
            noise_sd: 0.01,
            dropout: 0.002,
            range_step: 0.001,
        }
    }

    /// The preset named `name`: `hokuyo` (or `urg`), `sick`, `sick-0.5`, `360`.
    pub fn by_name(name: &str) -> Result<SensorModel> {
        Ok(match name {
            "hokuyo" | "urg" | "urg-04lx" => SensorModel::hokuyo_urg04lx(),
            "sick" | "sick-1" => SensorModel::sick_lms(false),
            "sick-0.5" => SensorModel::sick_lms(true),
            "360" => SensorModel::full_circle(),
            other => {
                return Err(Error::param(
                    "sensor",
                    format!("`{other}`: expected hokuyo, sick, sick-0.5 or 360"),
                ))
            }
        })
    }

    /// A sensor that takes scans of `geometry`: the preset with that beam layout (the noise
    /// and dropouts of the real device), else the layout with the URG-04LX's noise, dropouts
    /// and range step (a model's expected scans simulated where no recording exists).
    pub fn for_geometry(geometry: ScanGeometry) -> SensorModel {
        let presets = [
            SensorModel::hokuyo_urg04lx(),
            SensorModel::sick_lms(false),
            SensorModel::sick_lms(true),
            SensorModel::full_circle(),
        ];
        let same = |g: &ScanGeometry| {
            g.beams == geometry.beams
                && (g.start_angle - geometry.start_angle).abs() < 1e-4
                && (g.angle_step - geometry.angle_step).abs() < 1e-6
        };
        let base = presets
            .iter()
            .find(|p| same(&p.geometry))
            .cloned()
            .unwrap_or_else(|| SensorModel {
                name: "model".into(),
                ..SensorModel::hokuyo_urg04lx()
            });
        SensorModel { geometry, ..base }
    }

    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        if !(self.noise_sd.is_finite() && self.noise_sd >= 0.0) {
            return Err(Error::param("noise", "a non-negative standard deviation"));
        }
        if !(0.0..=1.0).contains(&self.dropout) {
            return Err(Error::param("dropout", "a probability in [0, 1]"));
        }
        if !(self.min_range.is_finite() && self.min_range >= 0.0) {
            return Err(Error::param("min-range", "a non-negative distance"));
        }
        if !(self.range_step.is_finite() && self.range_step >= 0.0) {
            return Err(Error::param(
                "range-step",
                "a non-negative distance (0: exact)",
            ));
        }
        Ok(())
    }

    /// What the sensor reports for a beam whose true distance is `truth` (`None`: nothing
    /// within range): noise added, out-of-range and dropped beams as no-returns.
    pub fn observe(&self, truth: Option<f32>, rng: &mut SplitMix64) -> f32 {
        // Draw both numbers whatever happens, so that one beam's outcome never shifts the
        // random stream of the next.
        let drop = rng.next_f64() < self.dropout;
        let noise = rng.gaussian() as f32 * self.noise_sd;
        match truth {
            Some(d) if !drop => {
                let mut r = (d + noise).max(0.0);
                if self.range_step > 0.0 {
                    r = (r / self.range_step).round() * self.range_step;
                }
                if r < self.min_range || r >= self.geometry.max_range {
                    f32::INFINITY
                } else {
                    r
                }
            }
            _ => f32::INFINITY,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hokuyo_spans_240_degrees_in_683_beams() {
        let h = SensorModel::hokuyo_urg04lx();
        assert_eq!(h.geometry.beams, 683);
        assert!((h.geometry.span().to_degrees() - 239.77).abs() < 0.01);
        assert!((h.geometry.start_angle + h.geometry.span() / 2.0).abs() < 1e-6);
        assert!(SensorModel::full_circle().geometry.is_full_circle());
        assert!(SensorModel::by_name("lidar").is_err());
    }

    #[test]
    fn observation_is_seeded_and_bounded() {
        let h = SensorModel::hokuyo_urg04lx();
        let draw = |seed| {
            let mut g = SplitMix64::new(seed);
            (0..100)
                .map(|i| h.observe(Some(i as f32 * 0.1), &mut g))
                .collect::<Vec<f32>>()
        };
        assert_eq!(draw(3), draw(3));
        let r = draw(3);
        assert!(r[99].is_infinite(), "9.9 m is beyond 5.6 m");
        assert!(r[0].is_infinite(), "0 m is below the minimum range");
        assert!((r[30] - 3.0).abs() < 0.06 || r[30].is_infinite());
    }
}
