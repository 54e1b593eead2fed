//! `exhibit.ron`: what a curator writes about a piece, in Chinese and English.

use crate::body::BodyParams;
use crate::garment::CardiganStyle;
use serde::{Deserialize, Serialize};

/// A text in both languages of the museum.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Text {
    pub zh: String,
    pub en: String,
}

impl Text {
    pub fn new(zh: &str, en: &str) -> Text {
        Text {
            zh: zh.to_string(),
            en: en.to_string(),
        }
    }
}

/// Garment measurements in metres.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub chest_girth_m: f32,
    pub length_m: f32,
    pub cuff_girth_m: f32,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exhibit {
    /// Folder name: lowercase letters, digits and '-'.
    pub id: String,
    pub title: Text,
    pub description: Text,
    pub accession: String,
    /// When it was made or worn, in words ("late Qing", "1950s").
    pub date: String,
    pub region: Text,
    pub provenance: String,
    pub credits: String,
    /// "cardigan" for the tops of this collection.
    pub category: String,
    /// How the piece was made, when it is a procedural reconstruction.
    pub style: Option<CardiganStyle>,
    /// The mannequin it is shown on.
    pub mannequin: Option<BodyParams>,
    pub measurements: Measurements,
    /// Hidden exhibits stay on disk but are not shown in the hall.
    #[serde(default)]
    pub hidden: bool,
    /// The cloth's colour (linear RGBA) as its file gave it, for a piece not made here (one
    /// with a style takes the style's).
    #[serde(default)]
    pub colour: Option<[f32; 4]>,
    /// The cloth it is made of, by name (`fit::fabric::FABRICS`: cotton, ramie, silk, wool);
    /// none says cotton, the everyday cloth of these pieces.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fabric: Option<String>,
}

/// Whether `id` is a safe folder name.
pub fn valid_id(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= 64
        && id
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-')
        && !id.starts_with('-')
}
