//! Depth frames: 16-bit depth with its scale, the camera's pinhole intrinsics (read and written
//! as Open3D's `PinholeCameraIntrinsic` JSON), a timestamp and the turntable's angle.

use glam::{DMat4, DVec3, Vec3};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

/// Open3D's JSON layout: the 3×3 matrix column by column.
#[derive(Serialize, Deserialize)]
struct Open3dIntrinsic {
    width: u32,
    height: u32,
    intrinsic_matrix: [f64; 9],
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DepthError {
    #[error("the camera description is not Open3D intrinsics JSON: {0}")]
    Json(String),
    #[error(
        "the camera description is not a pinhole camera (its matrix has skew or no focal length)"
    )]
    NotPinhole,
    #[error("the depth image could not be read: {0}")]
    Png(String),
    #[error("the depth image is {got}, a depth camera gives 16-bit greyscale")]
    Format { got: String },
    #[error("the depth image is {w}×{h} but the camera is {cw}×{ch}")]
    Size { w: u32, h: u32, cw: u32, ch: u32 },
}

impl Intrinsics {
    /// PrimeSense / Kinect v1 at 640×480 (Open3D's default).
    pub const PRIMESENSE: Intrinsics = Intrinsics {
        width: 640,
        height: 480,
        fx: 525.0,
        fy: 525.0,
        cx: 319.5,
        cy: 239.5,
    };

    pub fn from_open3d_json(text: &str) -> Result<Intrinsics, DepthError> {
        let j: Open3dIntrinsic =
            serde_json::from_str(text).map_err(|e| DepthError::Json(e.to_string()))?;
        let m = j.intrinsic_matrix;
        // Column-major: [fx, 0, 0, s, fy, 0, cx, cy, 1].
        if m[3] != 0.0 || m[0] <= 0.0 || m[4] <= 0.0 || m[8] != 1.0 {
            return Err(DepthError::NotPinhole);
        }
        Ok(Intrinsics {
            width: j.width,
            height: j.height,
            fx: m[0],
            fy: m[4],
            cx: m[6],
            cy: m[7],
        })
    }

    pub fn to_open3d_json(&self) -> String {
        serde_json::to_string_pretty(&Open3dIntrinsic {
            width: self.width,
            height: self.height,
            intrinsic_matrix: [self.fx, 0.0, 0.0, 0.0, self.fy, 0.0, self.cx, self.cy, 1.0],
        })
        .expect("plain JSON")
    }
}

#[derive(Clone, Debug)]
pub struct DepthFrame {
    pub width: u32,
    pub height: u32,
    /// Row-major raw depth; 0 = no measurement.
    pub depth: Vec<u16>,
    /// Raw units per metre (1000 for millimetres, 5000 for TUM).
    pub scale: f64,
    pub intrinsics: Intrinsics,
    pub timestamp: f64,
    /// The turntable's angle when the frame was taken (degrees), if known.
    pub table_angle_deg: Option<f64>,
}

impl DepthFrame {
    /// A 16-bit greyscale PNG of depth in `scale` units per metre.
    pub fn from_png(
        bytes: &[u8],
        scale: f64,
        intrinsics: Intrinsics,
    ) -> Result<DepthFrame, DepthError> {
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder
            .read_info()
            .map_err(|e| DepthError::Png(e.to_string()))?;
        let info = reader.info();
        let (w, h) = (info.width, info.height);
        if info.color_type != png::ColorType::Grayscale || info.bit_depth != png::BitDepth::Sixteen
        {
            return Err(DepthError::Format {
                got: format!("{:?} at {:?} bits", info.color_type, info.bit_depth),
            });
        }
        if w != intrinsics.width || h != intrinsics.height {
            return Err(DepthError::Size {
                w,
                h,
                cw: intrinsics.width,
                ch: intrinsics.height,
            });
        }
        let mut buf = vec![
            0u8;
            reader
                .output_buffer_size()
                .ok_or(DepthError::Png("too large".into()))?
        ];
        let frame = reader
            .next_frame(&mut buf)
            .map_err(|e| DepthError::Png(e.to_string()))?;
        let depth = buf[..frame.buffer_size()]
            .chunks_exact(2)
            .map(|b| u16::from_be_bytes([b[0], b[1]]))
            .collect();
        Ok(DepthFrame {
            width: w,
            height: h,
            depth,
            scale,
            intrinsics,
            timestamp: 0.0,
            table_angle_deg: None,
        })
    }

