//! Body sizes from ANSUR II (US Army anthropometric survey 2012; public domain), the tables in
//! `tests/data/anthropometry/ansur_ii/`: mean and population standard deviation of each
//! measurement we use, in metres, computed from `ANSUR_II_FEMALE_Public.csv` (1,986 women) and
//! `ANSUR_II_MALE_Public.csv` (4,082 men). A percentile body takes every measurement at the same
//! percentile of a normal distribution with that mean and deviation (a mannequin size, not one
//! real person). The pipeline test re-computes these numbers from the CSV files.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sex {
    Female,
    Male,
}

impl Sex {
    pub fn parse(s: &str) -> Option<Sex> {
        match s.to_ascii_lowercase().as_str() {
            "female" | "f" | "woman" | "women" => Some(Sex::Female),
            "male" | "m" | "man" | "men" => Some(Sex::Male),
            _ => None,
        }
    }
}

/// Garment sizes as percentiles of the population.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Size {
    S,
    M,
    L,
    XL,
}

impl Size {
    pub const ALL: [Size; 4] = [Size::S, Size::M, Size::L, Size::XL];
    /// The population percentile a size stands for.
    pub fn percentile(self) -> f64 {
        match self {
            Size::S => 15.0,
            Size::M => 40.0,
            Size::L => 65.0,
            Size::XL => 90.0,
        }
    }
    pub fn parse(s: &str) -> Option<Size> {
        match s.to_ascii_uppercase().as_str() {
            "S" => Some(Size::S),
            "M" => Some(Size::M),
            "L" => Some(Size::L),
            "XL" => Some(Size::XL),
            _ => None,
        }
    }
}

/// (mean, standard deviation) in metres, as computed from the ANSUR II CSV columns named.
#[derive(Clone, Copy, Debug)]
pub struct AnsurStats {
    pub stature: (f64, f64),
    pub neck_girth: (f64, f64),
    pub chest_girth: (f64, f64),
    pub waist_girth: (f64, f64),
    /// `buttockcircumference`: the hip girth at the buttocks.
    pub hip_girth: (f64, f64),
    /// `biacromialbreadth`.
    pub shoulder_width: (f64, f64),
    /// `acromionradialelength` + `radialestylionlength` (shoulder to wrist); the deviation is
    /// that of the sum assuming the two are fully correlated.
    pub arm_length: (f64, f64),
    pub crotch_height: (f64, f64),
}

/// The ANSUR II columns behind each `AnsurStats` field, for the test that re-computes them.
pub const ANSUR_COLUMNS: [(&str, &[&str]); 8] = [
    ("stature", &["stature"]),
    ("neck_girth", &["neckcircumference"]),
    ("chest_girth", &["chestcircumference"]),
    ("waist_girth", &["waistcircumference"]),
    ("hip_girth", &["buttockcircumference"]),
    ("shoulder_width", &["biacromialbreadth"]),
    (
        "arm_length",
        &["acromionradialelength", "radialestylionlength"],
    ),
    ("crotch_height", &["crotchheight"]),
];

pub fn ansur(sex: Sex) -> AnsurStats {
    match sex {
        Sex::Female => AnsurStats {
            stature: (1.6285, 0.0642),
            neck_girth: (0.3298, 0.0192),
            chest_girth: (0.9469, 0.0827),
            waist_girth: (0.8609, 0.0999),
            hip_girth: (1.0212, 0.0759),
            shoulder_width: (0.3653, 0.0183),
            arm_length: (0.5525, 0.0324),
            crotch_height: (0.7823, 0.0446),
        },
        Sex::Male => AnsurStats {
            stature: (1.7562, 0.0685),
            neck_girth: (0.3976, 0.0258),
            chest_girth: (1.0587, 0.0874),
            waist_girth: (0.9406, 0.1117),
            hip_girth: (1.0195, 0.0767),
            shoulder_width: (0.4157, 0.0192),
            arm_length: (0.6031, 0.0329),
            crotch_height: (0.8459, 0.0465),
        },
    }
}

/// The standard normal quantile (Acklam's rational approximation, |error| < 1.2e-9).
pub fn normal_quantile(p: f64) -> f64 {
    let p = p.clamp(1e-9, 1.0 - 1e-9);
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383577518672690e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let pl = 0.02425;
    if p < pl {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - pl {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_matches_tables() {
        assert!(normal_quantile(0.5).abs() < 1e-9);
        assert!((normal_quantile(0.975) - 1.959964).abs() < 1e-5);
        assert!((normal_quantile(0.15) + 1.036433).abs() < 1e-5);
    }
}
