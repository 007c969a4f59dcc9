//! The model as it stands, in one fragment: no cells, no islands, no shell. What a view draws
//! at once while the real cut is made; it looks the same from outside and costs a copy of the
//! mesh (the teapot: a few milliseconds against the cut's hundred).

use std::collections::HashMap;

use glam::Vec3;

use super::{
    validate, with_interior_material, FractureError, FractureParams, FractureReport, Fractured,
    Fragment, RenderMesh, SurfaceKind, NO_CRACK,
};
use crate::model::Mesh;
use crate::sim::FragmentShape;

/// `mesh` as one fragment, every triangle kept (a vertex shared by triangles of different
/// materials is split, as each render vertex has one material).
///
/// # Errors
/// An empty mesh or a position that is not finite.
pub fn whole(mesh: &Mesh) -> Result<Fractured, FractureError> {
    let one = FractureParams {
        pieces: 1,
        thickness: 0.0,
        ..FractureParams::default()
    };
    validate(mesh, &one)?;
    let mut render = RenderMesh::default();
    // The render vertex of mesh vertex v with its first material; others in `extra`.
    let mut first: Vec<Option<(u32, u32)>> = vec![None; mesh.positions.len()];
    let mut extra: HashMap<(u32, u32), u32> = HashMap::new();
    let push = |render: &mut RenderMesh, v: u32, material: u32| {
        let i = v as usize;
        render.positions.push(mesh.positions[i]);
        render.normals.push(mesh.normals[i]);
        render.uvs.push(mesh.uvs[i]);
        render.colors.push(mesh.colors[i]);
        render.fragment.push(0);
        render.kind.push(SurfaceKind::Outer);
        render.crack.push(Vec3::splat(NO_CRACK));
        render.material.push(material);
        render.positions.len() as u32 - 1
    };
    for (t, (tri, &material)) in mesh
        .triangles
        .iter()
        .zip(&mesh.triangle_material)
        .enumerate()
    {
        for &v in tri {
            let at = match first[v as usize] {
                Some((m, at)) if m == material => at,
                None => {
                    let at = push(&mut render, v, material);
                    first[v as usize] = Some((material, at));
                    at
                }
                Some(_) => *extra
                    .entry((v, material))
                    .or_insert_with(|| push(&mut render, v, material)),
            };
            render.indices.push(at);
        }
        render.triangle_source.push(t as u32);
    }
    let shape = FragmentShape {
        vertices: mesh.positions.clone(),
        triangles: mesh.triangles.clone(),
    };
    let area = shape.props().area;
    let (vertices, indices) = (render.positions.len() as u32, render.indices.len() as u32);
    let fragment = Fragment {
        shape,
        area,
        thickness: 0.0,
        cell: 0,
        island: 0,
        vertices: 0..vertices,
        indices: 0..indices,
        outer_indices: 0..indices,
    };
    let report = FractureReport {
        requested: 1,
        produced: 1,
        cells_nonempty: 1,
        triangles_in: mesh.triangles.len() as u32,
        mesh_area: f64::from(area),
        fragment_area: f64::from(area),
        ..FractureReport::default()
    };
    Ok(Fractured {
        render,
        fragments: vec![fragment],
        materials: with_interior_material(&mesh.materials),
        interior_material: mesh.materials.len() as u32,
        seeds: Vec::new(),
        report,
    })
}