    /// The frame as a 16-bit greyscale PNG (the layout [`DepthFrame::from_png`] reads).
    pub fn to_png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Grayscale);
            enc.set_depth(png::BitDepth::Sixteen);
            let mut w = enc.write_header().expect("writing to memory");
            let bytes: Vec<u8> = self.depth.iter().flat_map(|d| d.to_be_bytes()).collect();
            w.write_image_data(&bytes).expect("writing to memory");
        }
        out
    }

    pub fn valid_pixels(&self) -> usize {
        self.depth.iter().filter(|&&d| d != 0).count()
    }

    /// Depth at (u, v) in metres, `None` where there is no measurement.
    pub fn metres(&self, u: u32, v: u32) -> Option<f64> {
        let d = self.depth[(v * self.width + u) as usize];
        (d != 0).then(|| d as f64 / self.scale)
    }

    /// Back-projects every measured pixel nearer than `max_depth` (m) to a point, moved by
    /// `camera_to_world` (OpenCV camera axes: x right, y down, z forward).
    pub fn to_points(&self, camera_to_world: &DMat4, max_depth: f64) -> Vec<Vec3> {
        let k = self.intrinsics;
        let mut out = Vec::with_capacity(self.valid_pixels());
        for v in 0..self.height {
            for u in 0..self.width {
                let Some(z) = self.metres(u, v) else {
                    continue;
                };
                if z > max_depth {
                    continue;
                }
                let p = DVec3::new(
                    (u as f64 - k.cx) * z / k.fx,
                    (v as f64 - k.cy) * z / k.fy,
                    z,
                );
                out.push(camera_to_world.transform_point3(p).as_vec3());
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open3d_intrinsics_round_trip_and_bad_ones_are_refused() {
        let text = r#"{"width": 640, "height": 480, "intrinsic_matrix": [525.0, 0, 0, 0, 525.0, 0, 319.5, 239.5, 1]}"#;
        let k = Intrinsics::from_open3d_json(text).unwrap();
        assert_eq!(k, Intrinsics::PRIMESENSE);
        assert_eq!(
            Intrinsics::from_open3d_json(&k.to_open3d_json()).unwrap(),
            k
        );
        let skewed = r#"{"width": 640, "height": 480, "intrinsic_matrix": [525.0, 0, 0, 3, 525.0, 0, 319.5, 239.5, 1]}"#;
        assert_eq!(
            Intrinsics::from_open3d_json(skewed),
            Err(DepthError::NotPinhole)
        );
        assert!(matches!(
            Intrinsics::from_open3d_json("{"),
            Err(DepthError::Json(_))
        ));
    }

    /// A plane z = 2 m seen square on back-projects to points at z = 2 spread as the pinhole says.
    #[test]
    fn a_flat_wall_back_projects_to_a_plane() {
        let k = Intrinsics::PRIMESENSE;
        let f = DepthFrame {
            width: 640,
            height: 480,
            depth: vec![2000; 640 * 480],
            scale: 1000.0,
            intrinsics: k,
            timestamp: 0.0,
            table_angle_deg: None,
        };
        let pts = f.to_points(&DMat4::IDENTITY, 3.0);
        assert_eq!(pts.len(), 640 * 480);
        assert!(pts.iter().all(|p| (p.z - 2.0).abs() < 1e-6));
        // The corner pixel (0, 0) lies at −cx·z/fx, −cy·z/fy.
        assert!((pts[0].x as f64 + 319.5 * 2.0 / 525.0).abs() < 1e-5);
        assert!((pts[0].y as f64 + 239.5 * 2.0 / 525.0).abs() < 1e-5);
        assert!(f.to_points(&DMat4::IDENTITY, 1.5).is_empty());
    }
}
