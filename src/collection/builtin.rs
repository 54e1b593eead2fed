//! The built-in collection: six procedural reconstructions covering the variations of seed 000
//! §3.1 (short and mid length; stand, flat and no collar; blue, black and grey; plain and with the
//! younger style's contrast edging), each dressed on a mannequin of an ANSUR II size and hung
//! there by the cloth simulation (`fit::drape`) before it is stored, so the hall shows cloth.

use super::manifest::{Exhibit, Measurements, Text};
use crate::body::{BodyParams, Sex, Size, generate_body};
use crate::fit::drape::{DrapeJob, DrapeParams, DrapeReport};
use crate::garment::{CardiganStyle, Collar, Colour, Length, generate_cardigan};
use crate::geom::io::{GlbPart, write_glb};
use crate::job::Job;

/// Linear RGBA of the mannequins: a warm off-white.
pub const MANNEQUIN_RGBA: [f32; 4] = [0.72, 0.66, 0.58, 1.0];
/// The mesh (and group) name of the mannequin inside an exhibit's GLB.
pub const MANNEQUIN: &str = "mannequin";

pub struct BuiltinExhibit {
    pub id: &'static str,
    pub size: Size,
    pub style: CardiganStyle,
    pub title: (&'static str, &'static str),
    pub description: (&'static str, &'static str),
    pub date: &'static str,
    pub region: (&'static str, &'static str),
}

