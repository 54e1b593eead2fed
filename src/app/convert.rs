//! The one seam between core meshes and Bevy meshes.

use crate::geom::TriMesh;
use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, Mesh, PrimitiveTopology};

/// A Bevy mesh of `mesh` (normals computed when absent, UVs when present).
pub fn to_bevy_mesh(mesh: &TriMesh) -> Mesh {
    let normals = mesh
        .normals
        .clone()
        .unwrap_or_else(|| mesh.compute_vertex_normals());
    let mut m = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    );
    m.insert_attribute(
        Mesh::ATTRIBUTE_POSITION,
        mesh.positions
            .iter()
            .map(|p| p.to_array())
            .collect::<Vec<_>>(),
    );
    m.insert_attribute(
        Mesh::ATTRIBUTE_NORMAL,
        normals.iter().map(|n| n.to_array()).collect::<Vec<_>>(),
    );
    if let Some(uv) = &mesh.uvs {
        m.insert_attribute(
            Mesh::ATTRIBUTE_UV_0,
            uv.iter().map(|t| t.to_array()).collect::<Vec<_>>(),
        );
    }
    m.insert_indices(Indices::U32(
        mesh.triangles.iter().flatten().copied().collect(),
    ));
    m
}

/// Moves a shown mesh to `positions` with its `normals` (same vertices, same triangles).
pub fn set_positions(mesh: &mut Mesh, positions: &[glam::Vec3], normals: &[glam::Vec3]) {
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_POSITION,
        positions.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
    );
    mesh.insert_attribute(
        Mesh::ATTRIBUTE_NORMAL,
        normals.iter().map(|n| n.to_array()).collect::<Vec<_>>(),
    );
}

/// Colours a shown mesh, a linear RGBA colour a vertex.
pub fn set_colours(mesh: &mut Mesh, colours: Vec<[f32; 4]>) {
    mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, colours);
}

/// A point cloud as a Bevy mesh (drawn as points).
pub fn point_cloud(points: &[glam::Vec3]) -> Mesh {
    let mut m = Mesh::new(PrimitiveTopology::PointList, RenderAssetUsages::default());
    m.insert_attribute(
        Mesh::ATTRIBUTE_POSITION,
        points.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
    );
    m
}
