//! Fabrics as data: the measured properties of a cloth that the drape solver runs on, read from
//! RON (`assets/fabrics/*.ron`, built into the program so the four named fabrics need no files;
//! a curator's own file gives its own figures). Each number in those files cites its source
//! beside it.

use serde::{Deserialize, Serialize};

/// A cloth's mechanical properties, in the units fabric testing reports them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fabric {
    pub name: String,
    #[serde(default)]
    pub name_zh: String,
    /// Mass per area (g/m²).
    pub areal_density_g_m2: f32,
    /// In-plane tensile stiffness (N/m): load per width over strain at small strain (FAST E100:
    /// 0.981 N/cm over the extension it gives).
    pub stretch_n_m: f32,
    /// In-plane shear stiffness (N/m per radian; KES-F G in gf/(cm·°) × 56.2).
    pub shear_n_m: f32,
    /// Bending rigidity (µN·m; KES-F B in gf·cm²/cm × 98.1).
    pub bending_un_m: f32,
    /// Coulomb friction against skin (and the mannequin), static and kinetic alike.
    pub friction: f32,
    /// Thickness under light pressure (mm).
    pub thickness_mm: f32,
    /// Threads per centimetre, warp and weft alike (the weave's scale, for its look).
    #[serde(default)]
    pub threads_per_cm: f32,
}

/// The fabrics the program knows by name.
pub const FABRICS: [&str; 4] = ["cotton", "ramie", "silk", "wool"];

#[derive(Debug, thiserror::Error)]
pub enum FabricError {
    #[error(
        "no fabric is called '{0}'; the fabrics are cotton, ramie, silk and wool, or give a .ron file"
    )]
    Unknown(String),
    #[error("the fabric file could not be read: {0}")]
    Parse(String),
    #[error("the fabric's {what} is {value}; it must be a positive number ({hint})")]
    Invalid {
        what: &'static str,
        value: f32,
        hint: &'static str,
    },
}

impl Fabric {
    /// One of [`FABRICS`].
    pub fn named(name: &str) -> Result<Fabric, FabricError> {
        let text = match name {
            "cotton" => include_str!("../../assets/fabrics/cotton.ron"),
            "ramie" => include_str!("../../assets/fabrics/ramie.ron"),
            "silk" => include_str!("../../assets/fabrics/silk.ron"),
            "wool" => include_str!("../../assets/fabrics/wool.ron"),
            _ => return Err(FabricError::Unknown(name.to_string())),
        };
        Fabric::from_ron(text)
    }

    /// The everyday cloth, and the default of every exhibit.
    pub fn cotton() -> Fabric {
        Fabric::named("cotton").expect("the built-in cotton file is valid")
    }

    /// Reads and checks a fabric file.
    pub fn from_ron(text: &str) -> Result<Fabric, FabricError> {
        let f: Fabric = ron::from_str(text).map_err(|e| FabricError::Parse(e.to_string()))?;
        f.check()?;
        Ok(f)
    }

    fn check(&self) -> Result<(), FabricError> {
        let positive = [
            (
                "areal density",
                self.areal_density_g_m2,
                "grams per square metre; cloth is 30–500",
            ),
            (
                "stretch stiffness",
                self.stretch_n_m,
                "newtons per metre; woven cloth is 500–20,000",
            ),
            (
                "bending rigidity",
                self.bending_un_m,
                "micronewton metres; cloth is 0.5–100",
            ),
            ("thickness", self.thickness_mm, "millimetres"),
        ];
        for (what, value, hint) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(FabricError::Invalid { what, value, hint });
            }
        }
        for (what, value, hint) in [
            (
                "shear stiffness",
                self.shear_n_m,
                "newtons per metre per radian",
            ),
            ("friction", self.friction, "a coefficient, 0–2"),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(FabricError::Invalid { what, value, hint });
            }
        }
        Ok(())
    }

    /// Mass per area (kg/m²).
    pub fn density_kg_m2(&self) -> f32 {
        self.areal_density_g_m2 * 1e-3
    }

    /// Bending rigidity (N·m).
    pub fn bending_n_m(&self) -> f32 {
        self.bending_un_m * 1e-6
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_fabric_reads_and_they_differ_as_cloth_does() {
        let f: Vec<Fabric> = FABRICS.iter().map(|n| Fabric::named(n).unwrap()).collect();
        let [cotton, ramie, silk, wool] = [&f[0], &f[1], &f[2], &f[3]];
        // Silk is the lightest and softest, wool the heaviest, ramie the stiffest.
        assert!(silk.areal_density_g_m2 < cotton.areal_density_g_m2);
        assert!(wool.areal_density_g_m2 > ramie.areal_density_g_m2);
        assert!(
            silk.bending_un_m < cotton.bending_un_m && cotton.bending_un_m < ramie.bending_un_m
        );
        assert!(ramie.stretch_n_m > cotton.stretch_n_m);
        assert_eq!(Fabric::cotton().name, "cotton");
    }

    #[test]
    fn a_bad_fabric_is_refused_in_words() {
        assert!(
            Fabric::named("denim")
                .unwrap_err()
                .to_string()
                .contains("cotton, ramie")
        );
        let text = include_str!("../../assets/fabrics/cotton.ron")
            .replace("areal_density_g_m2: 130.0", "areal_density_g_m2: -1.0");
        let e = Fabric::from_ron(&text).unwrap_err().to_string();
        assert!(e.contains("areal density") && e.contains("-1"), "{e}");
        assert!(matches!(
            Fabric::from_ron("(name: \"x\")"),
            Err(FabricError::Parse(_))
        ));
    }
}