pub fn builtin_exhibits() -> Vec<BuiltinExhibit> {
    let st = |length, collar, colour, edging, seed| CardiganStyle {
        length,
        collar,
        colour,
        edging,
        seed,
    };
    vec![
        BuiltinExhibit {
            id: "blue-short-stand",
            size: Size::M,
            style: st(Length::Short, Collar::Stand, Colour::Blue, false, 1),
            title: (
                "蓝色短款立领大襟衫",
                "Hakka blue short cardigan with stand-up collar",
            ),
            description: (
                "客家女子日常所穿的“蓝衫”：立领、右衽大襟、六对盘扣，衣长及臀，宽袖便于劳作。",
                "The everyday 'Hakka blue shirt': a stand-up collar, the slanted right placket fastened by six pairs of disc buttons, hip length and wide sleeves for work in the fields.",
            ),
            date: "early 20th century style",
            region: ("广东梅州", "Meizhou, Guangdong"),
        },
        BuiltinExhibit {
            id: "black-mid-stand",
            size: Size::L,
            style: st(Length::Mid, Collar::Stand, Colour::Black, false, 2),
            title: (
                "黑色中长款立领大襟衫",
                "Black mid-length cardigan with stand-up collar",
            ),
            description: (
                "中长款大襟衫多为中老年妇女闲暇时所穿，黑色庄重。",
                "The mid-length cardigan was worn by middle-aged and elderly Hakka women in their leisure time; black for dignity.",
            ),
            date: "mid 20th century style",
            region: ("广东梅州", "Meizhou, Guangdong"),
        },
        BuiltinExhibit {
            id: "grey-short-flat",
            size: Size::S,
            style: st(Length::Short, Collar::Flat, Colour::Grey, false, 3),
            title: ("灰色短款平领大襟衫", "Grey short cardigan with flat collar"),
            description: (
                "平领灰衫，宽松的衣身符合“行不露臀，坐不露腿”的传统观念。",
                "A grey cardigan with a flat collar; its loose body follows the old rule 'walking without showing the hips, sitting without showing the legs'.",
            ),
            date: "early 20th century style",
            region: ("福建龙岩", "Longyan, Fujian"),
        },
        BuiltinExhibit {
            id: "blue-short-edged",
            size: Size::S,
            style: st(Length::Short, Collar::Stand, Colour::Blue, true, 4),
            title: (
                "镶边蓝色短款大襟衫",
                "Blue short cardigan with contrast edging",
            ),
            description: (
                "年轻女子所穿，领口与袖口饰以深色镶边，色彩更鲜明。",
                "The younger women's style: dark edging on the collar and buttons, brighter than the everyday shirt.",
            ),
            date: "1930s style",
            region: ("广东梅州", "Meizhou, Guangdong"),
        },
        BuiltinExhibit {
            id: "blue-mid-collarless",
            size: Size::M,
            style: st(Length::Mid, Collar::None, Colour::Blue, false, 5),
            title: (
                "蓝色中长款无领大襟衫",
                "Blue mid-length collarless cardigan",
            ),
            description: (
                "无领款式，领口圆顺，适合炎热的夏季。",
                "A collarless cut with a round neckline, for the hot southern summer.",
            ),
            date: "mid 20th century style",
            region: ("江西赣州", "Ganzhou, Jiangxi"),
        },
        BuiltinExhibit {
            id: "black-short-edged",
            size: Size::XL,
            style: st(Length::Short, Collar::Stand, Colour::Black, true, 6),
            title: (
                "镶边黑色短款大襟衫",
                "Black short cardigan with pale edging",
            ),
            description: (
                "黑衫配浅蓝镶边立领，用于较正式的场合。",
                "A black cardigan with a pale blue edged stand-up collar, for more formal occasions.",
            ),
            date: "1950s style",
            region: ("广东梅州", "Meizhou, Guangdong"),
        },
    ]
}

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Body(#[from] crate::body::parametric::BodyError),
    #[error(transparent)]
    Cardigan(#[from] crate::garment::cardigan::CardiganError),
    #[error("the cardigan could not be hung on its mannequin: {0}")]
    Drape(#[from] crate::fit::drape::DrapeError),
}

/// The most simulated seconds a built-in cardigan hangs on its mannequin before it is stored;
/// it is stored as soon as it is still (measured: 2.8–3.7 s in cotton, the hem's swing the last
/// to die down).
pub const EXHIBIT_DRAPE_S: f32 = 5.0;

/// One built-in exhibit as made: its manifest, its GLB and, when it was hung, the drape's report.
pub struct BuiltExhibit {
    pub exhibit: Exhibit,
    pub glb: Vec<u8>,
    pub drape: Option<DrapeReport>,
}

/// Generates the mannequin and cardigan of one built-in exhibit and hangs the cardigan on the
/// mannequin until it is still, for `drape_s` simulated seconds at most (in cotton: the
/// built-ins name no fabric); `None` stores the cardigan as cut.
pub fn build_exhibit(
    def: &BuiltinExhibit,
    drape_s: Option<f32>,
) -> Result<BuiltExhibit, BuildError> {
    let params = BodyParams::size(Sex::Female, def.size);
    let body = generate_body(params)?;
    let mut cardigan = generate_cardigan(&body.shape, &def.style, 0.0)?;
    let drape = match drape_s {
        Some(seconds) => {
            let job = DrapeJob::new(
                cardigan.mesh.clone(),
                Some(&body.mesh),
                DrapeParams::default(),
                seconds,
            );
            let draped = job?.until_still().run()?;
            cardigan.mesh = draped.mesh;
            Some(draped.report)
        }
        None => None,
    };
    let edging = def.style.colour.edging_rgba();
    let overrides: Vec<(&str, [f32; 4])> = if def.style.edging {
        vec![("collar", edging), ("buttons", edging)]
    } else {
        vec![("buttons", def.style.colour.rgba())]
    };
    let glb = write_glb(&[
        GlbPart {
            name: MANNEQUIN,
            mesh: &body.mesh,
            base_colour: MANNEQUIN_RGBA,
            double_sided: false,
            group_colours: &[],
        },
        GlbPart {
            name: "cardigan",
            mesh: &cardigan.mesh,
            base_colour: def.style.colour.rgba(),
            double_sided: true,
            group_colours: &overrides,
        },
    ]);
    let exhibit = Exhibit {
        id: def.id.to_string(),
        title: Text::new(def.title.0, def.title.1),
        description: Text::new(def.description.0, def.description.1),
        accession: format!("HM-REC-{:03}", def.style.seed),
        date: def.date.to_string(),
        region: Text::new(def.region.0, def.region.1),
        provenance: "Procedural reconstruction after Yu & Zhu 2023, §3.1".into(),
        credits: "hakka-museum; sizes from ANSUR II (public domain)".into(),
        category: "cardigan".into(),
        style: Some(def.style),
        mannequin: Some(params),
        measurements: Measurements {
            chest_girth_m: cardigan.chest_girth,
            length_m: cardigan.length,
            cuff_girth_m: cardigan.cuff_girth,
        },
        hidden: false,
        colour: None,
        fabric: None,
    };
    Ok(BuiltExhibit {
        exhibit,
        glb,
        drape,
    })
}
